// The odometry fusion (libs/fusion OdomFusion: wheels + IMU gyro) as a harness stage, as the
// real graph runs amr_odom_fusion: IMU and wheel samples of a step in stamp order, and after
// each wheel sample odom -> base_footprint into the harness's tf (set
// HarnessConfig::wheel_odom_tf false, and keep the World's IMU on).
#pragma once

#include <cstdint>
#include <string_view>

#include "amr/fusion/odom_fusion.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/harness/harness.hpp"

namespace amr::harness {

class OdomFusionStage : public Stage {
 public:
  // publish_tf: write odom -> base_footprint into the harness's tf (the node's publish_tf).
  // Throws std::invalid_argument when params.validate() reports errors.
  explicit OdomFusionStage(const fusion::OdomFusionParams& params = {}, bool publish_tf = true);
  std::string_view name() const override { return "odom_fusion"; }
  void onStep(const StepOutput& out, Harness& harness) override;

  const fusion::OdomFusion& fusion() const { return fusion_; }
  // The latest wheel-only pose (the base's own odometry), for comparison.
  const geometry::Pose2& wheelPose() const { return wheel_pose_; }

 private:
  fusion::OdomFusion fusion_;
  bool publish_tf_;
  geometry::Pose2 wheel_pose_;
  bool published_any_ = false;
  std::int64_t last_stamp_ns_ = 0;
};

}  // namespace amr::harness
