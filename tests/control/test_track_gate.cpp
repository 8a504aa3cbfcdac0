// The crossing gate (libs/control track_gate.hpp) against hand-worked cases. A straight path
// along x, the default footprint (front and back 0.371 m, half-width 0.285 m), max speed
// 0.5 m/s, accel 1 m/s^2; margin 0.04 m, so a person (r 0.25 m) at x = 3 occupies the sections
// |arc - 3| <= 0.29: the samples (0.05 m grid) 2.75 .. 3.25, the last free one 2.70.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/control/collision_monitor.hpp"
#include "amr/control/controller.hpp"
#include "amr/control/track_gate.hpp"

namespace {

using amr::control::CrossingParams;
using amr::control::GateResult;
using amr::control::Obstacle;
using amr::control::TrackGate;
using Eigen::Vector2d;

CrossingParams params() {
  CrossingParams p;
  p.enabled = true;
  p.margin_m = 0.04;
  p.go_accel_mps2 = 1.0;
  p.track_latency_s = 0.0;
  p.step_m = 0.05;
  p.stop_margin_m = 0.2;
  p.decel_mps2 = 0.8;
  p.time_margin_s = 0.1;
  p.entry_window_s = 0.6;
  p.zone_memory_s = 8.0;
  return p;
}

class Gate : public testing::Test {
 protected:
  Gate() : gate_(params(), amr::control::defaultFootprint(), 0.5, 1.0) {}
  // One step at time t_s (the gate counts dt), the robot at (x, 0) moving at speed along x.
  GateResult at(double t_s, double x, double speed, const std::vector<Obstacle>& tracks) {
    const double dt = t_s - t_s_;
    t_s_ = t_s;
    return gate_.update(dt, path_, 0, {x, 0.0}, {speed, 0.0}, tracks);
  }
  static Obstacle crosser(double y, double speed = 1.0) { return {{3.0, y}, {0.0, speed}, 0.25}; }
  TrackGate gate_;
  std::vector<Vector2d> path_{{0.0, 0.0}, {10.0, 0.0}};
  double t_s_ = 0.0;
};

// The person 2 m south of the path, coming at 1 m/s: it occupies the section at 2.75 from
// t = 2 - 0.285 - sqrt(0.29^2 - 0.25^2) = 1.568 s to 2.432 s. The robot at x = 2, 0.5 m/s, would
// be there from (2.75 - 2.371) / 0.5 = 0.758 s to 2.242 s: a conflict. Its front stops 0.2 m
// before the last free sample (2.70): centre at 2.70 - 0.2 - 0.371 = 2.129, so
// v <= sqrt(2 * 0.8 * 0.129) = 0.4543.
TEST_F(Gate, ATrackCrossingAheadStopsTheRobotBeforeItsStrip) {
  const GateResult r = at(0.05, 2.0, 0.5, {crosser(-2.0)});
  EXPECT_NEAR(r.stop_arc_m, 2.129, 1e-9);
  EXPECT_NEAR(r.speed_cap_mps, std::sqrt(2.0 * 0.8 * 0.129), 1e-9);
  EXPECT_TRUE(r.yielding);
  EXPECT_FALSE(r.inside);
  // Standing at the stop arc: the cap is 0.
  const GateResult waiting = at(0.1, 2.129, 0.0, {crosser(-1.95)});
  EXPECT_NEAR(waiting.speed_cap_mps, 0.0, 1e-6);
  EXPECT_TRUE(waiting.yielding);
  // Farther back (x = 1), the person 3 m away (at 2.75 from 2.568 s, the robot from 2.758 s):
  // the cap is above the max speed, it brakes later, not yielding yet.
  const GateResult far = at(0.15, 1.0, 0.5, {crosser(-3.0)});
  EXPECT_NEAR(far.speed_cap_mps, std::sqrt(2.0 * 0.8 * 1.129), 1e-9);
  EXPECT_FALSE(far.yielding);
}

// The same person 1 m north of the path, walking away: its occupancy is in the past.
TEST_F(Gate, ATrackThatHasPassedLetsTheRobotGo) {
  const GateResult r = at(0.05, 2.0, 0.5, {crosser(1.0)});
  EXPECT_TRUE(std::isinf(r.speed_cap_mps));
  EXPECT_FALSE(r.yielding);
  EXPECT_EQ(r.zones, 0u);
}

// The robot at x = 3 covers 2.629 .. 3.371, the person's strip 2.75 .. 3.25, and the person
// arrives in (1 - 0.575) s: the robot does not stop there, moving or standing.
TEST_F(Gate, ARobotInsideTheStripDoesNotStopInside) {
  const GateResult moving = at(0.05, 3.0, 0.5, {crosser(-1.0)});
  EXPECT_TRUE(moving.inside);
  EXPECT_TRUE(std::isinf(moving.speed_cap_mps));
  EXPECT_FALSE(moving.yielding);
  const GateResult standing = at(0.1, 3.0, 0.0, {crosser(-1.0)});
  EXPECT_TRUE(standing.inside);
  EXPECT_TRUE(std::isinf(standing.speed_cap_mps));
}

// Front at 2.621 at 0.5 m/s: 0.079 m to the last free sample, braking needs 0.125 m. Stopping
// would leave it in the strip, so it goes on.
TEST_F(Gate, ARobotThatCannotStopBeforeTheStripGoesOn) {
  const GateResult r = at(0.05, 2.25, 0.5, {crosser(-1.0)});
  EXPECT_TRUE(r.inside);
  EXPECT_TRUE(std::isinf(r.speed_cap_mps));
}

// A person in the strip at t = 0.05 s (y = 0) marks a crossing zone (x = 3); it leaves the
// sections at 0.05 + (0.285 + 0.29) = 0.625 s. The robot at x = 1.5 (0.5 m/s) gets its front to
// the zone (2.70) at 0.05 + 0.829 / 0.5 = 1.708 s, later than 0.625 + 0.6: it must not enter
// (cap sqrt(2 * 0.8 * (2.129 - 1.5)) = 1.003), though no track is in the way.
TEST_F(Gate, ARememberedZoneIsEnteredOnlyRightAfterACrosser) {
  GateResult r = at(0.05, 1.5, 0.5, {crosser(0.0)});
  EXPECT_EQ(r.zones, 1u);
  EXPECT_NEAR(r.speed_cap_mps, std::sqrt(2.0 * 0.8 * 0.629), 1e-9);
  // No track in sight: at x = 2 the cap binds as for a visible crosser.
  r = at(1.0, 2.0, 0.5, {});
  EXPECT_NEAR(r.speed_cap_mps, std::sqrt(2.0 * 0.8 * 0.129), 1e-9);
  EXPECT_TRUE(r.yielding);
  // Waiting at the stop arc.
  r = at(4.0, 2.129, 0.0, {});
  EXPECT_NEAR(r.speed_cap_mps, 0.0, 1e-6);
  // The next crosser at y = 0 (t = 5): it leaves at 5.575 s. From rest the front needs
  // 0.5 s + 0.075 / 0.5 = 0.65 s to the zone, 5.65 <= 5.575 + 0.6: go. Nor does the person
  // conflict: the robot reaches the section at 2.75 after sqrt(2 * 0.25) = 0.707 s, the person
  // left it at 0.432 s (+ 0.1 s margin).
  r = at(5.0, 2.129, 0.0, {crosser(0.0)});
  EXPECT_TRUE(std::isinf(r.speed_cap_mps));
  EXPECT_FALSE(r.yielding);
  // Had it stayed: 2 s later it may not go in any more.
  r = at(7.0, 2.129, 0.0, {});
  EXPECT_NEAR(r.speed_cap_mps, 0.0, 1e-6);
  EXPECT_TRUE(r.yielding);
  // 8 s after the last crosser the zone is forgotten.
  r = at(13.1, 2.129, 0.0, {});
  EXPECT_EQ(r.zones, 0u);
  EXPECT_TRUE(std::isinf(r.speed_cap_mps));
}

// A track along the path (head-on) is the field's sidestep; a slow one (a static box with a
// noisy velocity) does not count either.
TEST_F(Gate, HeadOnAndSlowTracksAreNotCrossers) {
  GateResult r = at(0.05, 2.0, 0.5, {{{5.0, 0.0}, {-0.5, 0.0}, 0.25}});
  EXPECT_TRUE(std::isinf(r.speed_cap_mps));
  EXPECT_EQ(r.zones, 0u);
  r = at(0.1, 2.0, 0.5, {crosser(-0.5, 0.2)});
  EXPECT_TRUE(std::isinf(r.speed_cap_mps));
  EXPECT_EQ(r.zones, 0u);
}

// The collision monitor with track_points (defaults: 0.5 s horizon in 0.05 s steps, stop margin
// 0.05 m, slow margin 0.15 m, the default footprint, front edge at 0.371 m), the robot at 0.5 m/s
// forward: in 0.5 s its front reaches 0.621 m.
TEST(MonitorTrackPoints, APersonWalkingAwayDoesNotSlowTheRobot) {
  const amr::control::CollisionMonitor monitor{amr::control::CollisionMonitorParams{}};
  const amr::geometry::Twist2 forward{0.5, 0.0, 0.0};
  // The person's rim 0.75 m ahead: standing, 0.129 m from the front at 0.5 s: slow zone.
  const std::vector<Vector2d> rim{{0.75, 0.0}};
  EXPECT_EQ(monitor.check(forward, rim, 0.0).state, amr::control::MonitorState::kSlow);
  // Walking away at 1 m/s, the rim is at 1.25 m then: nothing.
  const std::vector<amr::control::MovingDisc> away{{{1.0, 0.0}, {1.0, 0.0}, 0.25}};
  EXPECT_EQ(monitor.check(forward, rim, 0.0, away).state, amr::control::MonitorState::kPass);
}

// A person crossing at x = 0.6 m, 0.8 m to the right, at 1 m/s; its rim point (0.6, -0.55).
// Standing it is beside the footprint's band (0.285 + 0.15): no zone. Moving with the track it is
// at (0.6, -0.15) at 0.4 s, when the front is at 0.571: 0.029 m < 0.05, a stop (at 0.35 s it was
// 0.054 m).
TEST(MonitorTrackPoints, APersonWalkingIntoThePathStopsTheRobot) {
  const amr::control::CollisionMonitor monitor{amr::control::CollisionMonitorParams{}};
  const amr::geometry::Twist2 forward{0.5, 0.0, 0.0};
  const std::vector<Vector2d> rim{{0.6, -0.55}};
  EXPECT_EQ(monitor.check(forward, rim, 0.0).state, amr::control::MonitorState::kPass);
  const std::vector<amr::control::MovingDisc> crossing{{{0.6, -0.8}, {0.0, 1.0}, 0.25}};
  const amr::control::MonitorResult r = monitor.check(forward, rim, 0.0, crossing);
  EXPECT_EQ(r.state, amr::control::MonitorState::kStop);
  EXPECT_NEAR(r.time_to_collision_s, 0.4, 1e-9);
  // Standing still is no worse than the person walking into the robot: no stop reason.
  EXPECT_EQ(monitor.check({}, rim, 0.0, crossing).state, amr::control::MonitorState::kPass);
  // Off: the points stay where they are.
  amr::control::CollisionMonitorParams off;
  off.track_points = false;
  EXPECT_EQ(amr::control::CollisionMonitor{off}.check(forward, rim, 0.0, crossing).state,
            amr::control::MonitorState::kPass);
}

TEST(CrossingParams, ValidateRejectsBadValues) {
  EXPECT_TRUE(CrossingParams{}.validate().empty());
  CrossingParams p;
  p.step_m = 0.0;
  p.decel_mps2 = -1.0;
  p.min_crossing_angle_rad = 2.0;
  EXPECT_EQ(p.validate().size(), 3u);
  amr::control::ControllerParams c;
  c.crossing.horizon_s = std::nan("");
  EXPECT_FALSE(c.validate().empty());
}

}  // namespace
