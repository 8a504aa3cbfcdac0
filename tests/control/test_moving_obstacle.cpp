// The velocity term on a head-on encounter: a disc of radius 0.3 m comes towards the robot at
// 0.5 m/s, 0.1 m off the path's line; its points (every 0.05 m of its rim) and its track are
// given each step as they are (no perception). DAPF with eta_V > 0 and the static DAPF
// (eta_V = 0) run the same encounter.

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/potential_field.hpp"

namespace amr::control {
namespace {

struct Encounter {
  double min_clearance_m = std::numeric_limits<double>::infinity();
  bool reached = false;
};

Encounter headOn(double eta_v, double obstacle_speed_mps, double offset_m) {
  DapfParams dapf;
  dapf.eta_v = eta_v;
  DapfController controller({}, dapf);
  std::vector<Pose2> path;
  for (int i = 0; i <= 160; ++i)
    path.push_back({0.05 * i, 0.0, 0.0});
  controller.setPath(path);
  const FootprintDistance footprint(defaultFootprint());
  constexpr double kDt = 0.05;
  constexpr double kRadius = 0.3;
  Pose2 pose{0, 0, 0};
  Twist2 twist;
  Eigen::Vector2d centre(6.0, offset_m);
  const Eigen::Vector2d velocity(-obstacle_speed_mps, 0.0);
  std::vector<Eigen::Vector2d> rim;
  Encounter result;
  for (double t = 0.0; t < 40.0; t += kDt) {
    rim.clear();
    const int n = static_cast<int>(std::ceil(2 * M_PI * kRadius / 0.05));
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      rim.push_back(centre + kRadius * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    controller.setState(pose, twist);
    controller.setObstacles(rim);
    const std::vector<Obstacle> tracks{{centre, velocity, kRadius}};
    controller.setTracks(tracks);
    const ControlOutput out = controller.update(kDt);
    if (out.status == ControlStatus::kGoalReached) {
      result.reached = true;
      break;
    }
    twist = out.twist;
    pose = pose * geometry::expSE2(twist, kDt);
    if (centre.x() > -3.0) centre += velocity * kDt;  // it leaves the scene behind the robot
    const double d = footprint.query(pose.inverse().transformPoint(centre)).distance_m - kRadius;
    result.min_clearance_m = std::min(result.min_clearance_m, d);
  }
  return result;
}

TEST(MovingObstacle, VelocityTermKeepsMoreClearanceHeadOn) {
  // Default eta_V (5), the obstacle 0, 0.1 and 0.3 m off the line, at 0.3 and 0.5 m/s: DAPF
  // passes with more than 0.15 m and strictly more than the static DAPF. Exactly on the line
  // V_perp of (4.17) is zero by symmetry; the sidestep (dynamic_min_sin) picks the right.
  for (const double offset : {0.0, 0.1, 0.3}) {
    for (const double speed : {0.3, 0.5}) {
      const Encounter dynamic = headOn(DapfParams{}.eta_v, speed, offset);
      const Encounter still = headOn(0.0, speed, offset);
      std::printf(
          "offset %.1f m, obstacle %.1f m/s: DAPF clearance %.3f m (goal %d), static DAPF %.3f m "
          "(goal %d)\n",
          offset, speed, dynamic.min_clearance_m, dynamic.reached, still.min_clearance_m,
          still.reached);
      EXPECT_TRUE(dynamic.reached) << offset << " " << speed;
      EXPECT_GT(dynamic.min_clearance_m, 0.15) << offset << " " << speed;
      EXPECT_GT(dynamic.min_clearance_m, still.min_clearance_m) << offset << " " << speed;
    }
  }
}

}  // namespace
}  // namespace amr::control
