#include "amr/fusion/orientation_filter.hpp"

#include <cmath>
#include <stdexcept>

#include "param_checks.hpp"

namespace amr::fusion {

namespace {

using detail::kNsPerS;
using detail::nonNegative;
using detail::positive;

std::string joinErrors(const std::vector<std::string>& errors) {
  std::string text = "invalid orientation filter parameters:";
  for (const auto& e : errors)
    text += " " + e + ";";
  return text;
}

}  // namespace

std::vector<std::string> OrientationFilterParams::validate() const {
  std::vector<std::string> errors;
  nonNegative(errors, gain, "gain");
  positive(errors, gravity_mps2, "gravity_mps2");
  positive(errors, max_dt_s, "max_dt_s");
  positive(errors, still_window_s, "still_window_s");
  nonNegative(errors, still_max_speed_mps, "still_max_speed_mps");
  nonNegative(errors, still_max_rate_radps, "still_max_rate_radps");
  positive(errors, still_max_accel_std_mps2, "still_max_accel_std_mps2");
  positive(errors, still_max_accel_error_mps2, "still_max_accel_error_mps2");
  positive(errors, still_max_gyro_radps, "still_max_gyro_radps");
  positive(errors, odom_timeout_s, "odom_timeout_s");
  positive(errors, bias_time_constant_s, "bias_time_constant_s");
  positive(errors, max_gyro_bias_radps, "max_gyro_bias_radps");
  nonNegative(errors, max_sample_age_s, "max_sample_age_s");
  return errors;
}

OrientationFilter::OrientationFilter(const OrientationFilterParams& params) : params_(params) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument(joinErrors(errors));
}

void OrientationFilter::setWheelMotion(std::int64_t t_ns, double speed_mps, double yaw_rate_radps) {
  if (!std::isfinite(speed_mps) || !std::isfinite(yaw_rate_radps)) return;
  if (!odom_seen_) first_odom_ns_ = t_ns;
  odom_seen_ = true;
  last_odom_ns_ = std::max(last_odom_ns_, t_ns);
  if (std::abs(speed_mps) > params_.still_max_speed_mps ||
      std::abs(yaw_rate_radps) > params_.still_max_rate_radps) {
    last_motion_ns_ = motion_seen_ ? std::max(last_motion_ns_, t_ns) : t_ns;
    motion_seen_ = true;
  }
}

Eigen::Vector3d OrientationFilter::upInImu() const {
  return q_.conjugate() * Eigen::Vector3d::UnitZ();
}

double OrientationFilter::verticalRateRadps() const {
  return corrected_rate_.dot(upInImu());
}

bool OrientationFilter::evaluateStill(std::int64_t t_ns, const Eigen::Vector3d& gyro_radps) {
  const auto window_ns = static_cast<std::int64_t>(params_.still_window_s * kNsPerS);
  // The wheels: a recent /odom, and no motion reported within the window.
  if (!odom_seen_ ||
      t_ns - last_odom_ns_ > static_cast<std::int64_t>(params_.odom_timeout_s * kNsPerS))
    return false;
  const std::int64_t quiet_since = motion_seen_ ? last_motion_ns_ : first_odom_ns_;
  if (t_ns - quiet_since < window_ns) return false;
  // The accelerometer: a full window with norm ~g and a small spread.
  if (window_.empty() || t_ns - window_.front().t_ns < window_ns * 9 / 10) return false;
  double sum = 0.0;
  double sum2 = 0.0;
  for (const auto& w : window_) {
    sum += w.accel_norm;
    sum2 += w.accel_norm * w.accel_norm;
  }
  const double n = static_cast<double>(window_.size());
  const double mean = sum / n;
  const double var = std::max(0.0, sum2 / n - mean * mean);
  if (std::abs(mean - params_.gravity_mps2) > params_.still_max_accel_error_mps2) return false;
  if (std::sqrt(var) > params_.still_max_accel_std_mps2) return false;
  return (gyro_radps - bias_).norm() <= params_.still_max_gyro_radps;
}

ImuSampleResult OrientationFilter::update(std::int64_t t_ns, const Eigen::Vector3d& gyro_radps,
                                          const Eigen::Vector3d& accel_mps2) {
  if (!gyro_radps.allFinite() || !accel_mps2.allFinite()) {
    ++counters_.non_finite;
    return ImuSampleResult::kNonFinite;
  }
  if (initialized_ &&
      t_ns < last_ns_ - static_cast<std::int64_t>(params_.max_sample_age_s * kNsPerS)) {
    ++counters_.out_of_order;
    return ImuSampleResult::kOutOfOrder;
  }
  ++counters_.accepted;
  const double accel_norm = accel_mps2.norm();
  if (!initialized_) {
    if (accel_norm > 0.0) {
      q_ = Eigen::Quaterniond::FromTwoVectors(accel_mps2 / accel_norm, Eigen::Vector3d::UnitZ());
    }
    initialized_ = true;
    last_ns_ = t_ns;
    corrected_rate_ = gyro_radps - bias_;
    window_.push_back({t_ns, accel_norm});
    return ImuSampleResult::kAccepted;
  }

  // Stillness window of accelerometer norms.
  window_.push_back({t_ns, accel_norm});
  const auto window_ns = static_cast<std::int64_t>(params_.still_window_s * kNsPerS);
  while (!window_.empty() && window_.front().t_ns < t_ns - window_ns)
    window_.pop_front();

  const double dt = static_cast<double>(t_ns - last_ns_) / kNsPerS;
  last_ns_ = std::max(last_ns_, t_ns);

  still_ = evaluateStill(t_ns, gyro_radps);
  if (still_) {
    const double n = static_cast<double>(bias_samples_ + 1);
    const double alpha = std::max(1.0 / n, std::max(dt, 0.0) / params_.bias_time_constant_s);
    const Eigen::Vector3d next = bias_ + std::min(alpha, 1.0) * (gyro_radps - bias_);
    if (next.norm() <= params_.max_gyro_bias_radps) {
      bias_ = next;
      ++bias_samples_;
      ++counters_.still_samples;
    }
  }
  corrected_rate_ = gyro_radps - bias_;

  if (dt <= 0.0) return ImuSampleResult::kAccepted;  // same stamp: nothing to integrate
  if (dt > params_.max_dt_s) {
    ++counters_.gaps;
    return ImuSampleResult::kAccepted;
  }

  // Madgwick (2010), IMU form: q_dot = 0.5 q (x) w - beta * grad / |grad|.
  const double w = q_.w();
  const double x = q_.x();
  const double y = q_.y();
  const double z = q_.z();
  const Eigen::Vector3d& g = corrected_rate_;
  Eigen::Vector4d q_dot(
      0.5 * (-x * g.x() - y * g.y() - z * g.z()), 0.5 * (w * g.x() + y * g.z() - z * g.y()),
      0.5 * (w * g.y() - x * g.z() + z * g.x()), 0.5 * (w * g.z() + x * g.y() - y * g.x()));
  // Skip the correction when the specific force is far from g (a bump, a hard brake).
  if (params_.gain > 0.0 && accel_norm > 0.5 * params_.gravity_mps2 &&
      accel_norm < 1.5 * params_.gravity_mps2) {
    const Eigen::Vector3d a = accel_mps2 / accel_norm;
    const Eigen::Vector3d f(2.0 * (x * z - w * y) - a.x(), 2.0 * (w * x + y * z) - a.y(),
                            2.0 * (0.5 - x * x - y * y) - a.z());
    Eigen::Matrix<double, 3, 4> j;
    j << -2.0 * y, 2.0 * z, -2.0 * w, 2.0 * x,  //
        2.0 * x, 2.0 * w, 2.0 * z, 2.0 * y,     //
        0.0, -4.0 * x, -4.0 * y, 0.0;
    const Eigen::Vector4d step = j.transpose() * f;
    const double norm = step.norm();
    if (norm > 0.0) q_dot -= params_.gain * step / norm;
  }
  Eigen::Vector4d qv(w, x, y, z);
  qv += q_dot * dt;
  qv.normalize();
  q_ = Eigen::Quaterniond(qv(0), qv(1), qv(2), qv(3));
  return ImuSampleResult::kAccepted;
}

}  // namespace amr::fusion
