#include "amr/fusion/odom_fusion.hpp"

#include <cmath>
#include <stdexcept>

namespace amr::fusion {

namespace {

OdomFusionParams checked(const OdomFusionParams& params) {
  const auto errors = params.validate();
  if (!errors.empty()) {
    std::string text = "invalid odometry fusion parameters:";
    for (const auto& e : errors)
      text += " " + e + ";";
    throw std::invalid_argument(text);
  }
  return params;
}

}  // namespace

std::vector<std::string> OdomFusionParams::validate() const {
  std::vector<std::string> errors;
  for (const auto& e : imu.validate())
    errors.push_back("imu." + e);
  for (const auto& e : ekf.validate())
    errors.push_back("ekf." + e);
  return errors;
}

OdomFusion::OdomFusion(const OdomFusionParams& params)
    : filter_(checked(params).imu), ekf_(params.ekf) {}

MeasurementResult OdomFusion::addWheelOdometry(std::int64_t t_ns, const geometry::Twist2& twist,
                                               const Eigen::Matrix3d* reported_covariance) {
  filter_.setWheelMotion(t_ns, std::hypot(twist.vx, twist.vy), twist.wz);
  return ekf_.updateWheelOdometry(t_ns, twist, reported_covariance);
}

MeasurementResult OdomFusion::addImu(std::int64_t t_ns, const Eigen::Vector3d& gyro_radps,
                                     const Eigen::Vector3d& accel_mps2, double gyro_variance) {
  switch (filter_.update(t_ns, gyro_radps, accel_mps2)) {
    case ImuSampleResult::kNonFinite:
      return MeasurementResult::kDroppedNonFinite;
    case ImuSampleResult::kOutOfOrder:
      return MeasurementResult::kDroppedOld;
    case ImuSampleResult::kAccepted:
      break;
  }
  return ekf_.updateImuYawRate(t_ns, filter_.verticalRateRadps(), gyro_variance);
}

double OdomFusion::yawRateBiasRadps() const {
  return filter_.gyroBias().dot(filter_.upInImu()) + ekf_.gyroBias();
}

OdomFusionDrops OdomFusion::drops() const {
  OdomFusionDrops d;
  d.imu_old = filter_.counters().out_of_order + ekf_.imuCounters().dropped_old;
  d.imu_non_finite = filter_.counters().non_finite + ekf_.imuCounters().dropped_non_finite;
  d.wheel_old = ekf_.wheelCounters().dropped_old;
  d.wheel_non_finite = ekf_.wheelCounters().dropped_non_finite;
  return d;
}

}  // namespace amr::fusion
