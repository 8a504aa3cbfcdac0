// The goal state machine step by step: what it publishes (in order), what it asks of the planner
// and the controller, and why a goal ends. Time is the test's; the planner's and the
// controller's answers are given by hand, recovery twists are integrated into the odom pose.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "amr/navigation/navigator.hpp"

namespace {

using amr::geometry::Pose2;
using namespace amr::navigation;

constexpr double kDt = 0.05;

class NavigatorTest : public ::testing::Test {
 protected:
  void make() { nav = std::make_unique<Navigator>(params); }
  void SetUp() override { make(); }

  static Goal goal(const std::string& id, double x = 5.0, double y = 1.0) {
    Goal g;
    g.goal_id = id;
    g.client_id = "amr goal@test:1";
    g.frame_id = "map";
    g.target = Pose2{x, y, 0.5};
    return g;
  }

  NavigatorOutput tick(double dt = kDt) {
    now += dt;
    nav->setOdomPose(pose, speed);
    last = nav->update(now);
    if (last.plan == PlanCommand::kSend) request_id = last.plan_request.request_id;
    if (last.recovery)
      pose = pose * Pose2{last.recovery_twist.vx * dt, last.recovery_twist.vy * dt,
                          last.recovery_twist.wz * dt};
    return last;
  }
  void planner(PlannerState state, const std::string& reason = "", double length_m = 4.2) {
    nav->setPlannerStatus(PlannerFeedback{request_id, state, reason, length_m});
  }
  // Submits `id` and answers as the planner does until the goal is FOLLOWING.
  void follow(const std::string& id) {
    nav->submitGoal(goal(id));
    tick();
    planner(PlannerState::kPlanning);
    tick();
    planner(PlannerState::kOk);
    tick();
    ASSERT_EQ(nav->status().state, GoalState::kFollowing);
    ASSERT_EQ(nav->status().goal_id, id);
  }
  // Ticks while RECOVERING (the twist moves the robot); returns the kinds run.
  std::vector<RecoveryKind> recover(int max_ticks = 2000) {
    std::vector<RecoveryKind> kinds;
    for (int i = 0; i < max_ticks && nav->status().state == GoalState::kRecovering; ++i) {
      tick();
      if (last.recovery && (kinds.empty() || kinds.back() != *last.recovery))
        kinds.push_back(*last.recovery);
    }
    return kinds;
  }
  static std::vector<GoalState> states(const NavigatorOutput& out) {
    std::vector<GoalState> s;
    for (const Status& st : out.publish)
      s.push_back(st.state);
    return s;
  }
  static bool noticed(const NavigatorOutput& out, const std::string& text) {
    for (const auto& n : out.notices) {
      if (n.find(text) != std::string::npos) return true;
    }
    return false;
  }

  NavigatorParams params;
  std::unique_ptr<Navigator> nav;
  double now = 100.0;
  Pose2 pose{0.0, 0.0, 0.0};
  double speed = 0.0;
  NavigatorOutput last;
  std::string request_id;
};

using S = GoalState;

TEST_F(NavigatorTest, StatesAreTheMessageConstants) {
  EXPECT_EQ(static_cast<int>(S::kIdle), 0);
  EXPECT_EQ(static_cast<int>(S::kAccepted), 1);
  EXPECT_EQ(static_cast<int>(S::kPlanning), 2);
  EXPECT_EQ(static_cast<int>(S::kFollowing), 3);
  EXPECT_EQ(static_cast<int>(S::kRecovering), 4);
  EXPECT_EQ(static_cast<int>(S::kSucceeded), 5);
  EXPECT_EQ(static_cast<int>(S::kFailed), 6);
  EXPECT_EQ(static_cast<int>(S::kCanceled), 7);
  EXPECT_EQ(static_cast<int>(S::kRejected), 8);
  EXPECT_TRUE(isTerminal(S::kRejected));
  EXPECT_FALSE(isTerminal(S::kRecovering));
  EXPECT_EQ(toString(S::kFollowing), "FOLLOWING");
}

TEST_F(NavigatorTest, AGoalGoesThroughPlanningAndFollowingToSucceeded) {
  EXPECT_EQ(tick().status.state, S::kIdle);
  nav->submitGoal(goal("g1"));
  tick();
  // The planner is asked first; nothing is published before its verdict.
  EXPECT_EQ(last.plan, PlanCommand::kSend);
  EXPECT_EQ(last.plan_request.request_id, "g1#1");
  EXPECT_EQ(last.plan_request.frame_id, "map");
  EXPECT_DOUBLE_EQ(last.plan_request.target.x, 5.0);
  EXPECT_TRUE(last.publish.empty());
  EXPECT_FALSE(last.controller_enabled);

  tick();  // no answer yet: still nothing
  EXPECT_TRUE(last.publish.empty());
  EXPECT_EQ(last.plan, PlanCommand::kNone);

  planner(PlannerState::kPlanning);
  const double accepted_s = now + kDt;
  tick();
  EXPECT_EQ(states(last), (std::vector<S>{S::kAccepted, S::kPlanning}));
  EXPECT_EQ(last.publish[0].goal_id, "g1");
  EXPECT_EQ(last.publish[0].client_id, "amr goal@test:1");
  EXPECT_DOUBLE_EQ(last.publish[0].elapsed_s, 0.0);
  EXPECT_LT(last.publish[0].distance_remaining_m, 0.0);  // unknown
  EXPECT_FALSE(last.controller_enabled);

  planner(PlannerState::kOk, "", 4.2);
  tick();
  EXPECT_EQ(states(last), (std::vector<S>{S::kFollowing}));
  EXPECT_TRUE(last.controller_enabled);
  EXPECT_DOUBLE_EQ(last.xy_tolerance_m, params.default_xy_tolerance_m);
  EXPECT_DOUBLE_EQ(last.yaw_tolerance_rad, params.default_yaw_tolerance_rad);
  EXPECT_DOUBLE_EQ(last.status.distance_remaining_m, 4.2);  // the path's length

  speed = 0.4;
  pose.x = 0.5;
  nav->setControllerProgress(ControllerProgress{.distance_remaining_m = 3.7});
  tick();
  EXPECT_TRUE(last.publish.empty());  // no change: the node publishes at its steady rate
  EXPECT_DOUBLE_EQ(last.status.distance_remaining_m, 3.7);
  EXPECT_DOUBLE_EQ(last.status.speed_mps, 0.4);
  EXPECT_NEAR(last.status.elapsed_s, now - accepted_s, 1e-9);

  nav->setControllerProgress(
      ControllerProgress{.distance_remaining_m = 0.05, .goal_reached = true});
  tick();
  EXPECT_EQ(states(last), (std::vector<S>{S::kSucceeded}));
  EXPECT_TRUE(last.publish[0].reason.empty());
  EXPECT_DOUBLE_EQ(last.publish[0].distance_remaining_m, 0.0);
  EXPECT_EQ(last.plan, PlanCommand::kClear);
  EXPECT_FALSE(last.controller_enabled);
  EXPECT_FALSE(nav->hasActiveGoal());
  EXPECT_EQ(last.status.state, S::kSucceeded);
}

TEST_F(NavigatorTest, GoalToleranceAndTimeoutOverrideTheDefaults) {
  Goal g = goal("g1");
  g.xy_tolerance_m = 0.3;
  g.yaw_tolerance_rad = -1.0;  // any heading: passed on as given
  nav->submitGoal(g);
  tick();
  planner(PlannerState::kOk);
  tick();
  EXPECT_EQ(states(last), (std::vector<S>{S::kAccepted, S::kPlanning, S::kFollowing}));
  EXPECT_DOUBLE_EQ(last.xy_tolerance_m, 0.3);
  EXPECT_DOUBLE_EQ(last.yaw_tolerance_rad, -1.0);
}

TEST_F(NavigatorTest, AGoalInAnotherFrameIsRejectedWithoutAsking) {
  Goal g = goal("g1");
  g.frame_id = "odom";
  nav->submitGoal(g);
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kRejected}));
  EXPECT_EQ(last.publish[0].reason, "goal frame 'odom' is not the navigator's frame 'map'");
  EXPECT_EQ(last.plan, PlanCommand::kNone);
  EXPECT_EQ(last.status.state, S::kRejected);
  // A repeat gets the same answer, and still nothing is planned.
  nav->submitGoal(g);
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kRejected}));
  EXPECT_EQ(last.plan, PlanCommand::kNone);
}

TEST_F(NavigatorTest, BadGoalsAreRejectedWithTheirReason) {
  struct Case {
    Goal g;
    std::string reason;
  };
  std::vector<Case> cases;
  Goal nan_pose = goal("a");
  nan_pose.target.x = std::nan("");
  cases.push_back({nan_pose, "goal pose is not finite"});
  Goal no_id = goal("");
  cases.push_back({no_id, "goal has no goal_id"});
  Goal bad_tol = goal("b");
  bad_tol.xy_tolerance_m = -0.1;
  cases.push_back({bad_tol, "xy_tolerance_m must be >= 0"});
  Goal bad_timeout = goal("c");
  bad_timeout.timeout_s = -1.0;
  cases.push_back({bad_timeout, "timeout_s must be >= 0"});
  for (const Case& c : cases) {
    nav->submitGoal(c.g);
    tick();
    ASSERT_EQ(states(last), (std::vector<S>{S::kRejected})) << c.reason;
    EXPECT_EQ(last.publish[0].reason, c.reason);
    EXPECT_EQ(last.plan, PlanCommand::kNone);
  }
}

TEST_F(NavigatorTest, ARejectedGoalDoesNotDisturbTheRunningOne) {
  follow("g1");
  Goal g = goal("bad");
  g.frame_id = "base_link";
  nav->submitGoal(g);
  tick();
  EXPECT_EQ(states(last), (std::vector<S>{S::kRejected}));
  EXPECT_EQ(last.plan, PlanCommand::kNone);
  EXPECT_TRUE(last.controller_enabled);
  EXPECT_EQ(last.status.goal_id, "g1");  // the steady-rate status stays the running goal's
  EXPECT_EQ(last.status.state, S::kFollowing);
}

TEST_F(NavigatorTest, ThePlannerRefusingTheGoalIsARejection) {
  nav->submitGoal(goal("wall"));
  tick();
  planner(PlannerState::kRejectedBlocked,
          "goal cell (10, 4) is lethal, no free cell within 0.25 m");
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kRejected}));  // never ACCEPTED
  EXPECT_EQ(last.publish[0].reason,
            "planner: goal cell (10, 4) is lethal, no free cell within 0.25 m");
  EXPECT_FALSE(nav->hasActiveGoal());
  nav->submitGoal(goal("off"));
  tick();
  planner(PlannerState::kRejectedOutsideMap, "goal (50, 1) is outside the costmap");
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kRejected}));
  EXPECT_EQ(last.publish[0].reason, "planner: goal (50, 1) is outside the costmap");
}

TEST_F(NavigatorTest, NoPlannerAnswerIsARejectionAfterTheAnswerTimeout) {
  nav->submitGoal(goal("g1"));
  tick();
  const double sent_s = now;
  while (last.publish.empty() && now < sent_s + 10.0)
    tick();
  EXPECT_NEAR(now - sent_s, params.planner_answer_timeout_s, kDt + 1e-9);
  ASSERT_EQ(states(last), (std::vector<S>{S::kRejected}));
  EXPECT_EQ(last.publish[0].reason, "no answer from the planner within 2 s");
  EXPECT_EQ(last.plan, PlanCommand::kClear);
}

TEST_F(NavigatorTest, AnswersForAnotherRequestAreIgnored) {
  nav->submitGoal(goal("g1"));
  tick();
  nav->setPlannerStatus(PlannerFeedback{"other#1", PlannerState::kOk, "", 1.0});
  nav->setPlannerStatus(PlannerFeedback{"", PlannerState::kOk, "", 1.0});  // a /goal_pose goal
  tick();
  EXPECT_TRUE(last.publish.empty());
}

TEST_F(NavigatorTest, RepeatsAreAnsweredNeverRestarted) {
  nav->submitGoal(goal("g1"));
  tick();
  nav->submitGoal(goal("g1"));  // while the planner has not answered: no answer, no new request
  tick();
  EXPECT_TRUE(last.publish.empty());
  EXPECT_EQ(last.plan, PlanCommand::kNone);
  planner(PlannerState::kOk);
  tick();
  ASSERT_EQ(nav->status().state, S::kFollowing);
  const double elapsed = nav->status().elapsed_s;
  for (int i = 0; i < 3; ++i) {
    nav->submitGoal(goal("g1"));
    tick();
    ASSERT_EQ(states(last), (std::vector<S>{S::kFollowing}));
    EXPECT_EQ(last.plan, PlanCommand::kNone);
    EXPECT_TRUE(last.controller_enabled);
  }
  EXPECT_NEAR(nav->status().elapsed_s, elapsed + 3 * kDt, 1e-9);  // the clock was not reset
  nav->setControllerProgress(ControllerProgress{.goal_reached = true});
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kSucceeded}));
  nav->submitGoal(goal("g1"));  // after the end: the final status again
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kSucceeded}));
  EXPECT_EQ(last.plan, PlanCommand::kNone);
  EXPECT_FALSE(nav->hasActiveGoal());
}

TEST_F(NavigatorTest, TheHistoryOfFinishedGoalsIsBounded) {
  params.history_size = 2;
  make();
  for (const char* id : {"a", "b", "c"}) {
    Goal g = goal(id);
    g.frame_id = "odom";
    nav->submitGoal(g);
    tick();
  }
  Goal a = goal("a");  // forgotten: handled as new (valid now), so it goes to the planner
  nav->submitGoal(a);
  tick();
  EXPECT_EQ(last.plan, PlanCommand::kSend);
}

TEST_F(NavigatorTest, ANewGoalPreemptsTheRunningOne) {
  follow("g1");
  const std::string old_request = request_id;
  nav->submitGoal(goal("g2", 2.0, 3.0));
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kCanceled}));
  EXPECT_EQ(last.publish[0].goal_id, "g1");
  EXPECT_EQ(last.publish[0].reason, "preempted by g2");
  EXPECT_EQ(last.plan, PlanCommand::kSend);  // replaces the planner's goal
  EXPECT_EQ(last.plan_request.request_id, "g2#1");
  EXPECT_DOUBLE_EQ(last.plan_request.target.y, 3.0);
  EXPECT_FALSE(last.controller_enabled);
  // The planner's last answer for g1 does not accept g2.
  nav->setPlannerStatus(PlannerFeedback{old_request, PlannerState::kOk, "", 1.0});
  tick();
  EXPECT_TRUE(last.publish.empty());
  planner(PlannerState::kPlanning);
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kAccepted, S::kPlanning}));
  EXPECT_EQ(last.publish[0].goal_id, "g2");
  // g1 is finished: its repeat is answered CANCELED and does not come back.
  nav->submitGoal(goal("g1"));
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kCanceled}));
  EXPECT_EQ(last.publish[0].goal_id, "g1");
  EXPECT_EQ(nav->status().goal_id, "g2");
}

TEST_F(NavigatorTest, PreemptingAGoalTheplannerHasNotAnsweredCancelsItToo) {
  nav->submitGoal(goal("g1"));
  tick();
  nav->submitGoal(goal("g2"));
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kCanceled}));
  EXPECT_EQ(last.publish[0].goal_id, "g1");
  EXPECT_EQ(last.plan_request.request_id, "g2#1");
}

TEST_F(NavigatorTest, CancelEndsTheActiveGoal) {
  follow("g1");
  nav->cancel(CancelRequest{"g1", "amr cancel@host:7"});
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kCanceled}));
  EXPECT_EQ(last.publish[0].reason, "canceled by amr cancel@host:7");
  EXPECT_EQ(last.plan, PlanCommand::kClear);
  EXPECT_FALSE(last.controller_enabled);
  EXPECT_FALSE(nav->hasActiveGoal());
}

TEST_F(NavigatorTest, AnEmptyCancelEndsWhateverGoalIsActive) {
  follow("g1");
  nav->cancel(CancelRequest{"", ""});
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kCanceled}));
  EXPECT_EQ(last.publish[0].goal_id, "g1");
  EXPECT_EQ(last.publish[0].reason, "canceled by a client");
}

TEST_F(NavigatorTest, CancelOfAnUnknownGoalChangesNothingAndIsReported) {
  nav->cancel(CancelRequest{"nobody", "c"});
  tick();
  EXPECT_TRUE(last.publish.empty());
  EXPECT_TRUE(noticed(last, "cancel of 'nobody' from c ignored: no active goal"));
  follow("g1");
  nav->cancel(CancelRequest{"g0", "c"});
  tick();
  EXPECT_TRUE(last.publish.empty());
  EXPECT_TRUE(noticed(last, "ignored: the active goal is 'g1'"));
  EXPECT_EQ(nav->status().state, S::kFollowing);
  EXPECT_TRUE(last.controller_enabled);
  EXPECT_EQ(last.plan, PlanCommand::kNone);
  EXPECT_EQ(nav->ignoredCancels(), 2U);
}

TEST_F(NavigatorTest, AGoalThatTakesTooLongFails) {
  Goal g = goal("g1");
  g.timeout_s = 30.0;
  nav->submitGoal(g);
  tick();
  planner(PlannerState::kOk);
  tick();
  const double accepted_s = now;
  while (nav->hasActiveGoal() && now < accepted_s + 60.0) {
    pose.x += 0.02;  // steady progress: the watchdog stays quiet
    tick();
  }
  ASSERT_EQ(states(last), (std::vector<S>{S::kFailed}));
  EXPECT_EQ(last.publish[0].reason, "timed out after 30 s");
  EXPECT_NEAR(now - accepted_s, 30.0, kDt + 1e-9);
  EXPECT_NEAR(last.publish[0].elapsed_s, 30.0, kDt + 1e-9);
  EXPECT_EQ(last.plan, PlanCommand::kClear);
}

TEST_F(NavigatorTest, TheDefaultTimeoutAppliesToGoalsWithoutOne) {
  params.default_timeout_s = 12.5;
  make();
  nav->submitGoal(goal("g1"));
  tick();
  planner(PlannerState::kOk);
  tick();
  while (nav->hasActiveGoal() && now < 200.0) {
    pose.x += 0.02;
    tick();
  }
  ASSERT_EQ(states(last), (std::vector<S>{S::kFailed}));
  EXPECT_EQ(last.publish[0].reason, "timed out after 12.5 s");
}

TEST_F(NavigatorTest, NoProgressStartsTheFirstRecovery) {
  follow("g1");
  const double since = now;
  // Creeping 0.1 m in all: less than min_progress_m (0.2).
  while (nav->status().state == S::kFollowing && now < since + 30.0) {
    pose.x += 0.0005;
    tick();
  }
  EXPECT_NEAR(now - since, params.progress_timeout_s, kDt + 1e-9);
  // The costmap clear is done at once: RECOVERING, then a fresh plan in the same step.
  ASSERT_EQ(states(last), (std::vector<S>{S::kRecovering, S::kPlanning}));
  EXPECT_EQ(last.publish[0].recoveries, 1U);
  EXPECT_TRUE(last.clear_local_costmap);
  EXPECT_EQ(last.recovery, RecoveryKind::kClearCostmap);
  EXPECT_EQ(last.plan, PlanCommand::kSend);
  EXPECT_EQ(last.plan_request.request_id, "g1#2");
  EXPECT_FALSE(last.controller_enabled);
  EXPECT_TRUE(noticed(last, "recovery 1 of 4: clear_costmap (no progress of 0.2 m in 10 s)"));
  // The old plan's OK does not count for the new request.
  planner(PlannerState::kOk);
  tick();
  EXPECT_EQ(states(last), (std::vector<S>{S::kFollowing}));
}

TEST_F(NavigatorTest, YieldingPausesTheWatchdogUpToMaxYield) {
  params.max_yield_s = 25.0;
  make();
  follow("g1");
  const double since = now;
  ControllerProgress yielding;
  yielding.distance_remaining_m = 5.0;
  yielding.yielding = true;
  // Standing still while the controller yields: no recovery before max_yield_s, then the
  // watchdog's progress_timeout_s runs from the last anchor (within the yield).
  while (nav->status().state == S::kFollowing && now < since + 60.0) {
    nav->setControllerProgress(yielding);
    tick();
  }
  EXPECT_NEAR(now - since, params.max_yield_s + params.progress_timeout_s, 2 * kDt + 1e-9);
  EXPECT_EQ(nav->status().state, S::kPlanning);  // the costmap clear ran, a new plan is asked
  EXPECT_EQ(nav->status().recoveries, 1U);
}

TEST_F(NavigatorTest, AYieldEndingRestartsTheWatchdogFromThere) {
  follow("g1");
  ControllerProgress progress;
  progress.distance_remaining_m = 5.0;
  progress.yielding = true;
  for (int i = 0; i < 300; ++i) {  // 15 s of yielding (kDt 0.05): longer than the timeout
    nav->setControllerProgress(progress);
    tick();
  }
  ASSERT_EQ(nav->status().state, S::kFollowing);
  progress.yielding = false;
  const double resumed = now;
  while (nav->status().state == S::kFollowing && now < resumed + 30.0) {
    nav->setControllerProgress(progress);
    tick();
  }
  EXPECT_NEAR(now - resumed, params.progress_timeout_s, 2 * kDt + 1e-9);
}

TEST_F(NavigatorTest, ProgressResetsTheWatchdog) {
  follow("g1");
  const double since = now;
  while (now < since + 60.0) {
    pose.x += 0.25 * kDt;  // 0.25 m/s: 0.2 m every 0.8 s
    tick();
    ASSERT_EQ(nav->status().state, S::kFollowing);
  }
}

TEST_F(NavigatorTest, RecoveriesRunInOrderOnceEachThenTheGoalFails) {
  params.back_off.rear_extent_m = 0.3;
  make();
  follow("g1");
  std::vector<RecoveryKind> run;
  double rotated_from = 0.0;
  for (int k = 0; k < 4; ++k) {
    nav->setControllerProgress(ControllerProgress{.stuck = true});
    rotated_from = pose.yaw;
    const Pose2 before = pose;
    tick();
    ASSERT_TRUE(last.recovery.has_value()) << k;
    EXPECT_FALSE(last.controller_enabled);
    EXPECT_EQ(last.publish.front().state, S::kRecovering);
    EXPECT_EQ(last.publish.front().recoveries, static_cast<unsigned>(k + 1));
    run.push_back(*last.recovery);
    if (*last.recovery == RecoveryKind::kRotate) {
      EXPECT_GT(last.recovery_twist.wz, 0.0);
      recover();
      EXPECT_NEAR(std::remainder(pose.yaw - rotated_from, 2.0 * M_PI), params.rotate.angle_rad,
                  0.03);
    } else if (*last.recovery == RecoveryKind::kBackOff) {
      EXPECT_LT(last.recovery_twist.vx, 0.0);
      recover();
      EXPECT_NEAR((pose.translation() - before.translation()).norm(), 0.3, 0.006);
    } else {
      recover();
    }
    ASSERT_EQ(nav->status().state, S::kPlanning);
    EXPECT_EQ(last.plan, PlanCommand::kSend);
    planner(PlannerState::kOk);
    tick();
    ASSERT_EQ(nav->status().state, S::kFollowing);
  }
  EXPECT_EQ(run, (std::vector<RecoveryKind>{RecoveryKind::kClearCostmap, RecoveryKind::kRotate,
                                            RecoveryKind::kBackOff, RecoveryKind::kWait}));
  nav->setControllerProgress(ControllerProgress{.stuck = true});
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kFailed}));
  EXPECT_EQ(last.publish[0].reason, "the controller is stuck (after 4 recoveries)");
  EXPECT_EQ(last.publish[0].recoveries, 4U);
  EXPECT_EQ(last.plan, PlanCommand::kClear);
}

TEST_F(NavigatorTest, MaxRecoveriesBoundsTheSequence) {
  params.max_recoveries = 1;
  make();
  follow("g1");
  nav->setControllerProgress(ControllerProgress{.stuck = true});
  tick();
  EXPECT_EQ(last.recovery, RecoveryKind::kClearCostmap);
  planner(PlannerState::kOk);
  tick();
  nav->setControllerProgress(ControllerProgress{.stuck = true});
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kFailed}));
  EXPECT_EQ(last.publish[0].reason, "the controller is stuck (after 1 recovery)");
}

TEST_F(NavigatorTest, WithoutRecoveriesAStuckGoalFailsAtOnce) {
  params.max_recoveries = 0;
  make();
  follow("g1");
  nav->setControllerProgress(ControllerProgress{.stuck = true});
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kFailed}));
  EXPECT_EQ(last.publish[0].reason, "the controller is stuck (recoveries are disabled)");
}

TEST_F(NavigatorTest, ARecoveryIsInterruptedByACancel) {
  params.recoveries = {RecoveryKind::kRotate};
  make();
  follow("g1");
  nav->setControllerProgress(ControllerProgress{.stuck = true});
  tick();
  ASSERT_EQ(last.recovery, RecoveryKind::kRotate);
  nav->cancel(CancelRequest{"g1", "c"});
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kCanceled}));
  EXPECT_FALSE(last.recovery.has_value());
  EXPECT_EQ(last.recovery_twist.wz, 0.0);
}

TEST_F(NavigatorTest, NoPathForTooLongStartsARecovery) {
  nav->submitGoal(goal("g1"));
  tick();
  planner(PlannerState::kNoPath, "no path from (1, 1) to (40, 3)");
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kAccepted, S::kPlanning}));  // the goal is valid
  const double since = now;
  tick();
  while (last.publish.empty() && now < since + 30.0)
    tick();
  EXPECT_NEAR(now - since, params.planning_timeout_s, kDt + 1e-9);
  // The costmap clear ends at once: RECOVERING, then PLANNING again with a fresh request.
  ASSERT_EQ(states(last), (std::vector<S>{S::kRecovering, S::kPlanning}));
  EXPECT_EQ(last.plan_request.request_id, "g1#2");
  EXPECT_TRUE(noticed(last, "no path within 5 s: no path from (1, 1) to (40, 3)"));
}

TEST_F(NavigatorTest, LosingThePathWhileFollowingStartsARecoveryAfterTheGrace) {
  follow("g1");
  planner(PlannerState::kNoPath, "blocked");
  const double since = now;
  while (nav->status().state == S::kFollowing && now < since + 30.0) {
    pose.x += 0.02;
    tick();
  }
  EXPECT_NEAR(now - since, params.planning_timeout_s, kDt + 1e-9);
  EXPECT_EQ(nav->status().state, S::kPlanning);  // after the clear costmap: a fresh plan
  EXPECT_EQ(nav->status().recoveries, 1U);
}

TEST_F(NavigatorTest, ThePlannerRejectingAReplanFailsTheGoal) {
  follow("g1");
  nav->setControllerProgress(ControllerProgress{.stuck = true});
  tick();
  ASSERT_EQ(nav->status().state, S::kPlanning);
  planner(PlannerState::kRejectedBlocked, "goal cell is lethal");
  tick();
  ASSERT_EQ(states(last), (std::vector<S>{S::kFailed}));
  EXPECT_EQ(last.publish[0].reason, "the planner rejected the goal: goal cell is lethal");
}

TEST_F(NavigatorTest, ProgressFromBeforeFollowingDoesNotCount) {
  nav->submitGoal(goal("g1"));
  tick();
  nav->setControllerProgress(ControllerProgress{.goal_reached = true});  // the last goal's
  planner(PlannerState::kOk);
  tick();
  ASSERT_EQ(nav->status().state, S::kFollowing);
  tick();
  EXPECT_EQ(nav->status().state, S::kFollowing);
  EXPECT_TRUE(last.publish.empty());
}

TEST(NavigatorParamsTest, ValidateNamesEachProblem) {
  NavigatorParams p;
  EXPECT_TRUE(p.validate().empty());
  p.global_frame.clear();
  p.progress_timeout_s = 0.0;
  p.max_recoveries = -1;
  p.recoveries = {RecoveryKind::kWait, RecoveryKind::kWait};
  p.back_off.distance_m = 0.0;
  const auto problems = p.validate();
  ASSERT_EQ(problems.size(), 5U);
  EXPECT_EQ(problems[0], "global_frame must not be empty");
  EXPECT_EQ(problems[1], "progress_timeout_s must be > 0");
  EXPECT_EQ(problems[2], "max_recoveries must be >= 0");
  EXPECT_EQ(problems[3], "recoveries lists wait twice");
  EXPECT_EQ(problems[4], "back_off.distance_m must be > 0");
  EXPECT_THROW(Navigator{p}, std::invalid_argument);
}

}  // namespace
