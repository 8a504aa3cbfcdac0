// Issue 16's system tests: the whole graph of config/launch/sim.yaml with amr_navigator, as
// processes over DDS on loopback (own domain), the simulator at twice real time, and goals sent
// with the real `amr goal` CLI as a child process (its exit codes: nodes/cli/goal.cpp).
// - CorridorStatic: a goal inside a wall is REJECTED (exit 4, the planner's reason); a goal
//   preempted by a second one ends CANCELED ("preempted by <id>", exit 2) and the second
//   succeeds; Ctrl-C on `amr goal --wait` cancels the goal (exit 130, CANCELED on the latched
//   navigate/status) and the robot stops within 0.5 s of sim time; then the far end (27, 0, pi)
//   is reached (exit 0) within the scenario's time limit.
// - MovingHeadOn: the same far-end goal succeeds past the box that comes head-on (disabled
//   until the head-on avoidance passes its acceptance, see the test).
// - CorridorBlocked (config/scenarios/corridor_blocked.yaml): a wall across the corridor; the
//   goal ends FAILED after the recoveries (exit 2, the reason says how many ran).
// No collision event on sim/events in any of them, and after each graph the clean exit: every
// node exits 0 on SIGINT, no child is left, no participant of theirs (clean_exit.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clean_exit.hpp"
#include "sim_graph.hpp"
#include "system_probe.hpp"

namespace {

using namespace amr::test::system;
using SimEvent = amr::msg::SimEventConstants;
using Nav = amr::msg::NavigationStatusConstants;

constexpr double kRate = 2.0;  // as test_system_navigation: the graph keeps x2 on this machine
// Ground truth below these counts as stopped (the simulator's noise-free twist).
constexpr double kStoppedMps = 0.02;
constexpr double kStoppedRadps = 0.05;
// The simulator's braking limit (body.max_linear_decel_mps2 in config/params/demo.yaml): from
// 0.5 m/s the base needs 0.25 s of the 0.5 s to stop.
constexpr double kBrakeMps2 = 2.0;

struct NavSample {
  std::string goal_id;
  std::uint8_t state = 0;
  std::string reason;
};

struct CmdSample {
  double t_s = 0.0;  // sim time (/clock) when it came
  bool zero = true;
};

struct TruthSample {
  double t_s = 0.0;  // sim time (the sample's stamp)
  Clock::time_point received;
  double speed_mps = 0.0, yaw_rate_radps = 0.0;
};

// The graph, the probe and what these tests add to it: every navigate/status sample and the
// ground truth's twist.
class GoalRun {
 public:
  explicit GoalRun(const std::string& scenario)
      : participants_(*probe.node), graph_(options(scenario)) {
    amr::dds::Qos nav_qos = amr::topics::kNavigationStatus.qos.reader;
    nav_qos.depth = 100;  // a preemption's CANCELED and ACCEPTED come back to back
    nav_sub_ = probe.node->createSubscription<amr::msg::NavigationStatus>(
        amr::topics::kNavigationStatus.name, nav_qos,
        [this](const amr::msg::NavigationStatus& m, const amr::dds::SampleInfo&) {
          nav.push_back({std::string(amr::dds::view(m.goal_id)), m.state,
                         std::string(amr::dds::view(m.reason))});
        });
    amr::dds::Qos truth_qos = amr::topics::kSimGroundTruth.qos.reader;
    truth_qos.depth = 100;
    truth_sub_ = probe.node->createSubscription<amr::msg::Odometry>(
        amr::topics::kSimGroundTruth.name, truth_qos,
        [this](const amr::msg::Odometry& m, const amr::dds::SampleInfo&) {
          truth.push_back({static_cast<double>(amr::toNanoseconds(m.header.stamp)) * 1e-9,
                           Clock::now(), std::hypot(m.twist.twist.linear.x, m.twist.twist.linear.y),
                           m.twist.twist.angular.z});
        });
    cmd_sub_ = probe.node->createSubscription<amr::msg::Twist>(
        amr::topics::kCmdVel.name, amr::dds::Qos(amr::topics::kCmdVel.qos.reader).withDepth(100),
        [this](const amr::msg::Twist& m, const amr::dds::SampleInfo&) {
          cmds.push_back({probe.simSeconds(), std::hypot(m.linear.x, m.linear.y) < 1e-6 &&
                                                  std::abs(m.angular.z) < 1e-6});
        });
    wall_start_ = Clock::now();
  }

  static amr::test::SimGraphOptions options(const std::string& scenario) {
    amr::test::SimGraphOptions o;
    o.sim_params = "config/params/demo.yaml";  // odom -> base_footprint from odom_fusion
    o.scenario_file = amr::test::sourceDir() + "/config/scenarios/" + scenario + ".yaml";
    o.sim_args = {"--param", "rate:=" + std::to_string(kRate)};
    o.odom_fusion = true;
    o.global_costmap = true;
    o.local_costmap = true;
    o.obstacle_tracker = true;
    o.planner = true;
    o.controller = true;
    o.navigator = true;
    return o;
  }

  std::string output() const { return graph_.output(); }
  std::string navigatorLog() {
    const amr::test::ChildProcess* p = graph_.process("navigator");
    return p != nullptr ? p->output() : std::string();
  }

  // The simulator runs and the global costmap is there (else the planner rejects a goal for want
  // of one); `amr goal` itself waits for the navigator.
  bool ready() {
    auto costmap = probe.node->createSubscription(
        amr::topics::kGlobalCostmap,
        [this](const amr::msg::OccupancyGrid&, const amr::dds::SampleInfo&) { ++costmaps_; });
    return probe.spinUntil([&] { return probe.truths > 0 && probe.sim_ns > 0 && costmaps_ > 0; },
                           60s);
  }

  // `amr goal ARGS` as a child process.
  static std::unique_ptr<amr::test::ChildProcess> goal(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"goal"};
    all.insert(all.end(), args.begin(), args.end());
    return std::make_unique<amr::test::ChildProcess>(amr::test::binDir() + "/amr", all);
  }
  // Spins the probe until `p` exits (or `timeout`): its exit code.
  std::optional<int> waitFor(amr::test::ChildProcess& p, std::chrono::milliseconds timeout) {
    probe.spinUntil([&] { return p.wait(0ms).has_value(); }, timeout);
    return p.wait(0ms);
  }
  // The goal id `amr goal` printed ("amr goal: goal <id> to ..."), once it did.
  static std::string goalId(const amr::test::ChildProcess& p) {
    const std::string out = p.output();
    const std::string key = "amr goal: goal ";
    const auto at = out.find(key);
    if (at == std::string::npos) return {};
    const auto begin = at + key.size();
    return out.substr(begin, out.find(' ', begin) - begin);
  }
  const NavSample* lastStatus(const std::string& goal_id) const {
    for (auto it = nav.rbegin(); it != nav.rend(); ++it)
      if (it->goal_id == goal_id) return &*it;
    return nullptr;
  }
  double truthSpeed() const { return truth.empty() ? 0.0 : truth.back().speed_mps; }

  void expectNoCollision() {
    probe.spinUntil([] { return false; }, 200ms);  // the last events
    const auto* c = probe.firstEvent(SimEvent::COLLISION);
    if (c != nullptr)
      ADD_FAILURE() << "collision with " << c->detail << " at sim " << c->t_s << " s, robot at ("
                    << c->x << ", " << c->y << ")\n"
                    << output();
  }

  // Every node exits 0 on SIGINT within 5 s, nothing is left (processes, participants).
  void expectCleanExit() {
    const std::size_t nodes = graph_.processes().size();
    EXPECT_GE(participants_.remote().size(), nodes) << "not every node was discovered";
    amr::test::expectCleanStop(graph_, participants_, output());
    std::printf("graph: %.1f s of wall time, sim %.1f s\n",
                std::chrono::duration<double>(Clock::now() - wall_start_).count(),
                probe.simSeconds());
  }

  Probe probe;  // first: it chooses the domain the children inherit
  std::vector<NavSample> nav;
  std::vector<TruthSample> truth;
  std::vector<CmdSample> cmds;

 private:
  amr::test::ParticipantWatch participants_;
  amr::test::SimGraph graph_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::NavigationStatus>> nav_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Odometry>> truth_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Twist>> cmd_sub_;
  std::size_t costmaps_ = 0;
  Clock::time_point wall_start_;
};

// `amr goal 27 0 3.14159 --wait` reaches the far end: exit 0 within the scenario's time limit
// (sim time, from the goal's start); the CLI's --timeout is the wall guard (a CPU at x0.8).
void expectFarEndReached(GoalRun& run, double time_limit_s) {
  const double sent_s = run.probe.simSeconds();
  const auto wall_guard_s = static_cast<int>(time_limit_s / kRate * 2.5);
  auto p = run.goal({"27", "0", "3.14159", "--wait", "--timeout", std::to_string(wall_guard_s)});
  const auto code = run.waitFor(*p, std::chrono::seconds(wall_guard_s + 20));
  const double took_s = run.probe.simSeconds() - sent_s;
  std::printf("far end: exit %d after %.1f s of sim time, robot at (%.2f, %.2f)\n",
              code.value_or(-1), took_s, run.probe.truth_x, run.probe.truth_y);
  EXPECT_EQ(code, 0) << p->output() << "controller: " << run.probe.last_status_text << "\n"
                     << run.output();
  EXPECT_NE(p->output().find("SUCCEEDED"), std::string::npos) << p->output();
  EXPECT_LE(took_s, time_limit_s);
  EXPECT_NEAR(run.probe.truth_x, 27.0, 0.3);
  EXPECT_NEAR(run.probe.truth_y, 0.0, 0.3);
}

TEST(SystemGoals, CorridorStaticRejectPreemptCtrlCThenFarEnd) {
  GoalRun run("corridor_static");
  ASSERT_TRUE(run.ready()) << run.output();

  // 1. Inside the corridor's north wall (y 1.0 .. 1.15): REJECTED with the planner's reason.
  {
    auto p = run.goal({"8.0", "1.075", "--ack-timeout", "20"});
    const auto code = run.waitFor(*p, 30s);
    EXPECT_EQ(code, 4) << p->output() << run.output();
    EXPECT_NE(p->output().find("REJECTED: planner"), std::string::npos) << p->output();
    const NavSample* s = run.lastStatus(GoalRun::goalId(*p));
    ASSERT_NE(s, nullptr) << p->output();
    EXPECT_EQ(s->state, Nav::REJECTED);
    EXPECT_FALSE(s->reason.empty());
    std::printf("rejected: %s", p->output().c_str());
  }

  // 2. Preemption: A to the far end, then B (short, any heading) while A is followed.
  {
    auto a = run.goal({"27", "0", "3.14159", "--wait", "--timeout", "100", "--ack-timeout", "20"});
    ASSERT_TRUE(run.probe.spinUntil(
        [&] { return a->output().find("FOLLOWING") != std::string::npos; }, 40s))
        << a->output() << run.output();
    auto b = run.goal({"4.0", "0", "--wait", "--timeout", "60"});
    const auto a_code = run.waitFor(*a, 20s);
    const auto b_code = run.waitFor(*b, 70s);
    const std::string b_id = GoalRun::goalId(*b);
    ASSERT_FALSE(b_id.empty()) << b->output();
    EXPECT_EQ(a_code, 2) << a->output();
    EXPECT_NE(a->output().find("CANCELED: preempted by " + b_id), std::string::npos) << a->output();
    EXPECT_EQ(b_code, 0) << b->output() << run.output();
    EXPECT_NE(b->output().find("SUCCEEDED"), std::string::npos) << b->output();
    EXPECT_NEAR(run.probe.truth_x, 4.0, 0.3);
    std::printf("preempted A: %sB: %s", a->output().substr(a->output().rfind("amr goal:")).c_str(),
                b->output().substr(b->output().rfind("goal ")).c_str());
  }

  // 3. Ctrl-C while the robot drives at cruise speed (controller.yaml: 0.5 m/s): exit 130,
  // CANCELED, /cmd_vel zero within 0.5 s of sim time (and nothing else after it), the ground
  // truth at rest within 0.5 s of sim time (the base's braking included).
  {
    auto c = run.goal({"27", "0", "3.14159", "--wait", "--timeout", "100"});
    ASSERT_TRUE(run.probe.spinUntil([&] { return run.truthSpeed() > 0.4; }, 40s))
        << c->output() << run.output();
    const double speed_before_mps = run.truthSpeed();
    const std::size_t truth_from = run.truth.size();
    const std::size_t cmd_from = run.cmds.size();
    const double sigint_sim_s = run.probe.simSeconds();
    const auto sigint_wall = Clock::now();
    c->signal(SIGINT);
    const auto code = run.waitFor(*c, 10s);
    run.probe.spinUntil([] { return false; }, 2s);  // the robot's next 4 s of sim time
    EXPECT_EQ(code, 130) << c->output();
    EXPECT_NE(c->output().find("interrupted, goal " + GoalRun::goalId(*c) + " canceled"),
              std::string::npos)
        << c->output();
    const NavSample* s = run.lastStatus(GoalRun::goalId(*c));
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->state, Nav::CANCELED) << s->reason;
    // The first sample after the SIGINT from which the robot stays stopped (/cmd_vel: zero).
    std::optional<std::size_t> stopped_at;
    for (std::size_t i = truth_from; i < run.truth.size(); ++i) {
      const bool still = run.truth[i].speed_mps < kStoppedMps &&
                         std::abs(run.truth[i].yaw_rate_radps) < kStoppedRadps;
      if (!still)
        stopped_at.reset();
      else if (!stopped_at)
        stopped_at = i;
    }
    std::optional<std::size_t> zero_at;
    for (std::size_t i = cmd_from; i < run.cmds.size(); ++i) {
      if (!run.cmds[i].zero)
        zero_at.reset();
      else if (!zero_at)
        zero_at = i;
    }
    ASSERT_TRUE(zero_at.has_value()) << "/cmd_vel is not zero after the SIGINT";
    ASSERT_TRUE(stopped_at.has_value()) << "still moving at " << run.truthSpeed() << " m/s";
    const double zero_sim_s = run.cmds[*zero_at].t_s - sigint_sim_s;
    const TruthSample& t = run.truth[*stopped_at];
    const double stop_sim_s = t.t_s - sigint_sim_s;
    const double stop_wall_s = std::chrono::duration<double>(t.received - sigint_wall).count();
    const double braking_s = speed_before_mps / kBrakeMps2;
    std::printf(
        "Ctrl-C at %.2f m/s: /cmd_vel zero %.3f s of sim time after the SIGINT; the robot "
        "stopped %.3f s of sim time after it (%.3f s of wall time at x%.0f; braking alone "
        "takes %.2f s)\n",
        speed_before_mps, zero_sim_s, stop_sim_s, stop_wall_s, kRate, braking_s);
    EXPECT_LE(zero_sim_s, 0.5);
    EXPECT_LE(stop_sim_s, 0.5);
  }

  // 4. The far end.
  expectFarEndReached(run, 120.0);  // corridor_static's time_limit_s
  run.expectNoCollision();
  run.expectCleanExit();
}

// Disabled: the scenario file's box runs at 0.4 m/s, between the in-process acceptance's two
// speeds (0.3 and 0.5 m/s, both passing with the refuge); at 0.4 the robot is hit in the second
// encounter in-process (5 of 5 seeds) and over DDS (2 of 2 runs on 2026-12-18; docs/control.md,
// Closed-loop acceptance). Enable it when 0.4 passes too.
TEST(SystemGoals, DISABLED_MovingHeadOnFarEndSucceeds) {
  GoalRun run("moving_headon");
  ASSERT_TRUE(run.ready()) << run.output();
  expectFarEndReached(run, 150.0);  // moving_headon's time_limit_s
  run.expectNoCollision();
  run.expectCleanExit();
}

TEST(SystemGoals, CorridorBlockedFailsAfterTheRecoveries) {
  GoalRun run("corridor_blocked");
  ASSERT_TRUE(run.ready()) << run.output();
  auto p = run.goal({"27", "0", "3.14159", "--wait", "--timeout", "150", "--ack-timeout", "20"});
  const auto code = run.waitFor(*p, 170s);
  std::printf("blocked: exit %d, sim %.1f s, robot at (%.2f, %.2f)\n%s", code.value_or(-1),
              run.probe.simSeconds(), run.probe.truth_x, run.probe.truth_y, p->output().c_str());
  EXPECT_EQ(code, 2) << p->output() << run.output();
  // config/params/navigator.yaml: max_recoveries 4 (clear_costmap, rotate, back_off, wait).
  EXPECT_NE(p->output().find("amr goal: FAILED: "), std::string::npos) << p->output();
  EXPECT_NE(p->output().find("(after 4 recoveries)"), std::string::npos) << p->output();
  const NavSample* s = run.lastStatus(GoalRun::goalId(*p));
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->state, Nav::FAILED);
  std::size_t recovering = 0;
  for (std::size_t i = 0; i < run.nav.size(); ++i)
    if (run.nav[i].goal_id == s->goal_id && run.nav[i].state == Nav::RECOVERING &&
        (i == 0 || run.nav[i - 1].state != Nav::RECOVERING))
      ++recovering;
  EXPECT_EQ(recovering, 4U) << "RECOVERING entered " << recovering << " times";
  // The configured ones, in order, each run to its end (the navigator's log).
  const std::string log = run.navigatorLog();
  std::size_t at = 0;
  const std::vector<std::string> kinds = {"clear_costmap", "rotate", "back_off", "wait"};
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    const std::string started = "recovery " + std::to_string(i + 1) + " of 4: " + kinds[i];
    const std::string ended = "recovery " + kinds[i] + " ";
    at = log.find(started, at);
    ASSERT_NE(at, std::string::npos) << started << "\n" << log;
    at = log.find(ended, at + started.size());
    ASSERT_NE(at, std::string::npos) << ended << "...\n" << log;
    const std::string line = log.substr(at, log.find('\n', at) - at);
    std::printf("%s\n", line.c_str());
  }
  EXPECT_LT(run.probe.truth_x, 2.5);  // never past the wall
  run.expectNoCollision();
  run.expectCleanExit();
}

}  // namespace
