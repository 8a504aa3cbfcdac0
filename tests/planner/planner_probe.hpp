// What the planner tests see of the graph: /plan, planner/status, the planner's /diagnostics,
// the global costmap with its updates applied (costmap_probe.hpp's Grid), /clock and the
// simulator's ground truth; and what they inject: goals on /goal_pose and planner/goal, and for
// the node test without a simulator the costmap, its updates and /tf_static.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "amr/tf_ros/conversions.hpp"
#include "costmap_probe.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace amr::test::planner {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using costmap::Grid;
using costmap::Status;

struct Pose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

inline double yawOf(const msg::Quaternion& q) {
  return tf_ros::yawFromQuaternionMsg(q);
}

struct Plan {
  std::string frame;
  std::int64_t stamp_ns = 0;  // header stamp: the planner's clock when it published
  Clock::time_point received;
  std::vector<Pose> poses;
};

struct PlannerState {
  std::string goal_id;
  std::uint8_t status = 0;
  std::string reason;
  Pose goal;
  std::string goal_frame;
  bool goal_moved = false;
  double cost = 0.0, length_m = 0.0, plan_time_ms = 0.0;
  std::uint64_t expansions = 0;
  std::uint32_t replans = 0;
};

class Probe {
 public:
  Probe() {
    NodeOptions o;
    o.name = unique("planner_probe");
    o.domain_id = useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<Node>(o);
    plan_sub_ =
        node->createSubscription(topics::kPlan, [this](const msg::Path& m, const dds::SampleInfo&) {
          Plan p;
          p.frame = std::string(dds::view(m.header.frame_id));
          p.stamp_ns = toNanoseconds(m.header.stamp);
          p.received = Clock::now();
          for (const auto& ps : dds::view(m.poses))
            p.poses.push_back({ps.pose.position.x, ps.pose.position.y, yawOf(ps.pose.orientation)});
          plans.push_back(std::move(p));
        });
    // Deeper than the catalogue's keep-last-1 reader: every status of a burst is kept.
    dds::Qos status_qos = topics::kPlannerStatus.qos.reader;
    status_qos.depth = 50;
    status_sub_ = node->createSubscription<msg::PlannerStatus>(
        topics::kPlannerStatus.name, status_qos,
        [this](const msg::PlannerStatus& m, const dds::SampleInfo&) {
          PlannerState s;
          s.goal_id = std::string(dds::view(m.goal_id));
          s.status = m.status;
          s.reason = std::string(dds::view(m.reason));
          s.goal = {m.goal.pose.position.x, m.goal.pose.position.y, yawOf(m.goal.pose.orientation)};
          s.goal_frame = std::string(dds::view(m.goal.header.frame_id));
          s.goal_moved = m.goal_moved;
          s.cost = m.cost;
          s.length_m = m.length_m;
          s.plan_time_ms = m.plan_time_ms;
          s.expansions = m.expansions;
          s.replans = m.replans;
          states.push_back(std::move(s));
        });
    costmap_sub_ = node->createSubscription(
        topics::kGlobalCostmap,
        [this](const msg::OccupancyGrid& m, const dds::SampleInfo&) { global.full(m); });
    updates_sub_ = node->createSubscription<msg::OccupancyGridUpdate>(
        topics::kGlobalCostmapUpdates.name, deepLatched(),
        [this](const msg::OccupancyGridUpdate& m, const dds::SampleInfo&) {
          global.update(m);
          update_received.push_back(Clock::now());
        });
    diag_sub_ = node->createSubscription(
        topics::kDiagnostics, [this](const msg::DiagnosticArray& a, const dds::SampleInfo&) {
          forEachStatus(a, "planner: ", [this](const std::string& task, Status s) {
            statuses[task] = std::move(s);
          });
        });
    truth_sub_ = node->createSubscription(
        topics::kSimGroundTruth, [this](const msg::Odometry& m, const dds::SampleInfo&) {
          truth = {m.pose.pose.position.x, m.pose.pose.position.y, yawOf(m.pose.pose.orientation)};
          ++truths;
        });
    clock_sub_ = node->createSubscription(
        topics::kClock,
        [this](const msg::Clock& m, const dds::SampleInfo&) { sim_ns = toNanoseconds(m.clock); });
    goal_pose_pub_ = node->createPublisher(topics::kGoalPose);
    planner_goal_pub_ = node->createPublisher(topics::kPlannerGoal);
  }

  static dds::Qos deepLatched() {
    dds::Qos q = topics::kGlobalCostmapUpdates.qos.reader;
    q.depth = 50;
    return q;
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil(*node, done, timeout, each);
  }
  void spinFor(std::chrono::milliseconds d) { amr::test::spinFor(*node, d); }

  void sendGoalPose(double x, double y, double yaw, const std::string& frame = "map") {
    frame_ = frame;
    msg::PoseStamped m{};
    m.header.stamp = node->now();
    dds::borrow(m.header.frame_id, frame_);
    m.pose.position.x = x;
    m.pose.position.y = y;
    m.pose.orientation.z = std::sin(yaw / 2.0);
    m.pose.orientation.w = std::cos(yaw / 2.0);
    goal_pose_pub_->publish(m);
  }
  void sendPlannerGoal(const std::string& id, double x, double y, const std::string& frame,
                       double tolerance_m = 0.0, bool cancel = false) {
    id_ = id;
    frame_ = frame;
    msg::PlannerGoal m{};
    m.header.stamp = node->now();
    dds::borrow(m.goal_id, id_);
    dds::borrow(m.target.header.frame_id, frame_);
    m.target.pose.position.x = x;
    m.target.pose.position.y = y;
    m.target.pose.orientation.w = 1.0;
    m.tolerance_m = tolerance_m;
    m.cancel = cancel;
    planner_goal_pub_->publish(m);
  }

  // Both goal writers matched by the planner's readers (goals are volatile: not before).
  bool goalsMatched(std::chrono::milliseconds timeout) {
    return goal_pose_pub_->waitForMatched(1, timeout) &&
           planner_goal_pub_->waitForMatched(1, timeout);
  }

  const Status* status(const std::string& name) const {
    const auto it = statuses.find(name);
    return it == statuses.end() ? nullptr : &it->second;
  }
  long long counter(const std::string& status_name, const std::string& key) const {
    const Status* s = status(status_name);
    return s == nullptr ? -1 : s->counter(key);
  }
  // The last planner/status whose goal_id is `id` and status `code`, or nullptr.
  const PlannerState* lastState(const std::string& id, std::uint8_t code) const {
    for (auto it = states.rbegin(); it != states.rend(); ++it)
      if (it->goal_id == id && it->status == code) return &*it;
    return nullptr;
  }

  std::unique_ptr<Node> node;
  Grid global;
  std::vector<Clock::time_point> update_received;
  std::vector<Plan> plans;
  std::vector<PlannerState> states;
  std::map<std::string, Status> statuses;  // /diagnostics of "planner: <task>"
  Pose truth;
  std::size_t truths = 0;
  std::int64_t sim_ns = 0;

 private:
  std::string frame_, id_;
  std::shared_ptr<dds::Subscription<msg::Path>> plan_sub_;
  std::shared_ptr<dds::Subscription<msg::PlannerStatus>> status_sub_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGrid>> costmap_sub_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGridUpdate>> updates_sub_;
  std::shared_ptr<dds::Subscription<msg::DiagnosticArray>> diag_sub_;
  std::shared_ptr<dds::Subscription<msg::Odometry>> truth_sub_;
  std::shared_ptr<dds::Subscription<msg::Clock>> clock_sub_;
  std::shared_ptr<dds::Publisher<msg::PoseStamped>> goal_pose_pub_;
  std::shared_ptr<dds::Publisher<msg::PlannerGoal>> planner_goal_pub_;
};

}  // namespace amr::test::planner
