// `amr goal` / `amr cancel` against a fake navigator that answers per the goal protocol
// (docs/navigation-protocol.md): what goes on the wire, the acknowledgement and its repeats,
// every exit code, the plain-line output of --wait when stdout is not a terminal, and the
// cancels sent on --timeout and Ctrl-C.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/topics.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using C = amr::msg::NavigationStatusConstants;
using Clock = std::chrono::steady_clock;

std::string amrCli() {
  return amr::test::binDir() + "/amr";
}

struct ReceivedGoal {
  std::string goal_id;
  std::string client_id;
  std::string header_frame;
  std::string frame;
  double x = 0.0;
  double y = 0.0;
  double qz = 0.0;
  double qw = 0.0;
  double xy_tolerance_m = 0.0;
  double yaw_tolerance_rad = 0.0;
  double timeout_s = 0.0;
  Clock::time_point at;
};

struct Step {
  std::uint8_t state;
  double distance_m;
  std::string reason;
};

// The navigator's side of the protocol, scripted per test.
class FakeNavigator {
 public:
  FakeNavigator() {
    amr::NodeOptions o;
    o.name = amr::test::unique("fake_navigator");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node_ = std::make_unique<amr::Node>(o);
    status_pub_ = node_->createPublisher(amr::topics::kNavigationStatus);
    goal_sub_ = node_->createSubscription(
        amr::topics::kNavigationGoal,
        [this](const amr::msg::NavigationGoal& m, const amr::dds::SampleInfo&) { onGoal(m); });
    cancel_sub_ = node_->createSubscription(
        amr::topics::kNavigationCancel,
        [this](const amr::msg::NavigationCancel& m, const amr::dds::SampleInfo&) {
          cancels.emplace_back(amr::dds::view(m.goal_id));
          cancel_clients.emplace_back(amr::dds::view(m.client_id));
          if (answer_cancels) publish(cancels.back(), C::CANCELED, -1.0, "canceled by a client");
        });
  }

  void publish(const std::string& id, std::uint8_t state, double distance_m = -1.0,
               const std::string& reason = "") {
    amr::msg::NavigationStatus m{};
    std::string frame = "map";
    amr::dds::borrow(m.header.frame_id, frame);
    amr::dds::borrow(m.goal_id, id);
    amr::dds::borrow(m.client_id, client_);
    amr::dds::borrow(m.target.header.frame_id, frame);
    m.state = state;
    m.distance_remaining_m = distance_m;
    m.elapsed_s = 0.5 * static_cast<double>(published_);
    m.speed_mps = state == C::FOLLOWING ? 0.4 : 0.0;
    amr::dds::borrow(m.reason, reason);
    status_pub_->publish(m);
    ++published_;
  }

  // Spins until the child exits (or `timeout`); `each` runs every 10 ms slice.
  std::optional<int> run(ChildProcess& child, std::chrono::milliseconds timeout = 20s) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      if (auto code = child.wait(0ms)) return code;
      node_->spinOnce(10ms);
      playScript();
    }
    return std::nullopt;
  }
  void spinFor(std::chrono::milliseconds d) {
    const auto end = Clock::now() + d;
    while (Clock::now() < end) {
      node_->spinOnce(10ms);
      playScript();
    }
  }

  // Acknowledge the first goal on its `ack_on`-th copy with `ack`, then play `script` one step
  // every `period`.
  std::uint8_t ack = C::ACCEPTED;
  std::string ack_reason;
  int ack_on = 1;
  std::vector<Step> script;
  std::chrono::milliseconds period = 100ms;
  bool answer_cancels = true;

  std::vector<ReceivedGoal> goals;
  std::vector<std::string> cancels;
  std::vector<std::string> cancel_clients;

 private:
  void onGoal(const amr::msg::NavigationGoal& m) {
    ReceivedGoal g;
    g.goal_id = amr::dds::view(m.goal_id);
    g.client_id = amr::dds::view(m.client_id);
    g.header_frame = amr::dds::view(m.header.frame_id);
    g.frame = amr::dds::view(m.target.header.frame_id);
    g.x = m.target.pose.position.x;
    g.y = m.target.pose.position.y;
    g.qz = m.target.pose.orientation.z;
    g.qw = m.target.pose.orientation.w;
    g.xy_tolerance_m = m.xy_tolerance_m;
    g.yaw_tolerance_rad = m.yaw_tolerance_rad;
    g.timeout_s = m.timeout_s;
    g.at = Clock::now();
    goals.push_back(g);
    client_ = g.client_id;
    if (static_cast<int>(goals.size()) == ack_on) {
      id_ = g.goal_id;
      publish(id_, ack, -1.0, ack_reason);
      next_step_ = Clock::now() + period;
    } else if (static_cast<int>(goals.size()) > ack_on) {
      publish(id_, last_state_, -1.0, ack_reason);  // a repeat: the latest status again
    }
    last_state_ = static_cast<int>(goals.size()) >= ack_on ? ack : last_state_;
  }
  void playScript() {
    if (id_.empty() || step_ >= script.size() || Clock::now() < next_step_) return;
    const Step& s = script[step_++];
    publish(id_, s.state, s.distance_m, s.reason);
    last_state_ = s.state;
    next_step_ = Clock::now() + period;
  }

  std::unique_ptr<amr::Node> node_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::NavigationStatus>> status_pub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::NavigationGoal>> goal_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::NavigationCancel>> cancel_sub_;
  std::string id_;
  std::string client_;
  std::uint8_t last_state_ = C::IDLE;
  std::size_t step_ = 0;
  Clock::time_point next_step_;
  int published_ = 0;
};

bool isUuid(const std::string& s) {
  static const std::regex re(
      "^[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$");
  return std::regex_match(s, re);
}

TEST(CliGoal, AcceptedExitsZeroAfterRepeatsWithTheFieldsOnTheWire) {
  FakeNavigator nav;
  nav.ack_on = 3;  // the first two copies go unanswered, as if lost
  ChildProcess p(amrCli(), {"goal", "1.5", "-2.25", "1.0", "--xy-tolerance", "0.2",
                            "--yaw-tolerance", "0.1", "--goal-timeout", "60"});
  const auto code = nav.run(p);
  ASSERT_TRUE(code.has_value()) << p.output();
  EXPECT_EQ(*code, 0) << p.output();
  ASSERT_GE(nav.goals.size(), 3U);
  const ReceivedGoal& g = nav.goals.front();
  EXPECT_TRUE(isUuid(g.goal_id)) << g.goal_id;
  for (const ReceivedGoal& r : nav.goals)
    EXPECT_EQ(r.goal_id, g.goal_id);  // repeats are the same goal
  EXPECT_EQ(g.client_id.rfind("amr goal@", 0), 0U) << g.client_id;
  EXPECT_EQ(g.client_id.substr(g.client_id.rfind(':') + 1), std::to_string(p.pid()));
  EXPECT_EQ(g.frame, "map");
  EXPECT_EQ(g.header_frame, "map");
  EXPECT_DOUBLE_EQ(g.x, 1.5);
  EXPECT_DOUBLE_EQ(g.y, -2.25);
  EXPECT_NEAR(g.qz, std::sin(0.5), 1e-12);
  EXPECT_NEAR(g.qw, std::cos(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(g.xy_tolerance_m, 0.2);
  EXPECT_DOUBLE_EQ(g.yaw_tolerance_rad, 0.1);
  EXPECT_DOUBLE_EQ(g.timeout_s, 60.0);
  // Repeated every 0.2 s (not a tight loop): two gaps of at least 0.15 s.
  EXPECT_GE(std::chrono::duration<double>(nav.goals[2].at - nav.goals[0].at).count(), 0.3);
  EXPECT_NE(p.output().find("goal " + g.goal_id + " ACCEPTED"), std::string::npos) << p.output();
  EXPECT_TRUE(nav.cancels.empty());
}

TEST(CliGoal, WithoutYawAnyHeadingInTheGivenFrame) {
  FakeNavigator nav;
  ChildProcess p(amrCli(), {"goal", "-3", "4", "--frame", "odom"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 0) << p.output();
  ASSERT_FALSE(nav.goals.empty());
  const ReceivedGoal& g = nav.goals.front();
  EXPECT_EQ(g.frame, "odom");
  EXPECT_DOUBLE_EQ(g.x, -3.0);
  EXPECT_DOUBLE_EQ(g.qz, 0.0);
  EXPECT_DOUBLE_EQ(g.qw, 1.0);
  EXPECT_LT(g.yaw_tolerance_rad, 0.0);      // any heading
  EXPECT_DOUBLE_EQ(g.xy_tolerance_m, 0.0);  // the navigator's default
  EXPECT_DOUBLE_EQ(g.timeout_s, 0.0);
}

TEST(CliGoal, RejectedExitsFourWithTheReasonOnStderr) {
  FakeNavigator nav;
  nav.ack = C::REJECTED;
  nav.ack_reason = "planner: goal (1, 2) is inside an obstacle";
  // stdout thrown away: what is left is stderr.
  ChildProcess p("/bin/sh", {"-c", "exec '" + amrCli() + "' goal 1 2 --wait >/dev/null"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 4) << p.output();
  EXPECT_NE(p.output().find("REJECTED: planner: goal (1, 2) is inside an obstacle"),
            std::string::npos)
      << p.output();
}

TEST(CliGoal, WaitFollowsToSucceededWithPlainLines) {
  FakeNavigator nav;
  nav.script = {{C::PLANNING, -1.0, ""},  {C::FOLLOWING, 3.0, ""}, {C::FOLLOWING, 2.0, ""},
                {C::RECOVERING, 2.0, ""}, {C::FOLLOWING, 1.0, ""}, {C::SUCCEEDED, 0.0, ""}};
  ChildProcess p(amrCli(), {"goal", "2", "0", "--wait"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 0) << p.output();
  const std::string out = p.output();
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;    // not a terminal: no redraw
  EXPECT_EQ(out.find('\033'), std::string::npos) << out;  // and no escape codes
  EXPECT_NE(out.find("PLANNING"), std::string::npos) << out;
  EXPECT_NE(out.find("FOLLOWING    3.00 m to go  0.40 m/s"), std::string::npos) << out;
  EXPECT_NE(out.find("RECOVERING"), std::string::npos) << out;
  EXPECT_NE(out.find("SUCCEEDED in"), std::string::npos) << out;
  EXPECT_TRUE(nav.cancels.empty());
}

TEST(CliGoal, WaitOnATerminalRedrawsOneProgressLine) {
  if (::access("/usr/bin/script", X_OK) != 0) GTEST_SKIP() << "no /usr/bin/script for a pty";
  FakeNavigator nav;
  nav.script = {{C::FOLLOWING, 3.0, ""}, {C::FOLLOWING, 1.5, ""}, {C::SUCCEEDED, 0.0, ""}};
  // util-linux script(1) gives the CLI a pseudo-terminal as stdout.
  ChildProcess p("/usr/bin/script", {"-qfec", "'" + amrCli() + "' goal 2 0 --wait", "/dev/null"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 0) << p.output();
  const std::string out = p.output();
  // Redrawn in place (carriage return, erase line), with a bar from the first distance seen.
  EXPECT_NE(out.find("\r\033[KFOLLOWING  [--------------------]   3.00 m to go  0.40 m/s"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\r\033[KFOLLOWING  [##########----------]   1.50 m to go"), std::string::npos)
      << out;
  EXPECT_NE(out.find("SUCCEEDED in"), std::string::npos) << out;
}

TEST(CliGoal, WaitEndsWithTwoOnFailedAndPrintsTheReason) {
  FakeNavigator nav;
  nav.script = {{C::FOLLOWING, 3.0, ""},
                {C::FAILED, 3.0, "the controller is stuck (after 4 recoveries)"}};
  ChildProcess p(amrCli(), {"goal", "2", "0", "--wait"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 2) << p.output();
  EXPECT_NE(p.output().find("FAILED: the controller is stuck (after 4 recoveries)"),
            std::string::npos)
      << p.output();
}

TEST(CliGoal, TimeoutCancelsTheGoalAndExitsThree) {
  FakeNavigator nav;
  nav.script = {{C::FOLLOWING, 3.0, ""}};
  ChildProcess p(amrCli(), {"goal", "2", "0", "--wait", "--timeout", "1"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 3) << p.output();
  ASSERT_FALSE(nav.goals.empty());
  ASSERT_FALSE(nav.cancels.empty()) << p.output();
  EXPECT_EQ(nav.cancels.front(), nav.goals.front().goal_id);
  EXPECT_EQ(nav.cancel_clients.front(), nav.goals.front().client_id);
  EXPECT_NE(p.output().find("timed out after 1 s, goal canceled"), std::string::npos) << p.output();
}

TEST(CliGoal, CtrlCCancelsTheGoalAndExits130) {
  FakeNavigator nav;
  nav.script = {{C::FOLLOWING, 3.0, ""}};
  ChildProcess p(amrCli(), {"goal", "2", "0", "--wait"});
  const auto end = Clock::now() + 10s;
  while (p.output().find("FOLLOWING") == std::string::npos && Clock::now() < end)
    nav.spinFor(20ms);
  ASSERT_NE(p.output().find("FOLLOWING"), std::string::npos) << p.output();
  EXPECT_TRUE(nav.cancels.empty());
  p.signal(SIGINT);
  const auto code = nav.run(p);
  ASSERT_EQ(code, 130) << p.output();
  EXPECT_FALSE(p.killedBySignal());
  ASSERT_FALSE(nav.cancels.empty());
  EXPECT_EQ(nav.cancels.front(), nav.goals.front().goal_id);
  EXPECT_NE(p.output().find("interrupted, goal " + nav.goals.front().goal_id + " canceled"),
            std::string::npos)
      << p.output();
}

TEST(CliGoal, NoNavigatorExitsOne) {
  amr::test::useOwnDomain();
  ChildProcess p(amrCli(), {"goal", "1", "2", "--ack-timeout", "0.5"});
  const auto code = p.wait(20s);
  ASSERT_EQ(code, 1) << p.output();
  EXPECT_NE(p.output().find("no navigator"), std::string::npos) << p.output();
}

TEST(CliGoal, BadArgumentsExitTwo) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"goal", "1"},
                                               {"goal", "1", "2", "3", "4"},
                                               {"goal", "nan", "2"},
                                               {"goal", "1", "2", "--timeout", "-1"},
                                               {"goal", "1", "2", "--frame", ""}}) {
    const auto r = amr::test::runCommand(amrCli(), args);
    EXPECT_EQ(r.code, 2) << args[1] << " " << r.output;
  }
}

TEST(CliCancel, WithoutAnIdCancelsTheGoalOfTheLatestStatus) {
  FakeNavigator nav;
  nav.publish("goal-7", C::FOLLOWING, 2.0);  // latched: the CLI sees it when it joins
  ChildProcess p(amrCli(), {"cancel"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 0) << p.output();
  ASSERT_FALSE(nav.cancels.empty());
  EXPECT_EQ(nav.cancels.front(), "goal-7");
  EXPECT_EQ(nav.cancel_clients.front().rfind("amr cancel@", 0), 0U);
  EXPECT_NE(p.output().find("goal goal-7 CANCELED"), std::string::npos) << p.output();
}

TEST(CliCancel, AGoalThatIsNotActiveIsReportedWithExitOne) {
  FakeNavigator nav;
  nav.answer_cancels = false;  // the navigator ignores cancels of goals it does not run
  nav.publish("goal-7", C::FOLLOWING, 2.0);
  ChildProcess p(amrCli(), {"cancel", "goal-3", "--timeout", "1"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 1) << p.output();
  ASSERT_FALSE(nav.cancels.empty());
  EXPECT_EQ(nav.cancels.front(), "goal-3");
  EXPECT_NE(p.output().find("no CANCELED for goal goal-3"), std::string::npos) << p.output();
}

TEST(CliCancel, NothingToCancelWhenTheLatestGoalEnded) {
  FakeNavigator nav;
  nav.publish("goal-7", C::SUCCEEDED, 0.0);
  ChildProcess p(amrCli(), {"cancel"});
  const auto code = nav.run(p);
  ASSERT_EQ(code, 1) << p.output();
  EXPECT_TRUE(nav.cancels.empty());
  EXPECT_NE(p.output().find("no active goal (the latest, goal-7, is SUCCEEDED)"), std::string::npos)
      << p.output();
}

}  // namespace
