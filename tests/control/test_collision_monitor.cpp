// The collision monitor against single points whose collision times follow from the geometry:
// the footprint's front edge is at x = 0.371 m.

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/collision_monitor.hpp"

namespace amr::control {
namespace {

CollisionMonitorParams params() {
  CollisionMonitorParams p;
  p.horizon_s = 0.5;
  p.time_step_s = 0.05;
  p.stop_margin_m = 0.05;
  p.slow_margin_m = 0.1;
  p.slow_factor = 0.4;
  p.max_age_s = 0.5;
  return p;
}

TEST(CollisionMonitor, StopsACommandThatWouldHitWithinTheHorizon) {
  // A point 0.3 m ahead of the front edge; at 1 m/s the stop zone (0.05 m) meets it after
  // 0.25 m, 0.25-0.3 s: within 0.5 s -> stop.
  const CollisionMonitor monitor(params());
  const std::vector<Eigen::Vector2d> points{{0.671, 0.0}};
  const MonitorResult r = monitor.check({1.0, 0.0, 0.0}, points, 0.1);
  EXPECT_EQ(r.state, MonitorState::kStop);
  EXPECT_EQ(r.reason, MonitorReason::kCollisionAhead);
  EXPECT_EQ(r.twist, geometry::Twist2{});
  EXPECT_GE(r.time_to_collision_s, 0.25 - 1e-9);
  EXPECT_LE(r.time_to_collision_s, 0.30 + 1e-9);
  EXPECT_NEAR(r.min_distance_m, 0.3, 1e-12);
}

TEST(CollisionMonitor, PassesACommandThatWouldNot) {
  // 0.2 m/s covers 0.1 m in 0.5 s: 0.2 m left, beyond both zones -> unchanged.
  const CollisionMonitor monitor(params());
  const std::vector<Eigen::Vector2d> points{{0.671, 0.0}};
  for (const geometry::Twist2 command :
       {geometry::Twist2{0.2, 0.0, 0.0}, geometry::Twist2{-1.0, 0.0, 0.0},
        geometry::Twist2{0.0, 1.0, 0.0}, geometry::Twist2{}}) {
    const MonitorResult r = monitor.check(command, points, 0.1);
    EXPECT_EQ(r.state, MonitorState::kPass) << command.vx << " " << command.vy;
    EXPECT_EQ(r.twist, command);
    EXPECT_EQ(r.time_to_collision_s, std::numeric_limits<double>::infinity());
  }
}

TEST(CollisionMonitor, SlowsInsideTheSlowDownZone) {
  // 0.4 m/s covers 0.2 m: 0.1 - 0.2 ... the point ends 0.1 m... ahead: with the point 0.38 m
  // ahead it ends 0.18 m away at 0.5 s? No: 0.38 - 0.2 = 0.18 > 0.1. Use 0.28 m ahead: it ends
  // 0.08 m away: inside the slow zone (0.1), outside the stop zone (0.05) -> 0.4 x command.
  const CollisionMonitor monitor(params());
  const std::vector<Eigen::Vector2d> points{{0.371 + 0.28, 0.0}};
  const MonitorResult r = monitor.check({0.4, 0.1, 0.0}, points, 0.1);
  EXPECT_EQ(r.state, MonitorState::kSlow);
  EXPECT_EQ(r.reason, MonitorReason::kSlowZone);
  EXPECT_NEAR(r.twist.vx, 0.16, 1e-12);
  EXPECT_NEAR(r.twist.vy, 0.04, 1e-12);
}

TEST(CollisionMonitor, StopsOnARotationThatSweepsTheCornerIntoAPoint) {
  // A point 0.115 m beside the left edge, near the front corner: turning counter-clockwise at
  // 2 rad/s swings the front-left corner (radius 0.468 m) through it within 0.5 s.
  const CollisionMonitor monitor(params());
  const std::vector<Eigen::Vector2d> points{{0.2, 0.4}};
  EXPECT_EQ(monitor.check({0.0, 0.0, 2.0}, points, 0.1).state, MonitorState::kStop);
}

TEST(CollisionMonitor, LetsTheRobotLeaveAPointAlreadyInTheStopZone) {
  const CollisionMonitor monitor(params());
  const std::vector<Eigen::Vector2d> points{{0.39, 0.0}};  // 0.019 m ahead
  EXPECT_EQ(monitor.check({-0.3, 0.0, 0.0}, points, 0.1).state, MonitorState::kPass);
  EXPECT_EQ(monitor.check({0.3, 0.0, 0.0}, points, 0.1).state, MonitorState::kStop);
}

TEST(CollisionMonitor, StaleOrMissingDataStops) {
  const CollisionMonitor monitor(params());
  const std::vector<Eigen::Vector2d> none;
  const MonitorResult old = monitor.check({0.2, 0, 0}, none, 0.6);
  EXPECT_EQ(old.state, MonitorState::kStop);
  EXPECT_EQ(old.reason, MonitorReason::kStaleData);
  EXPECT_EQ(monitor.check({0.2, 0, 0}, none, std::numeric_limits<double>::infinity()).reason,
            MonitorReason::kStaleData);
  EXPECT_EQ(monitor.check({0.2, 0, 0}, none, std::nan("")).reason, MonitorReason::kStaleData);
  EXPECT_EQ(monitor.check({0.2, 0, 0}, none, 0.4).state, MonitorState::kPass);
  EXPECT_EQ(monitor.check({std::nan(""), 0, 0}, none, 0.1).reason, MonitorReason::kInvalidCommand);
}

TEST(CollisionMonitor, ValidatesItsParameters) {
  CollisionMonitorParams p = params();
  EXPECT_TRUE(p.validate().empty());
  p.slow_margin_m = 0.01;  // < stop margin
  EXPECT_FALSE(p.validate().empty());
  p = params();
  p.time_step_s = 0.0001;  // 5000 steps
  EXPECT_FALSE(p.validate().empty());
  p = params();
  p.footprint = {{0, 0}, {1, 1}};
  EXPECT_THROW(CollisionMonitor monitor(p), std::invalid_argument);
}

}  // namespace
}  // namespace amr::control
