// amr_navigator as a process (own DDS domain), with the planner and the controller played by the
// test (the goal protocol's other side, docs/navigation-protocol.md, inverted from
// tests/cli_goal): a goal goes ACCEPTED after the planner's answer, PLANNING, FOLLOWING, and
// SUCCEEDED when the controller reports goal reached (a stale goal_reached does not count); a
// goal the planner rejects is REJECTED with its reason; preemption and cancel; stuck -> the
// recoveries (the local-costmap clear request, the rotation on /cmd_vel) and a replan each, then
// FAILED when they are exhausted; the back-off and the wait see /scan_points and the tracks; a late
// subscriber sees the latched status; a NaN goal is rejected and counted; `amr goal --wait` against
// the real navigator exits 0 and 4.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using S = amr::msg::NavigationStatusConstants;
using P = amr::msg::PlannerStatusConstants;
using K = amr::msg::ControllerStatusConstants;
using Clock = std::chrono::steady_clock;

struct SeenStatus {
  std::string goal_id;
  std::uint8_t state = 0;
  std::string reason;
  double distance_m = 0.0;
  std::uint32_t recoveries = 0;
  double elapsed_s = 0.0;
};

struct SeenPlannerGoal {
  std::string goal_id;
  std::string frame;
  double x = 0.0, y = 0.0;
  bool cancel = false;
};

struct SeenEnable {
  bool enabled = false;
  std::string goal_id;
  double xy_tolerance_m = 0.0;
  double yaw_tolerance_rad = 0.0;
};

enum class PlannerPolicy { kAccept, kReject, kSilent };

// The test's side: a client (goals, cancels, statuses), the planner (answers planner/goal on the
// latched planner/status), the controller (controller/status at 20 Hz while `controller` is
// set), the robot (odometry integrated from /cmd_vel), and the observers of the navigator's
// outputs.
class Peers {
 public:
  Peers() {
    amr::NodeOptions o;
    o.name = amr::test::unique("navigator_peers");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<amr::Node>(o);
    goal_pub_ = node->createPublisher(amr::topics::kNavigationGoal);
    cancel_pub_ = node->createPublisher(amr::topics::kNavigationCancel);
    planner_pub_ = node->createPublisher(amr::topics::kPlannerStatus);
    controller_pub_ = node->createPublisher(amr::topics::kControllerStatus);
    odom_pub_ = node->createPublisher(amr::topics::kOdometryFiltered);
    cloud_pub_ = node->createPublisher(amr::topics::kScanPoints);
    tracks_pub_ = node->createPublisher(amr::topics::kTrackedObstacles);
    tf_pub_ = node->createPublisher(amr::topics::kTfStatic);
    clock_pub_ = node->createPublisher(amr::topics::kClock);
    publishTf();
    // Deeper than the catalogue's keep-last-1 reader: the test sees every status of a burst
    // (ACCEPTED and PLANNING go out back to back).
    amr::dds::Qos status_qos = amr::topics::kNavigationStatus.qos.reader;
    status_qos.withDepth(100);
    status_sub_ = node->createSubscription<amr::msg::NavigationStatus>(
        std::string(amr::topics::kNavigationStatus.name), status_qos,
        [this](const amr::msg::NavigationStatus& m, const amr::dds::SampleInfo&) {
          statuses.push_back({std::string(amr::dds::view(m.goal_id)), m.state,
                              std::string(amr::dds::view(m.reason)), m.distance_remaining_m,
                              m.recoveries, m.elapsed_s});
        });
    planner_goal_sub_ = node->createSubscription(
        amr::topics::kPlannerGoal,
        [this](const amr::msg::PlannerGoal& m, const amr::dds::SampleInfo&) { onPlannerGoal(m); });
    enable_sub_ = node->createSubscription(
        amr::topics::kControllerEnable,
        [this](const amr::msg::ControllerEnable& m, const amr::dds::SampleInfo&) {
          enables.push_back({m.enabled, std::string(amr::dds::view(m.goal_id)),
                             m.xy_goal_tolerance_m, m.yaw_goal_tolerance_rad});
        });
    cmd_sub_ = node->createSubscription(
        amr::topics::kCmdVel, [this](const amr::msg::Twist& m, const amr::dds::SampleInfo&) {
          cmds.push_back({m.linear.x, m.linear.y, m.angular.z});
        });
    clear_sub_ = node->createSubscription(
        amr::topics::kLocalCostmapClear,
        [this](const amr::msg::ClearCostmap&, const amr::dds::SampleInfo&) { ++clears; });
    plan_sub_ = node->createSubscription(
        amr::topics::kPlan, [this](const amr::msg::Path& m, const amr::dds::SampleInfo&) {
          plan_sizes.push_back(amr::dds::view(m.poses).size());
        });
    diag_sub_ = node->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          // Merged: a key of an earlier sample stays until a later one gives it again.
          amr::test::forEachStatus(
              a,
              "navigator: ", [this](const std::string& task, const amr::test::DiagnosticCopy& s) {
                for (const auto& [key, value] : s.values)
                  diagnostics[task][key] = value;
              });
        });
    node->createTimer(std::chrono::duration_cast<amr::Duration>(20ms), [this] { tick(); });
  }

  // Spins until `done`; the goal of `repeat_id` (if set) is repeated every 0.2 s, as a client
  // does until its acknowledgement.
  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout = 10s) {
    return amr::test::spinUntil(*node, done, timeout, [this] { repeatGoal(); });
  }
  void spinFor(std::chrono::milliseconds d) {
    spinUntil([] { return false; }, d);
  }

  void sendGoal(const std::string& id, double goal_x, double goal_y, double goal_yaw = 0.0) {
    goal_ = Goal{id, goal_x, goal_y, goal_yaw};
    repeat_until_ack_ = true;
    last_repeat_ = Clock::now() - 1s;
    repeatGoal();
  }
  void sendCancel(const std::string& id) {
    amr::msg::NavigationCancel m{};
    amr::dds::borrow(m.goal_id, id);
    amr::dds::borrow(m.client_id, client_);
    cancel_pub_->publish(m);
  }

  // The states seen for `id`, in order, without repeats of the same state.
  std::vector<std::uint8_t> states(const std::string& id) const {
    std::vector<std::uint8_t> out;
    for (const auto& s : statuses) {
      if (s.goal_id == id && (out.empty() || out.back() != s.state)) out.push_back(s.state);
    }
    return out;
  }
  // The latest status of `id` (goal_id empty: none yet).
  SeenStatus last(const std::string& id) const {
    for (auto it = statuses.rbegin(); it != statuses.rend(); ++it)
      if (it->goal_id == id) return *it;
    return {};
  }
  bool reached(const std::string& id, std::uint8_t state) const {
    const SeenStatus s = last(id);
    return s.goal_id == id && s.state == state;
  }
  std::vector<std::string> plannerRequests() const {
    std::vector<std::string> out;
    for (const auto& g : planner_goals)
      if (!g.cancel) out.push_back(g.goal_id);
    return out;
  }
  bool plannerCanceled(const std::string& request_id) const {
    for (const auto& g : planner_goals)
      if (g.cancel && g.goal_id == request_id) return true;
    return false;
  }
  long long diag(const std::string& task, const std::string& key) const {
    const auto t = diagnostics.find(task);
    if (t == diagnostics.end()) return -1;
    const auto v = t->second.find(key);
    return v == t->second.end() ? -1 : std::stoll(v->second);
  }

  std::unique_ptr<amr::Node> node;
  PlannerPolicy planner = PlannerPolicy::kAccept;
  std::string reject_reason = "goal cell (3, 4) is lethal";
  std::optional<std::uint8_t> controller;  // the controller's status, while set
  double controller_stamp_offset_s = 0.0;  // < 0: stamps from the past (a stale cycle)
  std::vector<SeenStatus> statuses;
  std::vector<SeenPlannerGoal> planner_goals;
  std::vector<SeenEnable> enables;
  struct Cmd {
    double vx, vy, wz;
  };
  std::vector<Cmd> cmds;
  int clears = 0;
  std::vector<std::size_t> plan_sizes;
  std::map<std::string, std::map<std::string, std::string>> diagnostics;
  double yaw = 0.0;  // the robot's, integrated from /cmd_vel
  double x = 0.0;
  // A static point at odom (obstacle_x, 0) on /scan_points (base_footprint) at 10 Hz, while set.
  std::optional<double> obstacle_x;
  // A moving track 1 m ahead of the robot on /tracked_obstacles (odom) at 10 Hz, while set.
  bool track = false;
  // /clock, advanced 20 ms per tick, while set (for a navigator with use_sim_time).
  std::optional<std::int64_t> sim_clock_ns;

 private:
  struct Goal {
    std::string id;
    double x, y, yaw;
  };

  void repeatGoal() {
    if (!repeat_until_ack_) return;
    if (last(goal_.id).goal_id == goal_.id) {
      repeat_until_ack_ = false;
      return;
    }
    if (Clock::now() - last_repeat_ < 200ms) return;
    last_repeat_ = Clock::now();
    publishGoal();
  }

 public:
  // The last goal once more (a client that repeats after its answer).
  void publishGoal() {
    amr::msg::NavigationGoal m{};
    amr::dds::borrow(m.goal_id, goal_.id);
    amr::dds::borrow(m.client_id, client_);
    amr::dds::borrow(m.target.header.frame_id, map_);
    m.target.pose.position.x = goal_.x;
    m.target.pose.position.y = goal_.y;
    m.target.pose.orientation.z = std::sin(goal_.yaw / 2.0);
    m.target.pose.orientation.w = std::cos(goal_.yaw / 2.0);
    goal_pub_->publish(m);
  }

 private:
  // odom -> base_footprint, so the navigator's cloud intake knows the robot's frame.
  void publishTf() {
    amr::msg::TransformStamped t{};
    t.header.stamp = amr::toTimeMsg(1);
    amr::dds::borrow(t.header.frame_id, odom_);
    amr::dds::borrow(t.child_frame_id, base_);
    t.transform.rotation.w = 1.0;
    amr::msg::TFMessage m{};
    amr::dds::borrow(m.transforms, &t, 1);
    tf_pub_->publish(m);
  }

  void publishObstacles() {
    const std::int64_t now = node->nowNs();
    if (obstacle_x) {
      cloud_xyz_ = {static_cast<float>(*obstacle_x - x), 0.0F, 0.2F};  // the robot does not turn
      fields_.assign(3, amr::msg::PointField{});
      for (std::size_t i = 0; i < 3; ++i) {
        amr::dds::borrow(fields_[i].name, field_names_[i]);
        fields_[i].offset = static_cast<std::uint32_t>(4 * i);
        fields_[i].datatype = amr::msg::PointFieldConstants::FLOAT32;
        fields_[i].count = 1;
      }
      amr::msg::PointCloud2 c{};
      c.header.stamp = amr::toTimeMsg(now);
      amr::dds::borrow(c.header.frame_id, base_);
      c.height = 1;
      c.width = 1;
      amr::dds::borrow(c.fields, fields_.data(), fields_.size());
      c.point_step = 12;
      c.row_step = 12;
      cloud_bytes_.resize(12);
      std::memcpy(cloud_bytes_.data(), cloud_xyz_.data(), 12);
      amr::dds::borrow(c.data, cloud_bytes_);
      c.is_dense = true;
      cloud_pub_->publish(c);
    }
    if (track) {
      amr::msg::TrackedObstacle o{};
      o.id = 7;
      o.pose.position.x = x + 1.0;
      o.pose.orientation.w = 1.0;
      o.velocity.x = -0.5;
      o.radius = 0.3;
      o.moving = true;
      amr::msg::TrackedObstacleArray a{};
      a.header.stamp = amr::toTimeMsg(now);
      amr::dds::borrow(a.header.frame_id, odom_);
      amr::dds::borrow(a.obstacles, &o, 1);
      tracks_pub_->publish(a);
    }
  }

  void onPlannerGoal(const amr::msg::PlannerGoal& m) {
    SeenPlannerGoal g{std::string(amr::dds::view(m.goal_id)),
                      std::string(amr::dds::view(m.target.header.frame_id)),
                      m.target.pose.position.x, m.target.pose.position.y, m.cancel};
    planner_goals.push_back(g);
    if (g.cancel) {
      answer(g.goal_id, P::IDLE, "goal cleared", 0.0);
      return;
    }
    switch (planner) {
      case PlannerPolicy::kAccept:
        answer(g.goal_id, P::PLANNING, "", 0.0);
        answer(g.goal_id, P::OK, "", 5.0);
        break;
      case PlannerPolicy::kReject:
        answer(g.goal_id, P::REJECTED_BLOCKED, reject_reason, 0.0);
        break;
      case PlannerPolicy::kSilent:
        break;
    }
  }
  void answer(const std::string& id, std::uint8_t code, const std::string& reason,
              double length_m) {
    amr::msg::PlannerStatus m{};
    amr::dds::borrow(m.header.frame_id, map_);
    amr::dds::borrow(m.goal_id, id);
    m.status = code;
    amr::dds::borrow(m.reason, reason);
    m.length_m = length_m;
    planner_pub_->publish(m);
  }

  void tick() {
    const double dt = 0.02;
    if (!cmds.empty()) {
      yaw += cmds.back().wz * dt;
      x += cmds.back().vx * dt;
    }
    amr::msg::Odometry o{};
    o.header.stamp = amr::toTimeMsg(node->nowNs());
    amr::dds::borrow(o.header.frame_id, odom_);
    amr::dds::borrow(o.child_frame_id, base_);
    o.pose.pose.position.x = x;
    o.pose.pose.orientation.z = std::sin(yaw / 2.0);
    o.pose.pose.orientation.w = std::cos(yaw / 2.0);
    odom_pub_->publish(o);
    if (sim_clock_ns) {
      *sim_clock_ns += 20'000'000;
      amr::msg::Clock c{};
      c.clock = amr::toTimeMsg(*sim_clock_ns);
      clock_pub_->publish(c);
    }
    if (++ticks_ % 5 == 0) publishObstacles();
    if (!controller) return;
    amr::msg::ControllerStatus c{};
    c.header.stamp =
        amr::toTimeMsg(node->nowNs() + static_cast<std::int64_t>(controller_stamp_offset_s * 1e9));
    amr::dds::borrow(c.header.frame_id, odom_);
    c.status = *controller;
    c.distance_remaining_m = *controller == K::GOAL_REACHED ? 0.05 : 3.0;
    controller_pub_->publish(c);
  }

  std::string client_ = "navigator test", map_ = "map", odom_ = "odom", base_ = "base_footprint";
  std::vector<std::string> field_names_{"x", "y", "z"};
  std::vector<amr::msg::PointField> fields_;
  std::array<float, 3> cloud_xyz_{};
  std::vector<std::uint8_t> cloud_bytes_;
  int ticks_ = 0;
  Goal goal_;
  bool repeat_until_ack_ = false;
  Clock::time_point last_repeat_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::NavigationGoal>> goal_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::NavigationCancel>> cancel_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::PlannerStatus>> planner_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::ControllerStatus>> controller_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Odometry>> odom_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::PointCloud2>> cloud_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::TrackedObstacleArray>> tracks_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::TFMessage>> tf_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Clock>> clock_pub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::NavigationStatus>> status_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::PlannerGoal>> planner_goal_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::ControllerEnable>> enable_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Twist>> cmd_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::ClearCostmap>> clear_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Path>> plan_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub_;
};

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}

std::vector<std::string> navigatorArgs(std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--params-file",
                                amr::test::sourceDir() + "/config/params/navigator.yaml", "--param",
                                "diagnostics_period_s:=0.2"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(NavigatorNode, GoalSucceedsThroughThePlannerAndTheController) {
  Peers peers;
  ChildProcess nav(bin("amr_navigator"), navigatorArgs());
  // Off from the start (latched).
  ASSERT_TRUE(peers.spinUntil([&] { return !peers.enables.empty(); })) << nav.output();
  EXPECT_FALSE(peers.enables.back().enabled);

  peers.sendGoal("g1", 4.0, 1.5, 0.5);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("g1", S::FOLLOWING); })) << nav.output();
  EXPECT_EQ(peers.states("g1"),
            (std::vector<std::uint8_t>{S::ACCEPTED, S::PLANNING, S::FOLLOWING}));
  ASSERT_EQ(peers.plannerRequests(), std::vector<std::string>{"g1#1"});
  EXPECT_EQ(peers.planner_goals.front().frame, "map");
  EXPECT_DOUBLE_EQ(peers.planner_goals.front().x, 4.0);
  EXPECT_DOUBLE_EQ(peers.planner_goals.front().y, 1.5);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.enables.back().enabled; })) << nav.output();
  EXPECT_EQ(peers.enables.back().goal_id, "g1#1");
  EXPECT_DOUBLE_EQ(peers.enables.back().xy_tolerance_m, 0.10);  // the defaults: the goal gave 0
  EXPECT_DOUBLE_EQ(peers.enables.back().yaw_tolerance_rad, 0.15);
  EXPECT_DOUBLE_EQ(peers.last("g1").distance_m, 5.0) << "the planner's path length";

  // A goal_reached stamped before the controller was enabled (a cycle of an earlier path) does
  // not end the goal; the controller's distance does count once it follows.
  peers.controller_stamp_offset_s = -5.0;
  peers.controller = K::GOAL_REACHED;
  peers.spinFor(600ms);
  EXPECT_TRUE(peers.reached("g1", S::FOLLOWING));
  peers.controller_stamp_offset_s = 0.0;
  peers.controller = K::FOLLOWING;
  // The steady 2 Hz status while it follows, with the controller's distance.
  // About 5 in 2.5 s (not one per 10 Hz cycle: that would be 25).
  const std::size_t before = peers.statuses.size();
  peers.spinFor(2500ms);
  EXPECT_GE(peers.statuses.size() - before, 3U);
  EXPECT_LE(peers.statuses.size() - before, 8U);
  EXPECT_DOUBLE_EQ(peers.last("g1").distance_m, 3.0);
  EXPECT_TRUE(peers.cmds.empty()) << "the navigator leaves /cmd_vel to the controller";

  peers.controller = K::GOAL_REACHED;
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("g1", S::SUCCEEDED); })) << nav.output();
  EXPECT_DOUBLE_EQ(peers.last("g1").distance_m, 0.0);
  ASSERT_TRUE(peers.spinUntil([&] {
    return !peers.enables.back().enabled && peers.plannerCanceled("g1#1") &&
           !peers.plan_sizes.empty();
  })) << nav.output();
  EXPECT_EQ(peers.plan_sizes.back(), 0U) << "the empty /plan of a goal that ended";
  // Nothing more about g1 at the steady rate once it ended.
  peers.controller.reset();
  peers.spinFor(300ms);
  const std::size_t after = peers.statuses.size();
  peers.spinFor(1200ms);
  EXPECT_EQ(peers.statuses.size(), after);

  // A client that joins late sees the latched final status at once.
  amr::NodeOptions o;
  o.name = amr::test::unique("late_client");
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  amr::Node late(o);
  std::vector<std::pair<std::string, std::uint8_t>> seen;
  const auto sub = late.createSubscription(
      amr::topics::kNavigationStatus,
      [&seen](const amr::msg::NavigationStatus& m, const amr::dds::SampleInfo&) {
        seen.emplace_back(std::string(amr::dds::view(m.goal_id)), m.state);
      });
  ASSERT_TRUE(amr::test::spinUntil(
      late, [&] { return !seen.empty(); }, 5s));
  EXPECT_EQ(seen.front(), std::make_pair(std::string("g1"), std::uint8_t{S::SUCCEEDED}));

  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

TEST(NavigatorNode, GoalThePlannerRefusesIsRejectedWithItsReason) {
  Peers peers;
  peers.planner = PlannerPolicy::kReject;
  ChildProcess nav(bin("amr_navigator"), navigatorArgs());
  peers.sendGoal("wall", 2.0, 2.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("wall", S::REJECTED); })) << nav.output();
  EXPECT_EQ(peers.states("wall"), std::vector<std::uint8_t>{S::REJECTED});
  EXPECT_EQ(peers.last("wall").reason, "planner: goal cell (3, 4) is lethal");
  // A planner that does not answer: rejected after planner_answer_timeout_s.
  peers.planner = PlannerPolicy::kSilent;
  peers.sendGoal("void", 2.0, 2.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("void", S::REJECTED); })) << nav.output();
  EXPECT_EQ(peers.last("void").reason, "no answer from the planner within 2 s");
  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

TEST(NavigatorNode, PreemptionCancelsTheOldGoalThenRunsTheNewOneAndCancelEndsIt) {
  Peers peers;
  ChildProcess nav(bin("amr_navigator"), navigatorArgs());
  peers.sendGoal("first", 1.0, 0.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("first", S::FOLLOWING); }))
      << nav.output();
  peers.sendGoal("second", 2.0, 0.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("second", S::FOLLOWING); }))
      << nav.output();
  ASSERT_TRUE(peers.reached("first", S::CANCELED));
  EXPECT_EQ(peers.last("first").reason, "preempted by second");
  EXPECT_EQ(peers.states("second"),
            (std::vector<std::uint8_t>{S::ACCEPTED, S::PLANNING, S::FOLLOWING}));
  // The old goal's CANCELED went out before the new one's ACCEPTED.
  std::size_t canceled_at = 0, accepted_at = 0;
  for (std::size_t i = 0; i < peers.statuses.size(); ++i) {
    if (peers.statuses[i].goal_id == "first" && peers.statuses[i].state == S::CANCELED)
      canceled_at = i;
    if (peers.statuses[i].goal_id == "second" && peers.statuses[i].state == S::ACCEPTED &&
        accepted_at == 0)
      accepted_at = i;
  }
  EXPECT_LT(canceled_at, accepted_at);
  EXPECT_EQ(peers.plannerRequests(), (std::vector<std::string>{"first#1", "second#1"}));
  ASSERT_TRUE(peers.spinUntil([&] { return peers.enables.back().goal_id == "second#1"; }));

  // A cancel of another id is ignored (counted); the active goal's cancel ends it.
  peers.sendCancel("nobody");
  peers.spinFor(300ms);
  EXPECT_TRUE(peers.reached("second", S::FOLLOWING));
  peers.sendCancel("second");
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("second", S::CANCELED); }))
      << nav.output();
  EXPECT_EQ(peers.last("second").reason, "canceled by navigator test");
  ASSERT_TRUE(peers.spinUntil([&] {
    return !peers.enables.back().enabled && peers.plannerCanceled("second#1");
  })) << nav.output();
  ASSERT_TRUE(peers.spinUntil([&] {
    return peers.diag("goals", "cancels_ignored") == 1 && peers.diag("goals", "canceled") == 2;
  })) << nav.output();
  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

TEST(NavigatorNode, StuckRunsTheRecoveriesWithReplansThenFails) {
  Peers peers;
  ChildProcess nav(bin("amr_navigator"),
                   navigatorArgs({"--param", "recoveries:=[clear_costmap, rotate]", "--param",
                                  "max_recoveries:=2", "--param", "rotate.angle_rad:=0.6"}));
  peers.sendGoal("stuck", 5.0, 0.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("stuck", S::FOLLOWING); }))
      << nav.output();
  // The controller gives up (and keeps saying so on every path it gets).
  peers.controller = K::STUCK;
  ASSERT_TRUE(peers.spinUntil([&] { return peers.clears >= 1; })) << nav.output();
  // The rotation: counter-clockwise in place on /cmd_vel, the controller off meanwhile.
  ASSERT_TRUE(peers.spinUntil([&] { return !peers.cmds.empty() && peers.cmds.back().wz > 0.1; }))
      << nav.output();
  EXPECT_FALSE(peers.enables.back().enabled);
  EXPECT_TRUE(peers.reached("stuck", S::RECOVERING));
  for (const auto& c : peers.cmds) {
    EXPECT_DOUBLE_EQ(c.vx, 0.0);
    EXPECT_DOUBLE_EQ(c.vy, 0.0);
    EXPECT_GE(c.wz, 0.0);
  }
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("stuck", S::FAILED); }, 20s))
      << nav.output();
  EXPECT_EQ(peers.last("stuck").reason, "the controller is stuck (after 2 recoveries)");
  EXPECT_EQ(peers.last("stuck").recoveries, 2U);
  EXPECT_EQ(peers.states("stuck"),
            (std::vector<std::uint8_t>{S::ACCEPTED, S::PLANNING, S::FOLLOWING, S::RECOVERING,
                                       S::PLANNING, S::FOLLOWING, S::RECOVERING, S::PLANNING,
                                       S::FOLLOWING, S::FAILED}));
  // A fresh plan request after each recovery; the robot turned by the rotation (0.6 rad).
  EXPECT_EQ(peers.plannerRequests(), (std::vector<std::string>{"stuck#1", "stuck#2", "stuck#3"}));
  EXPECT_NEAR(peers.yaw, 0.6, 0.1);
  EXPECT_EQ(peers.clears, 1);
  // Each recovery took the path away at its source (the planner's goal cleared, an empty
  // /plan), so no replan of the old request reaches the controller meanwhile; so did the end.
  ASSERT_TRUE(peers.spinUntil([&] {
    return peers.plannerCanceled("stuck#1") && peers.plannerCanceled("stuck#2") &&
           peers.plannerCanceled("stuck#3") && peers.plan_sizes.size() >= 3;
  })) << nav.output();
  for (const std::size_t n : peers.plan_sizes)
    EXPECT_EQ(n, 0U);
  // The rotation ended with a zero command.
  ASSERT_TRUE(peers.spinUntil([&] { return !peers.cmds.empty() && peers.cmds.back().wz == 0.0; }))
      << nav.output();
  ASSERT_TRUE(peers.spinUntil([&] { return peers.diag("goals", "recoveries_run") == 2; }))
      << nav.output();
  EXPECT_EQ(peers.diag("goals", "costmap_clears"), 1);
  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

// The recoveries see the obstacles: the back-off stops short of a point behind the robot
// (/scan_points), the wait holds while a moving track is near (/tracked_obstacles, odom).
TEST(NavigatorNode, BackOffStopsAtAPointBehindAndWaitHoldsForAMovingTrack) {
  Peers peers;
  ChildProcess nav(bin("amr_navigator"),
                   navigatorArgs({"--param", "recoveries:=[back_off, wait]", "--param",
                                  "max_recoveries:=2", "--param", "wait.max_wait_s:=1.0"}));
  // Rear edge 0.31 m behind base_footprint, clearance 0.05 m: 0.1 m to go before the point.
  peers.obstacle_x = -0.46;
  peers.track = true;
  peers.sendGoal("blocked", 5.0, 0.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("blocked", S::FOLLOWING); }))
      << nav.output();
  peers.controller = K::STUCK;
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("blocked", S::FAILED); }, 20s))
      << nav.output();
  EXPECT_EQ(peers.last("blocked").reason, "the controller is stuck (after 2 recoveries)");
  // Straight back, and only about 0.1 m of the 0.3 m.
  double min_vx = 0.0;
  for (const auto& c : peers.cmds) {
    EXPECT_LE(c.vx, 0.0);
    EXPECT_DOUBLE_EQ(c.vy, 0.0);
    EXPECT_DOUBLE_EQ(c.wz, 0.0);
    min_vx = std::min(min_vx, c.vx);
  }
  EXPECT_LT(min_vx, -0.02);
  EXPECT_NEAR(peers.x, -0.1, 0.03);
  const std::string out = nav.output();
  EXPECT_NE(out.find("recovery back_off failed: stopped after"), std::string::npos) << out;
  EXPECT_NE(out.find("recovery wait failed"), std::string::npos) << out;
  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

TEST(NavigatorNode, NanGoalIsRejectedAndCounted) {
  Peers peers;
  ChildProcess nav(bin("amr_navigator"), navigatorArgs());
  peers.sendGoal("nan", std::numeric_limits<double>::quiet_NaN(), 1.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("nan", S::REJECTED); })) << nav.output();
  EXPECT_EQ(peers.last("nan").reason, "goal pose is not finite");
  EXPECT_TRUE(peers.planner_goals.empty()) << "never reaches the planner";
  // Repeats are answered again, and counted as one goal.
  peers.publishGoal();
  peers.publishGoal();
  ASSERT_TRUE(peers.spinUntil([&] {
    return std::count_if(peers.statuses.begin(), peers.statuses.end(),
                         [](const SeenStatus& st) { return st.goal_id == "nan"; }) >= 3;
  })) << nav.output();
  EXPECT_EQ(peers.states("nan"), std::vector<std::uint8_t>{S::REJECTED});
  peers.spinFor(500ms);  // a diagnostics period after the repeats
  ASSERT_TRUE(peers.spinUntil([&] {
    return peers.diag("goals", "received") >= 3 && peers.diag("goals", "invalid") == 1;
  })) << nav.output();
  EXPECT_EQ(peers.diag("goals", "rejected"), 1);
  // Still serving: a good goal after it.
  peers.sendGoal("good", 1.0, 1.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("good", S::FOLLOWING); })) << nav.output();
  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

// A simulator restart: /clock going back cancels the running goal (its world has gone), with
// the elapsed time up to the jump; the navigator takes goals on the new time.
TEST(NavigatorNode, ClockJumpBackCancelsTheActiveGoal) {
  Peers peers;
  peers.sim_clock_ns = 100'000'000'000;
  ChildProcess nav(bin("amr_navigator"), navigatorArgs({"--param", "use_sim_time:=true"}));
  peers.spinFor(300ms);  // the navigator's clock runs
  peers.sendGoal("before", 3.0, 0.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("before", S::FOLLOWING); }))
      << nav.output();
  peers.spinFor(500ms);
  peers.sim_clock_ns = 5'000'000'000;
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("before", S::CANCELED); }))
      << nav.output();
  EXPECT_EQ(peers.last("before").reason, "canceled by the navigator: the clock jumped back");
  EXPECT_GT(peers.last("before").elapsed_s, 0.3) << "up to the jump, not negative";
  EXPECT_LT(peers.last("before").elapsed_s, 10.0);
  ASSERT_TRUE(peers.spinUntil([&] { return !peers.enables.back().enabled; }));
  peers.sendGoal("after", 3.0, 0.0);
  ASSERT_TRUE(peers.spinUntil([&] { return peers.reached("after", S::FOLLOWING); }))
      << nav.output();
  ASSERT_TRUE(peers.spinUntil([&] { return peers.diag("goals", "clock_jumps_back") == 1; }))
      << nav.output();
  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

// `amr goal --wait` against the real navigator, the planner and the controller played here.
std::optional<int> runGoalCli(Peers& peers, const std::vector<std::string>& args,
                              std::chrono::milliseconds timeout = 30s) {
  ChildProcess cli(bin("amr"), args);
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (auto code = cli.wait(0ms)) return code;
    peers.node->spinOnce(10ms);
    // The controller reaches the goal once it was switched on for it.
    if (!peers.enables.empty() && peers.enables.back().enabled) peers.controller = K::GOAL_REACHED;
  }
  ADD_FAILURE() << "amr goal did not exit: " << cli.output();
  return std::nullopt;
}

TEST(NavigatorNode, AmrGoalWaitExitsZeroOnSuccessAndFourOnRejection) {
  Peers peers;
  ChildProcess nav(bin("amr_navigator"), navigatorArgs());
  EXPECT_EQ(runGoalCli(peers, {"goal", "3", "1", "--wait", "--timeout", "20"}), 0) << nav.output();
  ASSERT_FALSE(peers.statuses.empty());
  EXPECT_EQ(peers.statuses.back().state, S::SUCCEEDED);
  peers.controller.reset();
  peers.planner = PlannerPolicy::kReject;
  EXPECT_EQ(runGoalCli(peers, {"goal", "3", "1", "--wait", "--timeout", "20"}), 4) << nav.output();
  nav.signal(SIGINT);
  EXPECT_EQ(nav.wait(10s), 0) << nav.output();
}

}  // namespace
