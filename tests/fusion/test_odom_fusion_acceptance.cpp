// Issue 11, odometry acceptance: the simulator's gyro bias and encoder slip on, a scripted 60 s
// in cim_lab (corridor_static) with turns; at the end the fused yaw error against ground truth
// is at most half the wheel-only one, and the position error is smaller too.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "amr/fusion/odom_fusion.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/harness/harness.hpp"
#include "amr/harness/odom_fusion_stage.hpp"

namespace amr::fusion {
namespace {

using harness::Harness;
using harness::HarnessConfig;
using harness::OdomFusionStage;

struct Segment {
  double end_s;
  double vx_world, vy_world, wz;  // world-frame velocity (m/s) and turn rate (rad/s)
};

// Forward, rotate in place, lateral, arcs, with stops in between; it stays in the corridor
// between the start (x = 1) and box_a (x = 6), clear of the walls (y = +-1).
const std::vector<Segment> kScript = {
    {3.0, 0.0, 0.0, 0.0},   {9.0, 0.5, 0.0, 0.0},    {11.0, 0.0, 0.0, 0.0},
    {18.0, 0.0, 0.0, 0.8},  {24.0, 0.0, -0.08, 0.0}, {36.0, -0.22, 0.0, 0.5},
    {38.0, 0.0, 0.0, 0.0},  {45.0, 0.3, 0.06, -0.6}, {52.0, -0.25, 0.0, -1.0},
    {57.0, 0.0, 0.05, 0.4}, {60.0, 0.0, 0.0, 0.0},
};

geometry::Twist2 scripted(double t_s, const Harness& h) {
  const auto it = std::find_if(kScript.begin(), kScript.end(),
                               [t_s](const Segment& s) { return t_s < s.end_s; });
  if (it == kScript.end()) return {};
  const double yaw = h.world().truth().pose.yaw;  // a world-frame script, driven in body frame
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return {c * it->vx_world + s * it->vy_world, -s * it->vx_world + c * it->vy_world, it->wz};
}

struct Errors {
  double wheel_yaw_rad, fused_yaw_rad, wheel_pos_m, fused_pos_m;
  std::uint64_t collisions;
};

Errors drive(std::uint64_t seed) {
  HarnessConfig config;
  config.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/corridor_static.yaml";
  config.seed = seed;
  config.wheel_odom_tf = false;
  config.world.lidar.enabled = false;  // this test needs only the IMU and the encoders
  config.world.camera.enabled = false;
  // The simulator's defaults, as the issue asks: gyro bias (initial 0.002 rad/s, walking at a
  // BMI055's steady-temperature rate), per-sample encoder slip and the per-wheel scale error of
  // a Mecanum base (2 %) are all on.
  Harness h(config);
  const geometry::Pose2 start = h.world().truth().pose;
  auto stage = std::make_shared<OdomFusionStage>(OdomFusionParams{});
  h.addStage(stage);
  h.setCommandSource(scripted);
  h.runFor(60.0);
  const geometry::Pose2 truth = start.inverse() * h.world().truth().pose;  // in odom
  const geometry::Pose2 wheel = stage->wheelPose();
  const geometry::Pose2 fused = stage->fusion().ekf().pose();
  return {std::abs(geometry::angleDifference(wheel.yaw, truth.yaw)),
          std::abs(geometry::angleDifference(fused.yaw, truth.yaw)),
          std::hypot(wheel.x - truth.x, wheel.y - truth.y),
          std::hypot(fused.x - truth.x, fused.y - truth.y),
          static_cast<std::uint64_t>(h.metrics()["collisions"])};
}

TEST(OdomFusionAcceptance, FusedYawErrorIsAtMostHalfTheWheelOnlyOneAndPositionIsBetter) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Errors e = drive(seed);
    std::printf(
        "seed %llu after 60 s: yaw error wheel-only %.4f rad, fused %.4f rad (ratio %.2f); "
        "position error wheel-only %.3f m, fused %.3f m\n",
        static_cast<unsigned long long>(seed), e.wheel_yaw_rad, e.fused_yaw_rad,
        e.fused_yaw_rad / e.wheel_yaw_rad, e.wheel_pos_m, e.fused_pos_m);
    EXPECT_EQ(e.collisions, 0u) << "the script must stay clear of the walls";
    EXPECT_LE(e.fused_yaw_rad, 0.5 * e.wheel_yaw_rad) << "seed " << seed;
    EXPECT_LT(e.fused_pos_m, e.wheel_pos_m) << "seed " << seed;
  }
}

}  // namespace
}  // namespace amr::fusion
