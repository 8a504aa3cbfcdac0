// Each recovery behaviour on a small kinematic loop: the body twist it asks for is integrated
// into the odom pose, so "turns by its angle" and "stops at 0.3 m" are measured, not assumed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/geometry/angles.hpp"
#include "amr/navigation/recovery.hpp"

namespace {

using amr::geometry::Pose2;
using namespace amr::navigation;

constexpr double kDt = 0.05;  // the navigator's 20 Hz

struct Loop {
  double now_s = 0.0;
  Pose2 pose{1.0, 2.0, 0.7};
  std::vector<Eigen::Vector2d> points_world;  // fixed obstacle points, odom
  std::vector<MovingObstacle> obstacles;      // body frame, given as is
  std::vector<RecoveryStep> steps;

  RecoveryInput input(std::vector<Eigen::Vector2d>& body) const {
    body.clear();
    const Pose2 inv = pose.inverse();
    for (const auto& p : points_world)
      body.push_back(inv.transformPoint(p));
    return RecoveryInput{
        .now_s = now_s, .odom_pose = pose, .points_body = body, .obstacles_body = obstacles};
  }
  // Runs until done or max_steps; integrates the twist in the body frame.
  RecoveryStep run(RecoveryBehavior& b, int max_steps = 2000) {
    std::vector<Eigen::Vector2d> body;
    b.start(input(body));
    RecoveryStep s;
    for (int i = 0; i < max_steps; ++i) {
      s = b.step(input(body));
      steps.push_back(s);
      if (s.status != RecoveryStatus::kRunning) return s;
      pose = pose * Pose2{s.twist.vx * kDt, s.twist.vy * kDt, s.twist.wz * kDt};
      now_s += kDt;
    }
    return s;
  }
};

TEST(ClearCostmap, AsksOnceAndSucceedsAtOnce) {
  ClearCostmapRecovery b;
  Loop loop;
  const RecoveryStep s = loop.run(b);
  EXPECT_EQ(s.status, RecoveryStatus::kSucceeded);
  EXPECT_TRUE(s.clear_local_costmap);
  EXPECT_EQ(loop.steps.size(), 1U);
  EXPECT_EQ(s.twist.vx, 0.0);
  std::vector<Eigen::Vector2d> body;
  EXPECT_FALSE(b.step(loop.input(body)).clear_local_costmap);  // not twice per run
  b.start(loop.input(body));
  EXPECT_TRUE(b.step(loop.input(body)).clear_local_costmap);  // again on the next run
}

TEST(Rotate, TurnsByItsAngleInPlace) {
  RotateParams p;
  p.angle_rad = 1.57;
  RotateRecovery b(p);
  Loop loop;
  const Pose2 start = loop.pose;
  const RecoveryStep s = loop.run(b);
  ASSERT_EQ(s.status, RecoveryStatus::kSucceeded) << s.reason;
  EXPECT_NEAR(amr::geometry::angleDifference(loop.pose.yaw, start.yaw), 1.57, 0.03);
  EXPECT_NEAR(b.turnedRad(), 1.57, 0.03);
  EXPECT_DOUBLE_EQ(loop.pose.x, start.x);
  EXPECT_DOUBLE_EQ(loop.pose.y, start.y);
  for (const RecoveryStep& st : loop.steps) {
    EXPECT_EQ(st.twist.vx, 0.0);
    EXPECT_EQ(st.twist.vy, 0.0);
    EXPECT_LE(st.twist.wz, p.speed_radps);
    if (st.status == RecoveryStatus::kRunning) {
      EXPECT_GE(st.twist.wz, p.min_speed_radps);
    }
  }
  EXPECT_EQ(s.twist.wz, 0.0);  // the last step stops
  EXPECT_DOUBLE_EQ(loop.steps.front().twist.wz, p.speed_radps);
}

TEST(Rotate, AFullTurnCountsThroughTheWrap) {
  RotateParams p;
  p.angle_rad = 2.0 * amr::geometry::kPi;
  p.max_duration_s = 20.0;  // 2 pi at 0.6 rad/s takes 10.5 s
  RotateRecovery b(p);
  Loop loop;
  loop.pose.yaw = 3.0;  // crosses +pi at once
  const RecoveryStep s = loop.run(b);
  ASSERT_EQ(s.status, RecoveryStatus::kSucceeded) << s.reason;
  EXPECT_NEAR(b.turnedRad(), 2.0 * amr::geometry::kPi, 0.03);
  EXPECT_NEAR(amr::geometry::angleDifference(loop.pose.yaw, 3.0), 0.0, 0.03);
}

TEST(Rotate, FailsWhenTheRobotDoesNotTurn) {
  RotateParams p;
  p.max_duration_s = 2.0;
  RotateRecovery b(p);
  Loop loop;
  std::vector<Eigen::Vector2d> body;
  b.start(loop.input(body));
  RecoveryStep s;
  for (int i = 0; i < 100; ++i) {  // the pose never changes: wheels blocked
    s = b.step(loop.input(body));
    if (s.status != RecoveryStatus::kRunning) break;
    loop.now_s += kDt;
  }
  EXPECT_EQ(s.status, RecoveryStatus::kFailed);
  EXPECT_NEAR(loop.now_s, 2.0, kDt + 1e-9);
  EXPECT_NE(s.reason.find("turned only 0.00 rad"), std::string::npos) << s.reason;
  EXPECT_EQ(s.twist.wz, 0.0);
}

TEST(BackOff, DrivesStraightBackThreeTenthsOfAMetre) {
  BackOffRecovery b(BackOffParams{});
  Loop loop;
  const Pose2 start = loop.pose;
  const RecoveryStep s = loop.run(b);
  ASSERT_EQ(s.status, RecoveryStatus::kSucceeded) << s.reason;
  const Eigen::Vector2d moved = loop.pose.translation() - start.translation();
  EXPECT_NEAR(moved.norm(), 0.3, 0.006);
  // Backwards along the heading: the displacement points opposite to it.
  EXPECT_NEAR(moved.normalized().dot(Eigen::Vector2d(std::cos(start.yaw), std::sin(start.yaw))),
              -1.0, 1e-9);
  EXPECT_DOUBLE_EQ(loop.pose.yaw, start.yaw);
  for (const RecoveryStep& st : loop.steps) {
    EXPECT_LE(st.twist.vx, 0.0);
    EXPECT_GE(st.twist.vx, -0.1);
    EXPECT_EQ(st.twist.vy, 0.0);
    EXPECT_EQ(st.twist.wz, 0.0);
  }
  EXPECT_DOUBLE_EQ(loop.steps.front().twist.vx, -0.1);
  EXPECT_EQ(s.twist.vx, 0.0);
}

TEST(BackOff, StopsEarlierWhenSomethingIsBehind) {
  BackOffParams p;  // rear edge 0.31 m behind base_footprint, 0.05 m clearance
  BackOffRecovery b(p);
  Loop loop;
  // A point 0.46 m behind the base, straight back: 0.15 m behind the rear edge, so the robot
  // may travel 0.10 m before the clearance is used up.
  const Pose2 start = loop.pose;
  loop.points_world.push_back(start.transformPoint(Eigen::Vector2d(-0.46, 0.1)));
  const RecoveryStep s = loop.run(b);
  ASSERT_EQ(s.status, RecoveryStatus::kFailed);
  EXPECT_NE(s.reason.find("obstacle"), std::string::npos) << s.reason;
  const double moved = (loop.pose.translation() - start.translation()).norm();
  EXPECT_NEAR(moved, 0.10, 0.006);
  EXPECT_NEAR(b.travelledM(), moved, 1e-9);
  EXPECT_EQ(s.twist.vx, 0.0);
}

TEST(BackOff, IgnoresPointsBesideOrAhead) {
  BackOffRecovery b(BackOffParams{});
  Loop loop;
  const Pose2 start = loop.pose;
  loop.points_world.push_back(start.transformPoint(Eigen::Vector2d(-0.5, 0.40)));  // beside
  loop.points_world.push_back(start.transformPoint(Eigen::Vector2d(0.35, 0.0)));   // ahead
  const RecoveryStep s = loop.run(b);
  EXPECT_EQ(s.status, RecoveryStatus::kSucceeded) << s.reason;
  EXPECT_NEAR((loop.pose.translation() - start.translation()).norm(), 0.3, 0.006);
}

TEST(BackOff, RefusesAtOnceWhenTouchingBehind) {
  BackOffRecovery b(BackOffParams{});
  Loop loop;
  loop.points_world.push_back(loop.pose.transformPoint(Eigen::Vector2d(-0.33, 0.0)));
  const RecoveryStep s = loop.run(b);
  EXPECT_EQ(s.status, RecoveryStatus::kFailed);
  EXPECT_EQ(loop.steps.size(), 1U);
  EXPECT_NE(s.reason.find("stopped after 0.00 m"), std::string::npos) << s.reason;
}

TEST(BackOff, RearFreeDistance) {
  BackOffRecovery b(BackOffParams{});
  const std::vector<Eigen::Vector2d> none;
  EXPECT_TRUE(std::isinf(b.rearFreeDistance(none)));
  const std::vector<Eigen::Vector2d> pts{{-1.0, 0.0}, {-0.8, 0.3}, {-0.5, 0.5}};
  // (-0.8, 0.3) is inside 0.29 + 0.05: 0.8 - 0.31 - 0.05 = 0.44.
  EXPECT_NEAR(b.rearFreeDistance(pts), 0.44, 1e-12);
}

TEST(Wait, EndsWhenTheMovingObstacleLeavesTheRadius) {
  WaitParams p;
  p.radius_m = 1.5;
  WaitRecovery b(p);
  Loop loop;
  // Head-on at 1 m, walking away sideways at 0.5 m/s: leaves the 1.5 m circle after
  // sqrt(1.5^2 - 1) / 0.5 = 2.24 s.
  loop.obstacles.push_back(
      MovingObstacle{.position_m = {1.0, 0.0}, .velocity_mps = {0.0, 0.5}, .moving = true});
  std::vector<Eigen::Vector2d> body;
  b.start(loop.input(body));
  RecoveryStep s;
  while (loop.now_s < 20.0) {
    s = b.step(loop.input(body));
    EXPECT_EQ(s.twist.vx, 0.0);
    EXPECT_EQ(s.twist.wz, 0.0);
    if (s.status != RecoveryStatus::kRunning) break;
    loop.now_s += kDt;
    loop.obstacles[0].position_m.y() += 0.5 * kDt;
  }
  EXPECT_EQ(s.status, RecoveryStatus::kSucceeded) << s.reason;
  EXPECT_NEAR(loop.now_s, std::sqrt(1.5 * 1.5 - 1.0) / 0.5, kDt + 1e-9);
}

TEST(Wait, GivesUpAfterTheMaximumWait) {
  WaitParams p;
  p.max_wait_s = 3.0;
  WaitRecovery b(p);
  Loop loop;
  loop.obstacles.push_back(
      MovingObstacle{.position_m = {0.8, 0.0}, .velocity_mps = {0.3, 0.0}, .moving = true});
  std::vector<Eigen::Vector2d> body;
  b.start(loop.input(body));
  RecoveryStep s;
  while (loop.now_s < 20.0) {
    s = b.step(loop.input(body));
    if (s.status != RecoveryStatus::kRunning) break;
    loop.now_s += kDt;
  }
  EXPECT_EQ(s.status, RecoveryStatus::kFailed);
  EXPECT_NEAR(loop.now_s, 3.0, kDt + 1e-9);
  EXPECT_NE(s.reason.find("0.80 m away after 3.0 s"), std::string::npos) << s.reason;
}

TEST(Wait, StaticOrSlowTracksDoNotHoldTheRobot) {
  WaitRecovery b(WaitParams{});
  Loop loop;
  loop.obstacles.push_back(
      MovingObstacle{.position_m = {0.5, 0.0}, .velocity_mps = {0.5, 0.0}, .moving = false});
  loop.obstacles.push_back(
      MovingObstacle{.position_m = {0.6, 0.0}, .velocity_mps = {0.01, 0.0}, .moving = true});
  const RecoveryStep s = loop.run(b);
  EXPECT_EQ(s.status, RecoveryStatus::kSucceeded);
  EXPECT_EQ(loop.steps.size(), 1U);
}

TEST(RecoveryParams, ValidateNamesTheBadValues) {
  RotateParams r;
  r.angle_rad = std::nan("");
  r.min_speed_radps = 1.0;
  const auto pr = r.validate();
  ASSERT_EQ(pr.size(), 2U);
  EXPECT_NE(pr[0].find("rotate.angle_rad"), std::string::npos);
  EXPECT_NE(pr[1].find("rotate.min_speed_radps"), std::string::npos);
  BackOffParams bo;
  bo.distance_m = -0.3;
  ASSERT_EQ(bo.validate().size(), 1U);
  EXPECT_NE(bo.validate()[0].find("back_off.distance_m"), std::string::npos);
  WaitParams w;
  w.max_wait_s = 0.0;
  ASSERT_EQ(w.validate().size(), 1U);
  EXPECT_TRUE(RotateParams{}.validate().empty());
  EXPECT_TRUE(BackOffParams{}.validate().empty());
  EXPECT_TRUE(WaitParams{}.validate().empty());
}

}  // namespace
