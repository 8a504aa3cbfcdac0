// The refuge planner (refuge.hpp) on hand-made point sets: a 2 m corridor (walls y = +-1, a point
// every 0.05 m) with or without a door gap, the robot at (3, 0) heading +x along the centre line,
// a 0.5 m disc (radius 0.25) coming head-on along it at 0.3 m/s from 7.5 m away.

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/potential_field.hpp"
#include "amr/control/refuge.hpp"
#include "amr/geometry/angles.hpp"

namespace amr::control {
namespace {

using Vec2 = Eigen::Vector2d;

struct Door {
  double x0_m = 0.0;
  double x1_m = 0.0;
  double side = 1.0;  // +1 north wall, -1 south wall
};

std::vector<Vec2> corridor(const std::vector<Door>& doors, double half_width_m = 1.0) {
  std::vector<Vec2> points;
  for (int i = 0; i <= 300; ++i) {
    const double x = -2.0 + 0.05 * i;
    for (const double side : {1.0, -1.0}) {
      bool gap = false;
      for (const Door& d : doors)
        gap = gap || (d.side == side && x > d.x0_m + 1e-9 && x < d.x1_m - 1e-9);
      if (!gap) points.emplace_back(x, side * half_width_m);
    }
  }
  // The jambs: the wall's thickness (0.15 m) at each door edge, and the room's far wall 3 m away.
  for (const Door& d : doors) {
    for (int k = 1; k <= 3; ++k) {
      points.emplace_back(d.x0_m, d.side * (half_width_m + 0.05 * k));
      points.emplace_back(d.x1_m, d.side * (half_width_m + 0.05 * k));
    }
  }
  return points;
}

std::vector<Vec2> straightPath(double x0_m, double x1_m) {
  std::vector<Vec2> path;
  for (double x = x0_m; x <= x1_m + 1e-9; x += 0.05)
    path.emplace_back(x, 0.0);
  return path;
}

// The disc's rim as the lidar would see it (its points move with the track).
void addRim(std::vector<Vec2>& points, const Vec2& centre, double radius_m) {
  for (int k = 0; k < 24; ++k) {
    const double a = 2.0 * M_PI * k / 24.0;
    points.push_back(centre + radius_m * Vec2(std::cos(a), std::sin(a)));
  }
}

double clearanceTo(const std::vector<Vec2>& points, const Vec2& centre, double yaw_rad) {
  const FootprintDistance footprint(defaultFootprint());
  const geometry::Pose2 pose{centre.x(), centre.y(), yaw_rad};
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& p : points)
    best = std::min(best, footprint.query(pose.inverse().transformPoint(p)).distance_m);
  return best;
}

// The footprint at the refuge to the disc's swept lane (the line y = lane_y, radius r).
double laneClearance(const Vec2& centre, double yaw_rad, double lane_y_m, double radius_m) {
  const geometry::Pose2 pose{centre.x(), centre.y(), yaw_rad};
  double nearest = std::numeric_limits<double>::infinity();
  for (const Vec2& v : defaultFootprint())
    nearest = std::min(nearest, std::abs(pose.transformPoint(v).y() - lane_y_m));
  return nearest - radius_m;
}

class Refuge : public testing::Test {
 protected:
  RefugePlanner planner{RefugeParams{}, defaultFootprint()};
  geometry::Pose2 robot{3.0, 0.0, 0.0};
  RefugeTrack track{Vec2(10.5, 0.0), Vec2(-0.3, 0.0), 0.25};

  const RefugeOutput& step(const std::vector<Vec2>& walls) {
    std::vector<Vec2> points = walls;
    addRim(points, track.position_m, track.radius_m);
    const std::vector<RefugeTrack> tracks{track};
    return planner.update(robot, points, tracks, 0.05);
  }
};

TEST_F(Refuge, InACorridorWithADoorTheRefugeIsInFrontOfTheDoor) {
  const std::vector<Vec2> walls = corridor({{4.5, 5.5, 1.0}});
  planner.setPath(straightPath(0.0, 14.0));
  const RefugeOutput& out = step(walls);
  ASSERT_EQ(out.state, RefugeState::kApproach);
  // Across the 1 m door the footprint fits turned by 90 degrees (0.2 m to each jamb; along the
  // corridor it would leave 0.13 m), with its side into the gap.
  EXPECT_NEAR(out.refuge_m.x(), 5.0, 0.06);
  EXPECT_GT(out.refuge_m.y(), 0.7);
  EXPECT_NEAR(std::abs(geometry::angleDifference(out.yaw_rad, 0.0)), M_PI / 2.0, 1e-9);
  EXPECT_GE(clearanceTo(walls, out.refuge_m, out.yaw_rad), RefugeParams{}.static_margin_m);
  EXPECT_GE(laneClearance(out.refuge_m, out.yaw_rad, 0.0, track.radius_m),
            RefugeParams{}.lane_margin_m);
  // First along the corridor to the door, then across.
  EXPECT_NEAR(out.target_m.x(), out.refuge_m.x(), 1e-9);
  EXPECT_NEAR(out.target_m.y(), 0.0, 1e-9);
}

TEST_F(Refuge, AWideDoorTakesTheRobotAtItsHeading) {
  const std::vector<Vec2> walls = corridor({{3.0, 4.5, -1.0}});
  planner.setPath(straightPath(0.0, 14.0));
  const RefugeOutput& out = step(walls);
  ASSERT_EQ(out.state, RefugeState::kApproach);
  EXPECT_GT(out.refuge_m.x(), 3.0);
  EXPECT_LT(out.refuge_m.x(), 4.5);
  EXPECT_LT(out.refuge_m.y(), -0.7);
  EXPECT_GE(clearanceTo(walls, out.refuge_m, out.yaw_rad), RefugeParams{}.static_margin_m);
}

TEST_F(Refuge, PrefersARefugeAheadToOneBehind) {
  robot = {4.0, 0.0, 0.0};
  track.position_m = Vec2(11.0, 0.0);
  const std::vector<Vec2> walls = corridor({{2.5, 4.0, 1.0}, {5.0, 6.5, -1.0}});
  planner.setPath(straightPath(0.0, 14.0));
  const RefugeOutput& out = step(walls);
  ASSERT_EQ(out.state, RefugeState::kApproach);
  EXPECT_GT(out.refuge_m.x(), 5.0);
  EXPECT_LT(out.refuge_m.y(), 0.0);
}

TEST_F(Refuge, BehindWhenTheOneAheadCannotBeReachedInTime) {
  robot = {4.0, 0.0, 0.0};
  // 3.5 m away at 0.5 m/s: the door ahead (1.5 m on, then across) is too far.
  track = {Vec2(7.5, 0.0), Vec2(-0.5, 0.0), 0.25};
  const std::vector<Vec2> walls = corridor({{2.0, 3.5, 1.0}, {5.0, 6.5, -1.0}});
  planner.setPath(straightPath(0.0, 14.0));
  const RefugeOutput& out = step(walls);
  ASSERT_EQ(out.state, RefugeState::kApproach);
  EXPECT_LT(out.refuge_m.x(), 3.5);
  EXPECT_GT(out.refuge_m.y(), 0.0);
}

TEST_F(Refuge, NoDoorNoRefuge) {
  // The field then steps out of the lane as far as the walls let it (the DAPF's sidestep).
  planner.setPath(straightPath(0.0, 14.0));
  EXPECT_EQ(step(corridor({})).state, RefugeState::kNone);
}

TEST_F(Refuge, RoomToPassNeedsNoRefuge) {
  planner.setPath(straightPath(0.0, 14.0));
  EXPECT_EQ(step(corridor({}, 2.0)).state, RefugeState::kIdle);
}

TEST_F(Refuge, ATrackGoingTheSameWayOrAcrossIsNoThreat) {
  planner.setPath(straightPath(0.0, 14.0));
  const std::vector<Vec2> walls = corridor({{4.5, 5.5, 1.0}});
  track.velocity_mps = Vec2(0.3, 0.0);
  EXPECT_EQ(step(walls).state, RefugeState::kIdle);
  track.velocity_mps = Vec2(0.0, 0.5);
  EXPECT_EQ(step(walls).state, RefugeState::kIdle);
}

TEST_F(Refuge, HoldsUntilTheTrackHasPassedThenLeavesTheWayItCame) {
  const std::vector<Vec2> walls = corridor({{4.5, 5.5, 1.0}});
  planner.setPath(straightPath(0.0, 14.0));
  ASSERT_EQ(step(walls).state, RefugeState::kApproach);
  const Vec2 refuge = planner.output().refuge_m;
  const double yaw = planner.output().yaw_rad;
  // The robot is carried to the refuge; the track comes on.
  robot = {refuge.x(), refuge.y(), yaw};
  bool held = false;
  while (track.position_m.x() > refuge.x() - 0.9) {
    track.position_m += track.velocity_mps * 0.05;
    const RefugeOutput& out = step(walls);
    ASSERT_TRUE(out.active()) << "x " << track.position_m.x();
    ASSERT_NE(out.state, RefugeState::kLeave) << "the track is not past yet";
    held = held || out.state == RefugeState::kHold;
    EXPECT_EQ(out.target_m, refuge);
  }
  EXPECT_TRUE(held);
  // Past the footprint by the margin: back to the corridor's line, then turned back to +x.
  for (int i = 0; i < 60 && planner.output().state != RefugeState::kLeave; ++i) {
    track.position_m += track.velocity_mps * 0.05;
    (void)step(walls);
  }
  ASSERT_EQ(planner.output().state, RefugeState::kLeave);
  EXPECT_NEAR(planner.output().target_m.x(), refuge.x(), 1e-6);
  EXPECT_NEAR(planner.output().target_m.y(), 0.0, 1e-6);
  EXPECT_NEAR(planner.output().yaw_rad, yaw, 1e-9);
  robot = {refuge.x(), 0.0, yaw};
  EXPECT_EQ(step(walls).state, RefugeState::kLeave);
  EXPECT_NEAR(planner.output().yaw_rad, 0.0, 1e-9);  // turn back here
  robot = {refuge.x(), 0.0, 0.05};
  EXPECT_EQ(step(walls).state, RefugeState::kIdle);
}

TEST_F(Refuge, ATrackLostFromViewIsPredictedAndTheLaneMustBeClear) {
  const std::vector<Vec2> walls = corridor({{4.5, 5.5, 1.0}});
  planner.setPath(straightPath(0.0, 14.0));
  ASSERT_EQ(step(walls).state, RefugeState::kApproach);
  const Vec2 refuge = planner.output().refuge_m;
  robot = {refuge.x(), refuge.y(), planner.output().yaw_rad};
  // The tracker drops the track (its moving flag) while the box is still 1.5 m away and stops:
  // its points stay in the lane, so the robot holds past the prediction and the lost timeout.
  track.position_m = Vec2(refuge.x() + 1.5, 0.0);
  ASSERT_TRUE(step(walls).active());
  std::vector<Vec2> points = walls;
  addRim(points, track.position_m, track.radius_m);
  for (int i = 0; i < 200; ++i)
    ASSERT_TRUE(planner.update(robot, points, {}, 0.05).active()) << i;
  // The box gone: the lane is clear, the prediction long past: the robot leaves.
  EXPECT_EQ(planner.update(robot, walls, {}, 0.05).state, RefugeState::kLeave);
}

TEST(RefugeParams, Validate) {
  EXPECT_TRUE(RefugeParams{}.validate().empty());
  RefugeParams p;
  p.head_on_cos = 0.0;
  p.lateral_step_m = 0.0;
  p.max_hold_s = -1.0;
  EXPECT_EQ(p.validate().size(), 3U);
  EXPECT_THROW(RefugePlanner(p, defaultFootprint()), std::invalid_argument);
}

// In the controller: the DAPF drives to the refuge (status yielding, no trap); the static DAPF
// (eta_V = 0) takes none, as APF and DWA.
TEST(RefugeInTheController, TheDapfYieldsAndTheStaticDapfDoesNot) {
  const std::vector<Vec2> walls = corridor({{4.5, 5.5, 1.0}});
  std::vector<geometry::Pose2> path;
  for (const Vec2& p : straightPath(0.0, 14.0))
    path.push_back({p.x(), p.y(), 0.0});
  for (const double eta_v : {5.0, 0.0}) {
    DapfParams dapf;
    dapf.eta_v = eta_v;
    DapfController controller({}, dapf);
    controller.setPath(path);
    controller.setState({3.0, 0.0, 0.0}, {});
    std::vector<Vec2> points = walls;
    addRim(points, Vec2(10.5, 0.0), 0.25);
    controller.setObstacles(points);
    const std::vector<Obstacle> tracks{{Vec2(10.5, 0.0), Vec2(-0.3, 0.0), 0.25}};
    controller.setTracks(tracks);
    const ControlOutput out = controller.update(0.05);
    if (eta_v > 0.0) {
      EXPECT_EQ(out.status, ControlStatus::kYielding);
      EXPECT_EQ(out.refuge, RefugeState::kApproach);
      EXPECT_NEAR(out.local_goal_m.x(), 5.0, 0.06);  // first along the corridor to the door
      EXPECT_GT(out.twist.vx, 0.0);
    } else {
      EXPECT_EQ(out.refuge, RefugeState::kIdle);
    }
  }
}

}  // namespace
}  // namespace amr::control
