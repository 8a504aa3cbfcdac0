// navigator: messages <-> amr_navigation types, in one place. Outgoing messages BORROW the
// strings they are made from (amr::dds::borrow), so those must outlive the publish call.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/msg/types.hpp"
#include "amr/navigation/navigator.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::navigator_node {

inline geometry::Pose2 fromMsg(const msg::Pose& p) {
  return {p.position.x, p.position.y, tf_ros::yawFromQuaternionMsg(p.orientation)};
}

inline void toMsg(const geometry::Pose2& p, msg::Pose& out) {
  out = msg::Pose{};
  out.position.x = p.x;
  out.position.y = p.y;
  out.orientation = tf_ros::yawToQuaternionMsg(p.yaw);
}

/// navigate/goal. A NaN or zero quaternion gives a NaN yaw: the navigator rejects the goal.
inline navigation::Goal fromMsg(const msg::NavigationGoal& m) {
  navigation::Goal g;
  g.goal_id = std::string(dds::view(m.goal_id));
  g.client_id = std::string(dds::view(m.client_id));
  g.frame_id = std::string(dds::view(m.target.header.frame_id));
  g.target = fromMsg(m.target.pose);
  g.xy_tolerance_m = m.xy_tolerance_m;
  g.yaw_tolerance_rad = m.yaw_tolerance_rad;
  g.timeout_s = m.timeout_s;
  return g;
}

/// Garbage on the wire (counted by the node; the navigator rejects it with its reason).
inline bool isFinite(const navigation::Goal& g) {
  return g.target.isFinite() && std::isfinite(g.xy_tolerance_m) &&
         std::isfinite(g.yaw_tolerance_rad) && std::isfinite(g.timeout_s);
}

inline navigation::CancelRequest fromMsg(const msg::NavigationCancel& m) {
  return {std::string(dds::view(m.goal_id)), std::string(dds::view(m.client_id))};
}

inline navigation::PlannerState plannerState(std::uint8_t code) {
  using C = msg::PlannerStatusConstants;
  using S = navigation::PlannerState;
  switch (code) {
    case C::PLANNING:
      return S::kPlanning;
    case C::OK:
      return S::kOk;
    case C::NO_PATH:
      return S::kNoPath;
    case C::INVALID_START:
      return S::kInvalidStart;
    case C::REJECTED_OUTSIDE_MAP:
      return S::kRejectedOutsideMap;
    case C::REJECTED_BLOCKED:
      return S::kRejectedBlocked;
    case C::REJECTED_INVALID:
      return S::kRejectedInvalid;
    default:
      return S::kIdle;
  }
}

inline navigation::PlannerFeedback fromMsg(const msg::PlannerStatus& m) {
  return {std::string(dds::view(m.goal_id)), plannerState(m.status),
          std::string(dds::view(m.reason)), m.length_m};
}

inline navigation::ControllerProgress fromMsg(const msg::ControllerStatus& m) {
  using C = msg::ControllerStatusConstants;
  navigation::ControllerProgress p;
  p.distance_remaining_m = std::isfinite(m.distance_remaining_m) ? m.distance_remaining_m : -1.0;
  p.stuck = m.status == C::STUCK;
  p.escaping = m.status == C::ESCAPING;
  p.yielding = m.status == C::YIELDING;
  p.goal_reached = m.status == C::GOAL_REACHED;
  return p;
}

/// nav_msgs/Odometry: the pose in its frame and the planar speed (body twist).
struct OdomInput {
  std::string frame_id;
  geometry::Pose2 pose;
  double speed_mps = 0.0;
};

inline OdomInput fromMsg(const msg::Odometry& m) {
  return {std::string(dds::view(m.header.frame_id)), fromMsg(m.pose.pose),
          std::hypot(m.twist.twist.linear.x, m.twist.twist.linear.y)};
}

/// amr_msgs/TrackedObstacleArray (odom) into the body frame of the robot at `robot` (odom).
/// Returns the array's frame.
inline std::string fromMsg(const msg::TrackedObstacleArray& m, const geometry::Pose2& robot,
                           std::vector<navigation::MovingObstacle>& out) {
  out.clear();
  const Eigen::Matrix2d r_t = robot.rotation().transpose();
  for (const auto& o : dds::view(m.obstacles)) {
    navigation::MovingObstacle b;
    b.position_m = r_t * (Eigen::Vector2d(o.pose.position.x, o.pose.position.y) -
                          Eigen::Vector2d(robot.x, robot.y));
    b.velocity_mps = r_t * Eigen::Vector2d(o.velocity.x, o.velocity.y);
    b.moving = o.moving;
    if (b.position_m.allFinite() && b.velocity_mps.allFinite()) out.push_back(b);
  }
  return std::string(dds::view(m.header.frame_id));
}

/// navigate/status. `strings` holds the copies the message borrows (goal id, client id, frame,
/// reason), reused.
struct StatusStrings {
  std::string goal_id, client_id, frame_id, reason;
};

inline void toMsg(const navigation::Status& s, std::int64_t stamp_ns, StatusStrings& strings,
                  msg::NavigationStatus& out) {
  strings = {s.goal_id, s.client_id, s.frame_id, s.reason};
  out = msg::NavigationStatus{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, strings.frame_id);
  dds::borrow(out.goal_id, strings.goal_id);
  dds::borrow(out.client_id, strings.client_id);
  out.state = static_cast<std::uint8_t>(s.state);
  out.target.header = out.header;
  toMsg(s.target, out.target.pose);
  out.distance_remaining_m = s.distance_remaining_m;
  out.elapsed_s = s.elapsed_s;
  out.speed_mps = s.speed_mps;
  out.recoveries = s.recoveries;
  dds::borrow(out.reason, strings.reason);
}

/// planner/goal for kSend (the request) and kClear (cancel = TRUE, naming the last request).
inline void toMsg(const navigation::PlanRequest& r, std::int64_t stamp_ns, msg::PlannerGoal& out) {
  out = msg::PlannerGoal{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, r.frame_id);
  dds::borrow(out.goal_id, r.request_id);
  out.target.header = out.header;
  toMsg(r.target, out.target.pose);
  out.tolerance_m = 0.0;  // the planner's goal_tolerance_m
}

inline void toCancelMsg(const std::string& request_id, std::int64_t stamp_ns,
                        msg::PlannerGoal& out) {
  out = msg::PlannerGoal{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.goal_id, request_id);
  out.cancel = true;
}

/// What controller/enable carries.
struct EnableState {
  bool enabled = false;
  std::string request_id;  // empty when off
  double xy_tolerance_m = 0.0;
  double yaw_tolerance_rad = 0.0;
  bool operator==(const EnableState&) const = default;
};

inline void toMsg(const EnableState& e, std::int64_t stamp_ns, msg::ControllerEnable& out) {
  out = msg::ControllerEnable{};
  out.header.stamp = toTimeMsg(stamp_ns);
  out.enabled = e.enabled;
  dds::borrow(out.goal_id, e.request_id);
  out.xy_goal_tolerance_m = e.xy_tolerance_m;
  out.yaw_goal_tolerance_rad = e.yaw_tolerance_rad;
}

inline msg::Twist toMsg(const geometry::Twist2& t) {
  msg::Twist out{};
  out.linear.x = t.vx;
  out.linear.y = t.vy;
  out.angular.z = t.wz;
  return out;
}

/// An empty nav_msgs/Path in `frame_id` (the controller's empty-plan rule: off).
inline void emptyPath(const std::string& frame_id, std::int64_t stamp_ns, msg::Path& out) {
  out = msg::Path{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
}

}  // namespace amr::navigator_node
