// The local goal of thesis 4.2.3 / 5.2: where the path leaves the circle around the robot,
// searched forward only.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/local_goal.hpp"

namespace amr::control {
namespace {

using geometry::Pose2;

std::vector<Pose2> polyline(const std::vector<Eigen::Vector2d>& corners, double step_m) {
  std::vector<Pose2> path;
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector2d d = corners[i + 1] - corners[i];
    const int n = static_cast<int>(std::ceil(d.norm() / step_m));
    const double yaw = std::atan2(d.y(), d.x());
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = corners[i] + d * (static_cast<double>(k) / n);
      path.push_back({p.x(), p.y(), yaw});
    }
  }
  path.push_back({corners.back().x(), corners.back().y(), 0.0});
  return path;
}

TEST(LocalGoal, CircleIntersectionOnAStraightPath) {
  LocalGoalTracker tracker;
  const auto path = polyline({{0, 0}, {10, 0}}, 0.1);
  tracker.setPath(path);
  // Robot at the start, radius 1.5: (1.5, 0).
  LocalGoal g = tracker.update({0, 0}, 1.5);
  EXPECT_NEAR(g.position_m.x(), 1.5, 1e-9);
  EXPECT_NEAR(g.position_m.y(), 0.0, 1e-12);
  EXPECT_NEAR(g.arc_m, 1.5, 1e-9);
  EXPECT_FALSE(g.at_goal);
  // Robot at (1, 0.5): (x - 1)^2 + 0.5^2 = 1.5^2 -> x = 1 + sqrt(2).
  g = tracker.update({1, 0.5}, 1.5);
  EXPECT_NEAR(g.position_m.x(), 1.0 + std::sqrt(2.0), 1e-9);
  // Ahead of the local goal by more than the radius (2.41 -> robot at 4.5): the search goes on
  // from where the path re-enters the circle, to (6, 0).
  g = tracker.update({4.5, 0.0}, 1.5);
  EXPECT_NEAR(g.position_m.x(), 6.0, 1e-9);
  // The end within the circle: the local goal is the final goal.
  g = tracker.update({9.0, 0.0}, 1.5);
  EXPECT_TRUE(g.at_goal);
  EXPECT_NEAR(g.position_m.x(), 10.0, 1e-12);
}

TEST(LocalGoal, TurnsTheCorner) {
  // (0,0) -> (2,0) -> (2,2), robot at (1.5, 0), radius 1: the first segment ends inside the
  // circle, the second leaves it where 0.5^2 + y^2 = 1: y = sqrt(0.75).
  LocalGoalTracker tracker;
  const auto path = polyline({{0, 0}, {2, 0}, {2, 2}}, 0.25);
  tracker.setPath(path);
  tracker.update({0, 0}, 1.0);
  const LocalGoal& g = tracker.update({1.5, 0}, 1.0);
  EXPECT_NEAR(g.position_m.x(), 2.0, 1e-9);
  EXPECT_NEAR(g.position_m.y(), std::sqrt(0.75), 1e-9);
  EXPECT_NEAR(g.path_yaw_rad, M_PI / 2, 1e-9);
}

TEST(LocalGoal, MovesWithTheMapToOdomCorrectionAndKeepsItsPlace) {
  // The path came into odom with one map -> odom; a newer one moves it by `correction`.
  LocalGoalTracker tracker;
  tracker.setPath(polyline({{0, 0}, {10, 0}}, 0.05));
  tracker.update({4.0, 0.0}, 1.5);
  ASSERT_NEAR(tracker.current().arc_m, 5.5, 1e-9);
  const Pose2 correction{0.1, 0.2, 0.05};
  tracker.transform(correction);
  const Eigen::Vector2d moved = correction.transformPoint({5.5, 0.0});
  EXPECT_NEAR(tracker.current().position_m.x(), moved.x(), 1e-12);
  EXPECT_NEAR(tracker.current().position_m.y(), moved.y(), 1e-12);
  EXPECT_NEAR(tracker.current().arc_m, 5.5, 1e-12);
  EXPECT_NEAR(tracker.current().path_yaw_rad, 0.05, 1e-12);
  EXPECT_NEAR(tracker.finalPose().x, correction.transformPoint({10.0, 0.0}).x(), 1e-12);
  EXPECT_NEAR(tracker.finalPose().yaw, 0.05, 1e-12);
  EXPECT_NEAR(tracker.length(), 10.0, 1e-9);
  // The robot 2 m on along the moved path: the local goal goes on from its place.
  const LocalGoal& g = tracker.update(correction.transformPoint({6.0, 0.0}), 1.5);
  EXPECT_NEAR(g.arc_m, 7.5, 1e-9);
  const Eigen::Vector2d expected = correction.transformPoint({7.5, 0.0});
  EXPECT_NEAR(g.position_m.x(), expected.x(), 1e-9);
  EXPECT_NEAR(g.position_m.y(), expected.y(), 1e-9);

  // The same moved path given anew (setPath) would search from its start, 6 m behind the robot
  // (beyond the 2 radii the search reaches), and hold there: why a correction is not a new path.
  std::vector<Pose2> path = polyline({{0, 0}, {10, 0}}, 0.05);
  for (Pose2& q : path)
    q = correction * q;
  LocalGoalTracker fresh;
  fresh.setPath(path);
  EXPECT_NEAR(fresh.update(correction.transformPoint({6.0, 0.0}), 1.5).arc_m, 0.0, 1e-12);
}

TEST(LocalGoal, MovesMonotonicallyAsTheRobotAdvances) {
  // A wiggly path; the robot advances along it with lateral noise, sometimes stepping back:
  // the arc length of the local goal never decreases, and it reaches the end.
  std::vector<Eigen::Vector2d> corners;
  for (int i = 0; i <= 20; ++i)
    corners.emplace_back(0.5 * i, 0.4 * std::sin(0.7 * i));
  LocalGoalTracker tracker;
  const auto path = polyline(corners, 0.05);
  tracker.setPath(path);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  double last_arc = 0.0;
  for (std::size_t i = 0; i < path.size(); i += 2) {
    const std::size_t back = (i % 10 == 0 && i >= 6) ? i - 6 : i;  // a step back now and then
    const Eigen::Vector2d robot =
        path[back].translation() + Eigen::Vector2d(noise(rng), noise(rng));
    const LocalGoal& g = tracker.update(robot, 1.0);
    EXPECT_GE(g.arc_m, last_arc) << i;
    // Never more than the radius ahead of the robot's own place on the path, plus the noise.
    last_arc = g.arc_m;
  }
  EXPECT_TRUE(tracker.update(path.back().translation(), 1.0).at_goal);
  EXPECT_NEAR(last_arc, tracker.length(), 1.0);
}

TEST(LocalGoal, NeverJumpsToALaterLegThatPassesNearby) {
  // Out 3 m and back on a parallel leg 0.5 m away: from the start, the local goal is on the
  // outgoing leg (1, 0), not on the return leg beside the robot.
  LocalGoalTracker tracker;
  const auto path = polyline({{0, 0}, {3, 0}, {3, 0.5}, {0, 0.5}}, 0.1);
  tracker.setPath(path);
  const LocalGoal& g = tracker.update({0, 0}, 1.0);
  EXPECT_NEAR(g.position_m.x(), 1.0, 1e-9);
  EXPECT_NEAR(g.position_m.y(), 0.0, 1e-12);
  EXPECT_NEAR(g.arc_m, 1.0, 1e-9);
}

TEST(LocalGoal, HoldsWhenThePathIsOutOfReach) {
  // Pushed 3 m off the path (no path within 2 radii of arc ahead comes within the circle): the
  // local goal stays where it was (drawing the robot back).
  LocalGoalTracker tracker;
  const auto path = polyline({{0, 0}, {10, 0}}, 0.1);
  tracker.setPath(path);
  tracker.update({1, 0}, 1.0);
  const LocalGoal& g = tracker.update({3, 3}, 1.0);
  EXPECT_NEAR(g.position_m.x(), 2.0, 1e-9);
}

TEST(LocalGoal, DegeneratePaths) {
  LocalGoalTracker tracker;
  tracker.setPath({});
  EXPECT_TRUE(tracker.empty());
  const std::vector<Pose2> single{{2, 3, 0.5}};
  tracker.setPath(single);
  EXPECT_TRUE(tracker.current().at_goal);
  EXPECT_NEAR(tracker.update({0, 0}, 1.0).position_m.x(), 2.0, 1e-12);
  const std::vector<Pose2> repeated{{0, 0, 0}, {0, 0, 0}, {1, 0, 0.3}};
  tracker.setPath(repeated);
  const LocalGoal& g = tracker.update({0, 0}, 0.5);
  EXPECT_NEAR(g.position_m.x(), 0.5, 1e-12);
}

}  // namespace
}  // namespace amr::control
