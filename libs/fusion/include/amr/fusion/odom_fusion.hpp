// Wheel odometry + IMU: the orientation filter levels the IMU and learns its bias while still,
// and its bias-corrected rate about the vertical feeds the odometry EKF with the wheel twist.
// The one place the node (amr_odom_fusion), the harness stage and the tests share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "amr/fusion/odometry_ekf.hpp"
#include "amr/fusion/orientation_filter.hpp"

namespace amr::fusion {

struct OdomFusionParams {
  OrientationFilterParams imu;
  OdometryEkfParams ekf;

  std::vector<std::string> validate() const;  // "imu.<key> ..." and "ekf.<key> ..."
};

// What was dropped, by reason, over both stages (for /diagnostics).
struct OdomFusionDrops {
  std::uint64_t imu_old = 0;  // a sample from the past (orientation filter or EKF)
  std::uint64_t imu_non_finite = 0;
  std::uint64_t wheel_old = 0;
  std::uint64_t wheel_non_finite = 0;
};

class OdomFusion {
 public:
  // Throws std::invalid_argument when params.validate() reports errors.
  explicit OdomFusion(const OdomFusionParams& params = {});

  // Wheel-odometry body twist at t_ns; reported_covariance (vx, vy, wz) may be null.
  MeasurementResult addWheelOdometry(std::int64_t t_ns, const geometry::Twist2& twist,
                                     const Eigen::Matrix3d* reported_covariance = nullptr);
  // One IMU sample in its own frame; gyro_variance (rad^2/s^2) adds to the EKF's floor.
  MeasurementResult addImu(std::int64_t t_ns, const Eigen::Vector3d& gyro_radps,
                           const Eigen::Vector3d& accel_mps2, double gyro_variance = 0.0);

  const OrientationFilter& orientation() const { return filter_; }
  const OdometryEkf& ekf() const { return ekf_; }
  // The yaw-rate bias in use: the still-time estimate about the vertical plus the EKF's residual.
  double yawRateBiasRadps() const;
  OdomFusionDrops drops() const;

 private:
  OrientationFilter filter_;
  OdometryEkf ekf_;
};

}  // namespace amr::fusion
