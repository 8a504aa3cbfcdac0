// One suite for every controller (DAPF, APF, DWA) on small closed loops: the command moves the
// robot exactly (pose * exp(twist dt)), the obstacles are fixed point sets seen all at once.
// Free space: the goal is reached within its tolerances. A wall across the path: the robot
// never touches it. An L-shaped corridor: the path is followed around the corner without
// touching a wall.

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/factory.hpp"
#include "amr/geometry/angles.hpp"

namespace amr::control {
namespace {

std::vector<Pose2> polyline(const std::vector<Eigen::Vector2d>& corners, double yaw_end) {
  std::vector<Pose2> path;
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector2d d = corners[i + 1] - corners[i];
    const int n = static_cast<int>(std::ceil(d.norm() / 0.05));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = corners[i] + d * (static_cast<double>(k) / n);
      path.push_back({p.x(), p.y(), std::atan2(d.y(), d.x())});
    }
  }
  path.push_back({corners.back().x(), corners.back().y(), yaw_end});
  return path;
}

void addSegment(std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& a,
                const Eigen::Vector2d& b) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.05));
  for (int k = 0; k <= n; ++k)
    points.push_back(a + (b - a) * (static_cast<double>(k) / n));
}

struct LoopRun {
  bool reached = false;
  bool escaped = false;  // the status was `escaping` at some point
  bool stuck = false;    // ... `stuck`
  double time_s = 0.0;
  double min_clearance_m = std::numeric_limits<double>::infinity();
  Pose2 final_pose;
};

LoopRun simulate(Controller& controller, const std::vector<Pose2>& path,
                 const std::vector<Eigen::Vector2d>& points, Pose2 pose, double duration_s) {
  constexpr double kDt = 0.05;
  const FootprintDistance footprint(defaultFootprint());
  controller.setPath(path);
  controller.setObstacles(points);
  LoopRun run;
  Twist2 twist;
  for (double t = 0.0; t < duration_s; t += kDt) {
    controller.setState(pose, twist);
    const ControlOutput out = controller.update(kDt);
    run.escaped = run.escaped || out.status == ControlStatus::kEscaping;
    run.stuck = run.stuck || out.status == ControlStatus::kStuck;
    if (out.status == ControlStatus::kGoalReached) {
      run.reached = true;
      run.time_s = t;
      break;
    }
    twist = out.twist;
    pose = pose * geometry::expSE2(twist, kDt);
    const Pose2 inverse = pose.inverse();
    for (const Eigen::Vector2d& p : points) {
      run.min_clearance_m =
          std::min(run.min_clearance_m, footprint.query(inverse.transformPoint(p)).distance_m);
    }
  }
  run.final_pose = pose;
  return run;
}

class EveryController : public ::testing::TestWithParam<Algorithm> {
 protected:
  std::unique_ptr<Controller> make() const {
    ControllerConfig config;
    config.algorithm = GetParam();
    return makeController(config);
  }
};

TEST_P(EveryController, FreeSpaceReachesTheGoal) {
  auto controller = make();
  const auto path = polyline({{0, 0}, {2, 0.5}, {4, 1.5}}, 0.5);
  const LoopRun run = simulate(*controller, path, {}, {0, 0, 0}, 40.0);
  ASSERT_TRUE(run.reached) << controller->name() << " ended at " << run.final_pose.x << ", "
                           << run.final_pose.y;
  EXPECT_LE(std::hypot(run.final_pose.x - 4.0, run.final_pose.y - 1.5), 0.1);
  EXPECT_LE(std::abs(geometry::angleDifference(0.5, run.final_pose.yaw)), 0.15);
  // 4.4 m of path at <= 0.5 m/s: at least 8.8 s, and not wandering.
  EXPECT_GT(run.time_s, 8.5);
  EXPECT_LT(run.time_s, 25.0) << controller->name();
}

TEST_P(EveryController, NeverDrivesIntoAWall) {
  // A wall across the path at x = 2 (y in [-3, 3]); the path (and the goal) lie behind it.
  auto controller = make();
  std::vector<Eigen::Vector2d> wall;
  addSegment(wall, {2.0, -3.0}, {2.0, 3.0});
  const auto path = polyline({{0, 0}, {4, 0}}, 0.0);
  const LoopRun run = simulate(*controller, path, wall, {0, 0, 0}, 30.0);
  EXPECT_FALSE(run.reached);
  EXPECT_GT(run.min_clearance_m, 0.02) << controller->name();
  EXPECT_LT(run.final_pose.x + 0.371, 2.0);
}

TEST_P(EveryController, FollowsAnLShapedCorridor) {
  // A 1.6 m wide corridor along x to x = 5, then along +y; the path runs on its centre line.
  auto controller = make();
  std::vector<Eigen::Vector2d> walls;
  addSegment(walls, {-1.0, -0.8}, {5.8, -0.8});  // outer wall, bottom
  addSegment(walls, {5.8, -0.8}, {5.8, 5.0});    // outer wall, right
  addSegment(walls, {-1.0, 0.8}, {4.2, 0.8});    // inner wall, top
  addSegment(walls, {4.2, 0.8}, {4.2, 5.0});     // inner wall, left
  const auto path = polyline({{0, 0}, {5, 0}, {5, 4}}, M_PI / 2);
  const LoopRun run = simulate(*controller, path, walls, {0, 0, 0}, 60.0);
  EXPECT_TRUE(run.reached) << controller->name() << " ended at " << run.final_pose.x << ", "
                           << run.final_pose.y;
  EXPECT_GT(run.min_clearance_m, 0.05) << controller->name();
}

TEST_P(EveryController, GetsPastAShortWallAcrossThePath) {
  // A wall 1.2 m wide straight across the path at x = 2, the goal 2 m behind it: a symmetric
  // local minimum for a field. The field controllers detect the trap and escape around it (the
  // virtual repulsive point and the tangential field: about 40 s). DWA's 1.5 s rollouts do not
  // see around it and it has no field to escape with: it must report `stuck` so that the
  // navigator replans.
  auto controller = make();
  std::vector<Eigen::Vector2d> wall;
  addSegment(wall, {2.0, -0.6}, {2.0, 0.6});
  const auto path = polyline({{0, 0}, {4, 0}}, 0.0);
  const LoopRun run = simulate(*controller, path, wall, {0, 0, 0}, 90.0);
  EXPECT_GT(run.min_clearance_m, 0.02) << controller->name();
  if (GetParam() == Algorithm::kDwa) {
    EXPECT_TRUE(run.stuck);
    return;
  }
  EXPECT_TRUE(run.escaped) << controller->name();
  EXPECT_TRUE(run.reached) << controller->name() << " ended at " << run.final_pose.x << ", "
                           << run.final_pose.y;
}

INSTANTIATE_TEST_SUITE_P(Control, EveryController,
                         ::testing::Values(Algorithm::kDapf, Algorithm::kApf, Algorithm::kDwa),
                         [](const ::testing::TestParamInfo<Algorithm>& param_info) {
                           return std::string(toString(param_info.param));
                         });

}  // namespace
}  // namespace amr::control
