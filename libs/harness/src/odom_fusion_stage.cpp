#include "amr/harness/odom_fusion_stage.hpp"

#include <string>

#include <Eigen/Core>

namespace amr::harness {

OdomFusionStage::OdomFusionStage(const fusion::OdomFusionParams& params, bool publish_tf)
    : fusion_(params), publish_tf_(publish_tf) {}

void OdomFusionStage::onStep(const StepOutput& out, Harness& harness) {
  if (publish_tf_ && !published_any_) {
    // The fused odometry starts at identity, as the wheel odometry does (the harness's
    // wheel_odom_tf writes the same at time 0): scans before the first wheel sample have a pose.
    (void)harness.tf().setTransform(
        {std::string(Harness::kOdomFrame), std::string(Harness::kBaseFrame), tf::TimePoint(0),
         geometry::Transform3::identity()},
        false);
    published_any_ = true;
    last_stamp_ns_ = 0;
  }
  std::size_t i = 0;
  std::size_t k = 0;
  while (i < out.imu.size() || k < out.odometry.size()) {
    const bool take_imu = k >= out.odometry.size() ||
                          (i < out.imu.size() && out.imu[i].stamp_ns < out.odometry[k].stamp_ns);
    if (take_imu) {
      const auto& s = out.imu[i++];
      fusion_.addImu(s.stamp_ns, s.angular_velocity_radps, s.linear_acceleration_mps2,
                     s.gyro_variance);
      continue;
    }
    const auto& o = out.odometry[k++];
    Eigen::Matrix3d cov;
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t c = 0; c < 3; ++c)
        cov(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
            o.twist_covariance[3 * r + c];
    const fusion::MeasurementResult result = fusion_.addWheelOdometry(o.stamp_ns, o.twist, &cov);
    wheel_pose_ = o.pose;
    if (result == fusion::MeasurementResult::kDroppedOld ||
        result == fusion::MeasurementResult::kDroppedNonFinite)
      continue;
    // As amr_odom_fusion: after each wheel update, never the same stamp twice.
    const fusion::OdometryEkf& ekf = fusion_.ekf();
    if (!publish_tf_ || !ekf.started()) continue;
    if (published_any_ && ekf.timeNs() <= last_stamp_ns_) continue;
    (void)harness.tf().setTransform(
        {std::string(Harness::kOdomFrame), std::string(Harness::kBaseFrame),
         tf::TimePoint(ekf.timeNs()), planarTransform(ekf.pose())},
        false);
    published_any_ = true;
    last_stamp_ns_ = ekf.timeNs();
  }
}

}  // namespace amr::harness
