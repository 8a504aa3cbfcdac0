#include "amr/fusion/odometry_ekf.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "amr/geometry/angles.hpp"

#include "param_checks.hpp"

namespace amr::fusion {

namespace {

using detail::kNsPerS;
using detail::nonNegative;
using detail::positive;

}  // namespace

std::vector<std::string> OdometryEkfParams::validate() const {
  std::vector<std::string> errors;
  positive(errors, accel_noise_mps2, "accel_noise_mps2");
  positive(errors, angular_accel_noise_radps2, "angular_accel_noise_radps2");
  nonNegative(errors, gyro_bias_walk_radps_sqrt_s, "gyro_bias_walk_radps_sqrt_s");
  positive(errors, wheel_linear_std_mps, "wheel_linear_std_mps");
  positive(errors, wheel_angular_std_radps, "wheel_angular_std_radps");
  positive(errors, imu_yaw_rate_std_radps, "imu_yaw_rate_std_radps");
  positive(errors, wheel_gate_chi2, "wheel_gate_chi2");
  positive(errors, imu_gate_chi2, "imu_gate_chi2");
  if (max_consecutive_rejections < 0)
    errors.emplace_back("max_consecutive_rejections must be >= 0");
  nonNegative(errors, max_measurement_age_s, "max_measurement_age_s");
  positive(errors, max_predict_step_s, "max_predict_step_s");
  nonNegative(errors, initial_pose_std_m, "initial_pose_std_m");
  nonNegative(errors, initial_yaw_std_rad, "initial_yaw_std_rad");
  positive(errors, initial_velocity_std_mps, "initial_velocity_std_mps");
  positive(errors, initial_yaw_rate_std_radps, "initial_yaw_rate_std_radps");
  nonNegative(errors, initial_gyro_bias_std_radps, "initial_gyro_bias_std_radps");
  return errors;
}

const char* toString(MeasurementResult result) {
  switch (result) {
    case MeasurementResult::kAccepted:
      return "accepted";
    case MeasurementResult::kForced:
      return "forced";
    case MeasurementResult::kRejectedGate:
      return "rejected_gate";
    case MeasurementResult::kDroppedOld:
      return "dropped_old";
    case MeasurementResult::kDroppedNonFinite:
      return "dropped_non_finite";
  }
  return "unknown";
}

OdometryEkf::OdometryEkf(const OdometryEkfParams& params) : params_(params) {
  const auto errors = params_.validate();
  if (!errors.empty()) {
    std::string text = "invalid odometry EKF parameters:";
    for (const auto& e : errors)
      text += " " + e + ";";
    throw std::invalid_argument(text);
  }
  reset();
}

void OdometryEkf::reset() {
  x_.setZero();
  P_.setZero();
  const auto& p = params_;
  P_(kX, kX) = P_(kY, kY) = p.initial_pose_std_m * p.initial_pose_std_m;
  P_(kYaw, kYaw) = p.initial_yaw_std_rad * p.initial_yaw_std_rad;
  P_(kVx, kVx) = P_(kVy, kVy) = p.initial_velocity_std_mps * p.initial_velocity_std_mps;
  P_(kWz, kWz) = p.initial_yaw_rate_std_radps * p.initial_yaw_rate_std_radps;
  // Without the wheel yaw rate nothing tells the bias from wz: the state stays at 0.
  P_(kBias, kBias) =
      p.use_wheel_yaw_rate ? p.initial_gyro_bias_std_radps * p.initial_gyro_bias_std_radps : 0.0;
  time_ns_ = 0;
  started_ = false;
  wheel_consecutive_ = imu_consecutive_ = 0;
}

void OdometryEkf::predictStep(double dt) {
  const double c = std::cos(x_(kYaw));
  const double s = std::sin(x_(kYaw));
  const double vx = x_(kVx);
  const double vy = x_(kVy);
  Covariance f = Covariance::Identity();
  f(kX, kYaw) = (-vx * s - vy * c) * dt;
  f(kX, kVx) = c * dt;
  f(kX, kVy) = -s * dt;
  f(kY, kYaw) = (vx * c - vy * s) * dt;
  f(kY, kVx) = s * dt;
  f(kY, kVy) = c * dt;
  f(kYaw, kWz) = dt;
  x_(kX) += (vx * c - vy * s) * dt;
  x_(kY) += (vx * s + vy * c) * dt;
  x_(kYaw) = geometry::normalizeAngle(x_(kYaw) + x_(kWz) * dt);
  P_ = f * P_ * f.transpose();
  const double qa = params_.accel_noise_mps2 * params_.accel_noise_mps2 * dt;
  P_(kVx, kVx) += qa;
  P_(kVy, kVy) += qa;
  P_(kWz, kWz) += params_.angular_accel_noise_radps2 * params_.angular_accel_noise_radps2 * dt;
  if (params_.use_wheel_yaw_rate) {
    P_(kBias, kBias) +=
        params_.gyro_bias_walk_radps_sqrt_s * params_.gyro_bias_walk_radps_sqrt_s * dt;
  }
}

bool OdometryEkf::predict(std::int64_t t_ns) {
  if (!started_) {
    started_ = true;
    time_ns_ = t_ns;
    return true;
  }
  if (t_ns < time_ns_) return false;
  double remaining = static_cast<double>(t_ns - time_ns_) / kNsPerS;
  while (remaining > 0.0) {
    const double dt = std::min(remaining, params_.max_predict_step_s);
    predictStep(dt);
    remaining -= dt;
  }
  time_ns_ = t_ns;
  return true;
}

MeasurementResult OdometryEkf::admit(std::int64_t t_ns, bool finite,
                                     MeasurementCounters& counters) {
  if (!finite) {
    ++counters.dropped_non_finite;
    return MeasurementResult::kDroppedNonFinite;
  }
  if (started_ &&
      t_ns < time_ns_ - static_cast<std::int64_t>(params_.max_measurement_age_s * kNsPerS)) {
    ++counters.dropped_old;
    return MeasurementResult::kDroppedOld;
  }
  predict(std::max(t_ns, time_ns_));  // within the tolerance: applied at the filter time
  return MeasurementResult::kAccepted;
}

template <int M>
MeasurementResult OdometryEkf::update(std::int64_t t_ns, const Eigen::Matrix<double, M, 1>& z,
                                      const Eigen::Matrix<double, M, kN>& H,
                                      const Eigen::Matrix<double, M, M>& R, double gate_chi2,
                                      MeasurementCounters& counters, int& consecutive) {
  (void)t_ns;
  const Eigen::Matrix<double, M, 1> innovation = z - H * x_;
  Eigen::Matrix<double, M, M> S = H * P_ * H.transpose() + R;
  Eigen::Matrix<double, M, M> S_inv = S.inverse();
  const double d2 = innovation.dot(S_inv * innovation);
  counters.last_mahalanobis2 = d2;
  MeasurementResult result = MeasurementResult::kAccepted;
  if (!(d2 <= gate_chi2)) {
    ++consecutive;
    if (params_.max_consecutive_rejections == 0 ||
        consecutive < params_.max_consecutive_rejections) {
      ++counters.rejected_gate;
      return MeasurementResult::kRejectedGate;
    }
    // Over-confident: widen the rates and the bias back to their initial spread, then take it.
    const auto& p = params_;
    P_(kVx, kVx) += p.initial_velocity_std_mps * p.initial_velocity_std_mps;
    P_(kVy, kVy) += p.initial_velocity_std_mps * p.initial_velocity_std_mps;
    P_(kWz, kWz) += p.initial_yaw_rate_std_radps * p.initial_yaw_rate_std_radps;
    if (p.use_wheel_yaw_rate)
      P_(kBias, kBias) += p.initial_gyro_bias_std_radps * p.initial_gyro_bias_std_radps;
    S = H * P_ * H.transpose() + R;
    S_inv = S.inverse();
    result = MeasurementResult::kForced;
    ++counters.forced;
  } else {
    ++counters.accepted;
  }
  consecutive = 0;
  const Eigen::Matrix<double, kN, M> K = P_ * H.transpose() * S_inv;
  x_ += K * innovation;
  x_(kYaw) = geometry::normalizeAngle(x_(kYaw));
  const Covariance I_KH = Covariance::Identity() - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();  // Joseph form: stays symmetric PSD
  return result;
}

MeasurementResult OdometryEkf::updateWheelOdometry(std::int64_t t_ns, const geometry::Twist2& twist,
                                                   const Eigen::Matrix3d* reported_covariance) {
  const bool finite = std::isfinite(twist.vx) && std::isfinite(twist.vy) &&
                      std::isfinite(twist.wz) &&
                      (reported_covariance == nullptr || reported_covariance->allFinite());
  const MeasurementResult admitted = admit(t_ns, finite, wheel_);
  if (admitted != MeasurementResult::kAccepted) return admitted;
  Eigen::Matrix3d r =
      Eigen::Vector3d(params_.wheel_linear_std_mps * params_.wheel_linear_std_mps,
                      params_.wheel_linear_std_mps * params_.wheel_linear_std_mps,
                      params_.wheel_angular_std_radps * params_.wheel_angular_std_radps)
          .asDiagonal();
  if (reported_covariance != nullptr) r += *reported_covariance;
  if (params_.use_wheel_yaw_rate) {
    Eigen::Matrix<double, 3, kN> h = Eigen::Matrix<double, 3, kN>::Zero();
    h(0, kVx) = h(1, kVy) = h(2, kWz) = 1.0;
    return update<3>(t_ns, Eigen::Vector3d(twist.vx, twist.vy, twist.wz), h, r,
                     params_.wheel_gate_chi2, wheel_, wheel_consecutive_);
  }
  Eigen::Matrix<double, 2, kN> h = Eigen::Matrix<double, 2, kN>::Zero();
  h(0, kVx) = h(1, kVy) = 1.0;
  return update<2>(t_ns, Eigen::Vector2d(twist.vx, twist.vy), h, r.topLeftCorner<2, 2>(),
                   params_.wheel_gate_chi2, wheel_, wheel_consecutive_);
}

MeasurementResult OdometryEkf::updateImuYawRate(std::int64_t t_ns, double yaw_rate_radps,
                                                double variance) {
  const bool finite = std::isfinite(yaw_rate_radps) && std::isfinite(variance) && variance >= 0.0;
  const MeasurementResult admitted = admit(t_ns, finite, imu_);
  if (admitted != MeasurementResult::kAccepted) return admitted;
  Eigen::Matrix<double, 1, kN> h = Eigen::Matrix<double, 1, kN>::Zero();
  h(0, kWz) = 1.0;
  h(0, kBias) = 1.0;
  Eigen::Matrix<double, 1, 1> r;
  r(0, 0) = params_.imu_yaw_rate_std_radps * params_.imu_yaw_rate_std_radps + variance;
  Eigen::Matrix<double, 1, 1> z;
  z(0) = yaw_rate_radps;
  return update<1>(t_ns, z, h, r, params_.imu_gate_chi2, imu_, imu_consecutive_);
}

geometry::Pose2 OdometryEkf::pose() const {
  return {x_(kX), x_(kY), x_(kYaw)};
}

geometry::Twist2 OdometryEkf::twist() const {
  return {x_(kVx), x_(kVy), x_(kWz)};
}

Eigen::Matrix3d OdometryEkf::poseCovariance() const {
  return P_.topLeftCorner<3, 3>();
}

Eigen::Matrix3d OdometryEkf::twistCovariance() const {
  return P_.block<3, 3>(kVx, kVx);
}

}  // namespace amr::fusion
