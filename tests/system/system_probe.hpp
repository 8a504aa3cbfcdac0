// What the system tests see of the whole graph: the simulator's events (sim/events, latched:
// collisions and goals reached), its ground truth and /clock, the controller's status and
// /cmd_vel, and /plan; and what they send: /goal_pose, as RViz does.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace amr::test::system {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct Event {
  std::uint8_t kind = 0;  // msg::SimEventConstants
  std::string detail;
  double t_s = 0.0;  // sim time
  double x = 0.0, y = 0.0;
};

class Probe {
 public:
  Probe() {
    NodeOptions o;
    o.name = unique("system_probe");
    o.domain_id = useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<Node>(o);
    events_sub_ = node->createSubscription(
        topics::kSimEvents, [this](const msg::SimEvent& m, const dds::SampleInfo&) {
          events.push_back({m.kind, std::string(dds::view(m.detail)),
                            static_cast<double>(toNanoseconds(m.header.stamp)) * 1e-9,
                            m.robot_pose.position.x, m.robot_pose.position.y});
        });
    truth_sub_ = node->createSubscription(
        topics::kSimGroundTruth, [this](const msg::Odometry& m, const dds::SampleInfo&) {
          const double x = m.pose.pose.position.x, y = m.pose.pose.position.y;
          if (truths > 0) travelled_m += std::hypot(x - truth_x, y - truth_y);
          truth_x = x;
          truth_y = y;
          ++truths;
        });
    clock_sub_ = node->createSubscription(
        topics::kClock,
        [this](const msg::Clock& m, const dds::SampleInfo&) { sim_ns = toNanoseconds(m.clock); });
    // Deeper than the catalogue's reader: every cycle's status is counted.
    dds::Qos status_qos = topics::kControllerStatus.qos.reader;
    status_qos.depth = 100;
    status_sub_ = node->createSubscription<msg::ControllerStatus>(
        topics::kControllerStatus.name, status_qos,
        [this](const msg::ControllerStatus& m, const dds::SampleInfo&) {
          ++controller_states[std::string(dds::view(m.status_name))];
          ++monitor_reasons[std::string(dds::view(m.monitor_reason))];
          last_status = m.status;
          last_status_text = describeStatus(m);
          if (std::isfinite(m.clearance_m))
            min_clearance_m = std::min(min_clearance_m, m.clearance_m);
        });
    cmd_sub_ = node->createSubscription(topics::kCmdVel,
                                        [this](const msg::Twist& m, const dds::SampleInfo&) {
                                          ++cmds;
                                          const double speed = std::hypot(m.linear.x, m.linear.y);
                                          max_cmd_speed_mps = std::max(max_cmd_speed_mps, speed);
                                          if (speed > 1e-3 || std::abs(m.angular.z) > 1e-3)
                                            ++moving_cmds;
                                        });
    plan_sub_ =
        node->createSubscription(topics::kPlan, [this](const msg::Path& m, const dds::SampleInfo&) {
          ++plans;
          plan_poses = dds::view(m.poses).size();
        });
    goal_pose_pub_ = node->createPublisher(topics::kGoalPose);
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil(*node, done, timeout, each);
  }

  // Goals are volatile: only a matched planner reader gets one.
  bool goalMatched(std::chrono::milliseconds timeout) {
    return goal_pose_pub_->waitForMatched(1, timeout);
  }
  void sendGoalPose(double x, double y, double yaw) {
    msg::PoseStamped m{};
    m.header.stamp = node->now();
    dds::borrow(m.header.frame_id, frame_);
    m.pose.position.x = x;
    m.pose.position.y = y;
    m.pose.orientation.z = std::sin(yaw / 2.0);
    m.pose.orientation.w = std::cos(yaw / 2.0);
    goal_pose_pub_->publish(m);
  }

  // The fields that say why a controller does not drive: status, trap, the field's terms, the
  // monitor's verdict.
  static std::string describeStatus(const msg::ControllerStatus& m) {
    const auto v = [](const char* name, double x, double y) {
      char b[96];
      std::snprintf(b, sizeof b, " %s (%.2f, %.2f)", name, x, y);
      return std::string(b);
    };
    char b[256];
    std::snprintf(b, sizeof b,
                  "t %.2f s %s, trap %s, escapes %d, monitor %s, clearance %.3f m, speed scale "
                  "%.2f, remaining %.2f m;",
                  static_cast<double>(toNanoseconds(m.header.stamp)) * 1e-9,
                  std::string(dds::view(m.status_name)).c_str(),
                  std::string(dds::view(m.trap)).c_str(), m.escapes,
                  std::string(dds::view(m.monitor_reason)).c_str(), m.clearance_m, m.speed_scale,
                  m.distance_remaining_m);
    return b + v("local goal", m.local_goal.x, m.local_goal.y) +
           v("attraction", m.attraction_local.x + m.attraction_goal.x,
             m.attraction_local.y + m.attraction_goal.y) +
           v("repulsion", m.repulsion.x, m.repulsion.y) + v("escape", m.escape.x, m.escape.y) +
           v("total", m.total.x, m.total.y) +
           v("controller v", m.controller_twist.linear.x, m.controller_twist.linear.y) +
           v("cmd_vel v", m.cmd_vel.linear.x, m.cmd_vel.linear.y);
  }

  const Event* firstEvent(std::uint8_t kind) const {
    for (const auto& e : events)
      if (e.kind == kind) return &e;
    return nullptr;
  }
  double simSeconds() const { return static_cast<double>(sim_ns) * 1e-9; }

  std::unique_ptr<Node> node;
  std::vector<Event> events;
  double truth_x = 0.0, truth_y = 0.0, travelled_m = 0.0;
  std::size_t truths = 0;
  std::int64_t sim_ns = 0;
  std::map<std::string, std::size_t> controller_states;  // status_name -> cycles
  std::map<std::string, std::size_t> monitor_reasons;    // monitor_reason -> cycles
  std::uint8_t last_status = 0;
  std::string last_status_text;  // describeStatus of the last controller/status
  double min_clearance_m = std::numeric_limits<double>::infinity();  // footprint to a point
  std::size_t cmds = 0, moving_cmds = 0;
  double max_cmd_speed_mps = 0.0;
  std::size_t plans = 0, plan_poses = 0;

 private:
  std::string frame_ = "map";
  std::shared_ptr<dds::Subscription<msg::SimEvent>> events_sub_;
  std::shared_ptr<dds::Subscription<msg::Odometry>> truth_sub_;
  std::shared_ptr<dds::Subscription<msg::Clock>> clock_sub_;
  std::shared_ptr<dds::Subscription<msg::ControllerStatus>> status_sub_;
  std::shared_ptr<dds::Subscription<msg::Twist>> cmd_sub_;
  std::shared_ptr<dds::Subscription<msg::Path>> plan_sub_;
  std::shared_ptr<dds::Publisher<msg::PoseStamped>> goal_pose_pub_;
};

}  // namespace amr::test::system
