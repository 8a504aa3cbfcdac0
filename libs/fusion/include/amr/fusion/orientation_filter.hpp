// Orientation of a 6-axis IMU (gyro + accelerometer, no magnetometer: the D435i's BMI055) with a
// Madgwick gradient-descent correction, and the gyro bias estimated while the robot stands still.
// Stillness needs both: the wheel odometry says ~0 (setWheelMotion) and the accelerometer norm
// is ~g with a low spread over a window. imu_filter_madgwick's zeta drifts the bias while the
// robot moves; here the bias only learns when the robot is known to be still.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace amr::fusion {

struct OrientationFilterParams {
  double gain = 0.05;             // Madgwick beta (rad/s): weight of the accelerometer correction
  double gravity_mps2 = 9.80665;  // expected accelerometer norm at rest
  double max_dt_s = 0.1;          // a longer gap between samples is not integrated (sensor gap)
  // Stillness: over the last still_window_s, odometry speeds below these, the accelerometer
  // norm within still_max_accel_error_mps2 of g with a std below still_max_accel_std_mps2, and
  // the gyro (minus the current bias) below still_max_gyro_radps.
  double still_window_s = 1.0;
  double still_max_speed_mps = 0.005;
  double still_max_rate_radps = 0.005;
  double still_max_accel_std_mps2 = 0.05;
  double still_max_accel_error_mps2 = 0.3;
  double still_max_gyro_radps = 0.1;
  double odom_timeout_s = 0.5;  // no /odom for this long: never still (the wheels are unknown)
  // Bias learning while still: a running mean at first, then a first-order filter with this
  // time constant so a drifting bias is followed.
  double bias_time_constant_s = 10.0;
  double max_gyro_bias_radps = 0.2;  // a larger estimate is refused (not a bias)
  // A sample older than the newest one by more than this is dropped (out of order).
  double max_sample_age_s = 0.0;

  std::vector<std::string> validate() const;
};

enum class ImuSampleResult { kAccepted, kNonFinite, kOutOfOrder };

struct OrientationFilterCounters {
  std::uint64_t accepted = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t gaps = 0;           // samples after a gap longer than max_dt_s (not integrated)
  std::uint64_t still_samples = 0;  // samples that updated the bias
};

class OrientationFilter {
 public:
  // Throws std::invalid_argument when params.validate() reports errors.
  explicit OrientationFilter(const OrientationFilterParams& params = {});

  // Input: the wheel odometry's body speeds at t_ns (for stillness only).
  void setWheelMotion(std::int64_t t_ns, double speed_mps, double yaw_rate_radps);
  // One IMU sample in the IMU frame: angular velocity (rad/s), specific force (m/s^2, +g up at
  // rest). The first accepted sample levels the filter from the accelerometer.
  ImuSampleResult update(std::int64_t t_ns, const Eigen::Vector3d& gyro_radps,
                         const Eigen::Vector3d& accel_mps2);

  bool initialized() const { return initialized_; }
  // IMU frame -> a gravity-aligned frame (z up; its yaw is the integrated, unobserved heading).
  const Eigen::Quaterniond& orientation() const { return q_; }
  // The world's up direction in the IMU frame (unit).
  Eigen::Vector3d upInImu() const;
  // The newest sample's angular velocity minus the bias, IMU frame.
  const Eigen::Vector3d& correctedRate() const { return corrected_rate_; }
  // Rotation rate about the vertical (rad/s, bias corrected): correctedRate() . upInImu(). On a
  // level floor this is the base's yaw rate whatever the IMU's mounting.
  double verticalRateRadps() const;
  const Eigen::Vector3d& gyroBias() const { return bias_; }
  bool biasValid() const { return bias_samples_ > 0; }
  bool still() const { return still_; }
  std::int64_t timeNs() const { return last_ns_; }
  const OrientationFilterCounters& counters() const { return counters_; }

 private:
  struct Window {
    std::int64_t t_ns;
    double accel_norm;
  };
  bool evaluateStill(std::int64_t t_ns, const Eigen::Vector3d& gyro_radps);

  OrientationFilterParams params_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d corrected_rate_ = Eigen::Vector3d::Zero();
  std::uint64_t bias_samples_ = 0;
  bool initialized_ = false;
  bool still_ = false;
  std::int64_t last_ns_ = 0;
  std::int64_t last_odom_ns_ = 0;
  bool odom_seen_ = false;
  std::int64_t last_motion_ns_ = 0;  // newest odometry that was not still
  bool motion_seen_ = false;
  std::int64_t first_odom_ns_ = 0;
  std::deque<Window> window_;
  OrientationFilterCounters counters_;
};

}  // namespace amr::fusion
