// The shared controller machinery: statuses, the goal check, speed scaling near obstacles and
// the goal, the limits keeping the direction, the heading modes, trap detection, parameters.
// The robot is held still (setState unchanged) so the commands follow from the inputs alone.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/factory.hpp"

namespace amr::control {
namespace {

std::vector<Pose2> line(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double yaw_end,
                        double step_m = 0.05) {
  std::vector<Pose2> path;
  const Eigen::Vector2d d = to - from;
  const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step_m)));
  const double yaw = std::atan2(d.y(), d.x());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = from + d * (static_cast<double>(i) / n);
    path.push_back({p.x(), p.y(), yaw});
  }
  path.push_back({to.x(), to.y(), yaw_end});
  return path;
}

DapfParams noRepulsion() {
  DapfParams d;
  d.eta_x = 0.0;
  d.eta_v = 0.0;
  return d;
}

TEST(Controller, StatusesWithoutInputs) {
  DapfController controller({}, {});
  ControlOutput out = controller.update(0.05);
  EXPECT_EQ(out.status, ControlStatus::kNoPath);
  const auto path = line({0, 0}, {3, 0}, 0.0);
  controller.setPath(path);
  EXPECT_EQ(controller.update(0.05).status, ControlStatus::kNoState);
  controller.setState({0, 0, 0}, {});
  EXPECT_EQ(controller.update(0.0).status, ControlStatus::kInvalidInput);
  EXPECT_EQ(controller.update(std::nan("")).status, ControlStatus::kInvalidInput);
  out = controller.update(0.05);
  EXPECT_EQ(out.status, ControlStatus::kFollowing);
  EXPECT_GT(out.twist.vx, 0.0);
  // 1.5 m to the local goal (1.5, 0), then 1.5 m of path.
  EXPECT_NEAR(out.distance_remaining_m, 3.0, 1e-9);
  controller.setState({1.0, 0.5, 0}, {});
  // Local goal at 1 + sqrt(2) on the path: 1.5 m to it, 3 - 2.414 m after it.
  EXPECT_NEAR(controller.update(0.05).distance_remaining_m, 1.5 + 3.0 - 1.0 - std::sqrt(2.0), 1e-9);
  controller.setPath({});
  out = controller.update(0.05);
  EXPECT_EQ(out.status, ControlStatus::kNoPath);
  EXPECT_EQ(out.twist, Twist2{});
  EXPECT_EQ(toString(ControlStatus::kGoalReached), "goal_reached");
}

TEST(Controller, GoalReachedGivesZeroAndTurnsInPlaceFirst) {
  DapfController controller({}, {});
  const auto path = line({0, 0}, {2, 0}, 1.0);
  controller.setPath(path);
  // Within xy (0.05 < 0.1) but 1 rad off the goal yaw: turn in place, counter-clockwise.
  controller.setState({1.95, 0.02, 0.0}, {});
  ControlOutput out = controller.update(0.05);
  EXPECT_EQ(out.status, ControlStatus::kFollowing);
  EXPECT_EQ(out.twist.vx, 0.0);
  EXPECT_EQ(out.twist.vy, 0.0);
  EXPECT_GT(out.twist.wz, 0.0);
  // The xy check is latched: 0.15 m off now, still only turning.
  controller.setState({1.85, 0.02, 0.5}, {});
  out = controller.update(0.05);
  EXPECT_EQ(out.twist.vx, 0.0);
  EXPECT_GT(out.twist.wz, 0.0);
  // Within both tolerances (0.15 rad): zero command, goal reached.
  controller.setState({1.95, 0.02, 0.9}, {});
  out = controller.update(0.05);
  EXPECT_EQ(out.status, ControlStatus::kGoalReached);
  EXPECT_EQ(out.twist, Twist2{});
}

TEST(Controller, VelocityLimitsKeepTheDirection) {
  // Path towards (10, 5) (direction 2:1), max_speed 1 m/s but |vx|, |vy| <= 0.3: the command
  // settles on (0.3, 0.15), and vx:vy is 2:1 at every step (from rest the jerk- and
  // acceleration-limited steps are along the same direction).
  ControllerParams params;
  params.max_speed_mps = 1.0;
  params.heading_mode = HeadingMode::kHold;
  params.velocity_limits.max_vx_mps = 0.3;
  params.velocity_limits.max_vy_mps = 0.3;
  DapfParams dapf = noRepulsion();
  dapf.g = 0.0;
  DapfController controller(params, dapf);
  const auto path = line({0, 0}, {10, 5}, 0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {});
  ControlOutput out;
  for (int i = 0; i < 50; ++i) {
    out = controller.update(0.05);
    ASSERT_GT(out.twist.vx, 0.0) << i;
    EXPECT_NEAR(out.twist.vx, 2.0 * out.twist.vy, 1e-12) << i;
    EXPECT_EQ(out.twist.wz, 0.0);
    EXPECT_TRUE(out.limited);
  }
  EXPECT_NEAR(out.twist.vx, 0.3, 1e-9);
  EXPECT_NEAR(out.twist.vy, 0.15, 1e-9);
}

TEST(Controller, AccelerationAndJerkLimits) {
  // From rest towards 0.5 m/s along x: the acceleration never exceeds 1 m/s^2 and changes by
  // at most 5 m/s^3 * 0.05 s per step.
  DapfController controller({}, noRepulsion());
  const auto path = line({0, 0}, {10, 0}, 0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {});
  double previous_v = 0.0;
  double previous_a = 0.0;
  for (int i = 0; i < 40; ++i) {
    const double v = controller.update(0.05).twist.vx;
    const double a = (v - previous_v) / 0.05;
    EXPECT_LE(std::abs(a), 1.0 + 1e-9) << i;
    EXPECT_LE(std::abs(a - previous_a), 5.0 * 0.05 + 1e-9) << i;
    previous_v = v;
    previous_a = a;
  }
  EXPECT_NEAR(previous_v, 0.5, 1e-9);
}

TEST(Controller, SlowsDownNearObstaclesAndNearTheGoal) {
  // eta_x = 0 isolates the slow-down. A point 0.2 m beside the footprint (y = 0.285 + 0.2):
  // factor 0.2 + 0.8 * (0.2 - 0.1) / (0.6 - 0.1) = 0.36, so 0.5 * 0.36 = 0.18 m/s.
  ControllerParams slow;
  slow.min_speed_factor = 0.2;
  DapfController near(slow, noRepulsion());
  const auto path = line({0, 0}, {10, 0}, 0.0);
  near.setPath(path);
  near.setState({0, 0, 0}, {});
  const std::vector<Eigen::Vector2d> points{{0.0, 0.485}};
  near.setObstacles(points);
  ControlOutput out;
  for (int i = 0; i < 60; ++i)
    out = near.update(0.05);
  EXPECT_NEAR(out.min_clearance_m, 0.2, 1e-12);
  EXPECT_NEAR(out.twist.vx, 0.18, 1e-9);
  EXPECT_NEAR(out.speed_scale, 0.36, 1e-9);

  // The goal 0.4 m ahead: |v| <= 0.5 * 0.4 / 0.8 = 0.25 m/s.
  DapfController goal({}, noRepulsion());
  const auto short_path = line({0, 0}, {0.4, 0}, 0.0);
  goal.setPath(short_path);
  goal.setState({0, 0, 0}, {});
  for (int i = 0; i < 60; ++i)
    out = goal.update(0.05);
  EXPECT_NEAR(out.twist.vx, 0.25, 1e-9);
}

TEST(Controller, HeadingModes) {
  // The path goes along +y, the robot faces +x, the goal is far.
  const auto path = line({0, 0}, {0, 8}, M_PI / 2);
  ControllerParams follow;
  follow.heading_mode = HeadingMode::kPathDirection;
  DapfController turning(follow, noRepulsion());
  turning.setPath(path);
  turning.setState({0, 0, 0}, {});
  ControlOutput out = turning.update(0.05);
  EXPECT_GT(out.twist.wz, 0.0);
  EXPECT_GT(out.twist.vy, 0.0);  // the Mecanum base moves sideways at once

  ControllerParams hold;
  hold.heading_mode = HeadingMode::kHold;
  DapfController holding(hold, noRepulsion());
  holding.setState({0, 0, 0}, {});
  holding.setPath(path);
  out = holding.update(0.05);
  EXPECT_EQ(out.twist.wz, 0.0);
  EXPECT_GT(out.twist.vy, 0.0);
  EXPECT_NEAR(out.twist.vx, 0.0, 1e-12);
}

TEST(Controller, DetectsNoProgressEscapesAndReportsStuck) {
  // The robot does not move (its state stays put): after the 4 s window a trap is reported,
  // the escape runs 3 s, and after more than max_escapes (3) traps the status is stuck.
  DapfController controller({}, {});
  const auto path = line({0, 0}, {5, 0}, 0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {});
  ControlOutput out;
  int first_escape = -1;
  int first_stuck = -1;
  for (int i = 0; i < 800 && first_stuck < 0; ++i) {
    out = controller.update(0.05);
    if (first_escape < 0 && out.status == ControlStatus::kEscaping) first_escape = i;
    if (out.status == ControlStatus::kStuck) first_stuck = i;
  }
  ASSERT_GE(first_escape, 0);
  EXPECT_NEAR(first_escape * 0.05, 4.0, 0.1);
  EXPECT_EQ(out.trap, TrapReason::kNoProgress);
  ASSERT_GE(first_stuck, 0);
  EXPECT_EQ(out.escapes, 4);
  EXPECT_EQ(controller.traps().size(), 4U);
  // The trap, where the robot sits, pushes it away from the goal's pull (backwards).
  EXPECT_LT(out.forces.escape.x(), 0.0);
  // A new path clears it all.
  controller.setPath(path);
  EXPECT_EQ(controller.update(0.05).status, ControlStatus::kFollowing);
  EXPECT_TRUE(controller.traps().empty());
}

TEST(Controller, WaitingForAClosingTrackIsNoTrap) {
  // The same standing robot, with a track 2 m ahead coming at it at 0.3 m/s (it stays 2 m
  // away: the robot waits on purpose) and track_hold_distance_m = 3: no escape in 8 s. Once
  // the track moves away, the 4 s window counts again.
  ControllerParams hold;
  hold.progress.track_hold_distance_m = 3.0;
  DapfController controller(hold, {});
  const auto path = line({0, 0}, {5, 0}, 0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {});
  const std::vector<Obstacle> closing{{{2.0, 0.0}, {-0.3, 0.0}, 0.3}};
  const std::vector<Obstacle> leaving{{{2.0, 0.0}, {0.3, 0.0}, 0.3}};
  controller.setTracks(closing);
  for (int i = 0; i < 160; ++i)
    EXPECT_NE(controller.update(0.05).status, ControlStatus::kEscaping) << i;
  controller.setTracks(leaving);
  int first_escape = -1;
  for (int i = 0; i < 120 && first_escape < 0; ++i) {
    if (controller.update(0.05).status == ControlStatus::kEscaping) first_escape = i;
  }
  EXPECT_NEAR(first_escape * 0.05, 4.0, 0.1);
}

TEST(Controller, SlowTracksAreDroppedEvenWhenFlaggedMoving) {
  // A static object the tracker flags moving with a noisy 0.1 m/s is no moving obstacle
  // (min_track_speed_mps 0.15); at 0.2 m/s it is.
  DapfController controller({}, {});
  const auto path = line({0, 0}, {5, 0}, 0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {0.5, 0.0, 0.0});
  perception::Track track;
  track.position_m = {1.671, 0.0};
  track.radius_m = 0.3;
  track.moving = true;
  track.velocity_mps = {-0.1, 0.0};
  std::vector<perception::Track> tracks{track};
  controller.setTracks(std::span<const perception::Track>(tracks));
  EXPECT_EQ(controller.update(0.05).forces.dynamic_along, Eigen::Vector2d::Zero());
  tracks[0].velocity_mps = {-0.2, 0.0};
  controller.setTracks(std::span<const perception::Track>(tracks));
  EXPECT_LT(controller.update(0.05).forces.dynamic_along.x(), -1.0);
}

TEST(Controller, DetectsOscillation) {
  // Back and forth by 0.1 m every step: 2 m travelled per second, no net progress.
  DapfController controller({}, {});
  const auto path = line({0, 0}, {5, 0}, 0.0);
  controller.setPath(path);
  ControlOutput out;
  for (int i = 0; i < 100 && out.status != ControlStatus::kEscaping; ++i) {
    controller.setState({(i % 2) * 0.1, 0, 0}, {});
    out = controller.update(0.05);
  }
  EXPECT_EQ(out.status, ControlStatus::kEscaping);
  EXPECT_EQ(out.trap, TrapReason::kOscillation);
}

TEST(Controller, ParametersAreValidated) {
  ControllerConfig config;
  EXPECT_TRUE(config.validate().empty());
  config.common.local_goal_distance_m = 0.0;
  EXPECT_FALSE(config.validate().empty());
  EXPECT_THROW(makeController(config), std::invalid_argument);
  config = {};
  config.dapf.rho0_m = -1.0;
  EXPECT_FALSE(config.validate().empty());
  config.algorithm = Algorithm::kApf;  // DAPF's parameters are not checked for APF
  EXPECT_TRUE(config.validate().empty());
  config.common.stop_distance_m = 0.7;  // >= slow_distance_m
  EXPECT_FALSE(config.validate().empty());
  DapfParams bad;
  bad.rho0_m = 0.0;
  EXPECT_THROW(DapfController({}, bad), std::invalid_argument);
  EXPECT_EQ(parseAlgorithm("dwa"), Algorithm::kDwa);
  EXPECT_EQ(parseAlgorithm("DAPF"), std::nullopt);
  for (const Algorithm a : {Algorithm::kDapf, Algorithm::kApf, Algorithm::kDwa}) {
    ControllerConfig c;
    c.algorithm = a;
    EXPECT_EQ(makeController(c)->name(), toString(a));
  }
}

}  // namespace
}  // namespace amr::control
