#include <cmath>
#include <string>
#include <vector>

#include "amr/simulation/world.hpp"

namespace amr::simulation {

namespace {

// Collects readable errors "<prefix><name> ..." for one parameter struct.
class Checker {
 public:
  explicit Checker(std::string prefix) : prefix_(std::move(prefix)) {}

  void positive(double value, const char* name, double max) {
    if (!(value > 0.0) || !(value <= max)) {
      add(name,
          "must be > 0 and <= " + std::to_string(max) + " (got " + std::to_string(value) + ")");
    }
  }
  void nonNegative(double value, const char* name) {
    if (!std::isfinite(value) || value < 0.0) {
      add(name, "must be finite and >= 0 (got " + std::to_string(value) + ")");
    }
  }
  void range(double value, const char* name, double lo, double hi) {
    if (!(value >= lo) || !(value <= hi)) {
      add(name, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
                    std::to_string(value) + ")");
    }
  }
  void require(bool ok, const char* name, const std::string& why) {
    if (!ok) add(name, why);
  }
  void merge(const std::vector<std::string>& nested, const char* name) {
    for (const auto& e : nested)
      errors_.push_back(prefix_ + name + "." + e);
  }
  std::vector<std::string> take() { return std::move(errors_); }

 private:
  void add(const char* name, const std::string& why) {
    errors_.push_back(prefix_ + name + " " + why);
  }
  std::string prefix_;
  std::vector<std::string> errors_;
};

constexpr double kMaxRateHz = 1000.0;
constexpr double kPi = 3.14159265358979323846;

}  // namespace

std::vector<std::string> LidarParams::validate() const {
  Checker c("");
  c.positive(rate_hz, "rate_hz", 100.0);
  c.positive(range_min_m, "range_min_m", 10.0);
  c.positive(range_max_m, "range_max_m", 100.0);
  c.require(range_max_m > range_min_m, "range_max_m", "must be > range_min_m");
  c.range(angle_increment_rad, "angle_increment_rad", 0.01 * kDegToRad, kPi / 8.0);
  c.nonNegative(range_noise_std_m, "range_noise_std_m");
  c.range(dropout_probability, "dropout_probability", 0.0, 1.0);
  return c.take();
}

std::vector<std::string> CameraParams::validate() const {
  Checker c("");
  c.require(width_px >= 1 && width_px <= 4096, "width_px", "must be in [1, 4096]");
  c.require(height_px >= 1 && height_px <= 4096, "height_px", "must be in [1, 4096]");
  c.positive(hfov_rad, "hfov_rad", 170.0 * kDegToRad);
  c.positive(vfov_rad, "vfov_rad", 170.0 * kDegToRad);
  c.positive(rate_hz, "rate_hz", 200.0);
  c.positive(range_min_m, "range_min_m", 10.0);
  c.positive(range_max_m, "range_max_m", 65.0);  // uint16 millimetres
  c.require(range_max_m > range_min_m, "range_max_m", "must be > range_min_m");
  c.nonNegative(noise_std_m_at_1m, "noise_std_m_at_1m");
  return c.take();
}

std::vector<std::string> ImuParams::validate() const {
  Checker c("");
  c.positive(rate_hz, "rate_hz", kMaxRateHz);
  c.nonNegative(gyro_noise_std_radps, "gyro_noise_std_radps");
  c.nonNegative(gyro_bias_walk_std_radps_sqrt_s, "gyro_bias_walk_std_radps_sqrt_s");
  c.positive(gyro_bias_time_constant_s, "gyro_bias_time_constant_s", 1e9);
  c.nonNegative(gyro_bias_limit_radps, "gyro_bias_limit_radps");
  c.range(initial_gyro_bias_radps, "initial_gyro_bias_radps", -gyro_bias_limit_radps,
          gyro_bias_limit_radps);
  c.nonNegative(accel_noise_std_mps2, "accel_noise_std_mps2");
  c.positive(gravity_mps2, "gravity_mps2", 100.0);
  return c.take();
}

std::vector<std::string> OdometryParams::validate() const {
  Checker c("");
  c.positive(rate_hz, "rate_hz", kMaxRateHz);
  c.range(slip_noise_std_fraction, "slip_noise_std_fraction", 0.0, 0.5);
  c.range(wheel_scale_error_std_fraction, "wheel_scale_error_std_fraction", 0.0, 0.2);
  c.merge(covariance.validate(), "covariance");
  return c.take();
}

std::vector<std::string> BodyParams::validate() const {
  Checker c("");
  c.positive(max_linear_accel_mps2, "max_linear_accel_mps2", 100.0);
  c.positive(max_linear_decel_mps2, "max_linear_decel_mps2", 100.0);
  c.positive(max_angular_accel_radps2, "max_angular_accel_radps2", 100.0);
  c.positive(cmd_timeout_s, "cmd_timeout_s", 60.0);
  c.merge(limits.validate(), "limits");
  return c.take();
}

std::vector<std::string> WorldParams::validate() const {
  Checker c("");
  c.merge(lidar.validate(), "lidar");
  c.merge(camera.validate(), "camera");
  c.merge(imu.validate(), "imu");
  c.merge(odometry.validate(), "odometry");
  c.merge(body.validate(), "body");
  c.positive(wall_height_m, "wall_height_m", 100.0);
  c.positive(max_internal_step_s, "max_internal_step_s", 0.1);
  return c.take();
}

}  // namespace amr::simulation
