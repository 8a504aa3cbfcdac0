// controller: messages <-> amr_control types, in one place. Outgoing messages BORROW the strings
// they are made from (amr::dds::borrow), so those must outlive the publish call.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "amr/control/collision_monitor.hpp"
#include "amr/control/controller.hpp"
#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/msg/types.hpp"
#include "amr/perception/obstacle_tracker.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::controller_node {

/// nav_msgs/Path as planar poses in its header's frame.
struct PathInput {
  std::string frame_id;
  std::vector<geometry::Pose2> poses;
};

inline void fromMsg(const msg::Path& m, PathInput& out) {
  out.frame_id = std::string(dds::view(m.header.frame_id));
  out.poses.clear();
  for (const auto& p : dds::view(m.poses))
    out.poses.push_back(
        {p.pose.position.x, p.pose.position.y, tf_ros::yawFromQuaternionMsg(p.pose.orientation)});
}

/// nav_msgs/Odometry: the pose in its frame and the body twist (child frame).
struct OdomInput {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  geometry::Pose2 pose;
  geometry::Twist2 body_twist;
};

inline OdomInput fromMsg(const msg::Odometry& m) {
  OdomInput o;
  o.frame_id = std::string(dds::view(m.header.frame_id));
  o.stamp_ns = toNanoseconds(m.header.stamp);
  o.pose = {m.pose.pose.position.x, m.pose.pose.position.y,
            tf_ros::yawFromQuaternionMsg(m.pose.pose.orientation)};
  o.body_twist = {m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z};
  return o;
}

/// nav_msgs/OccupancyGrid (the local costmap) as the centres of its lethal cells (100), in the
/// grid's frame. `valid` is false for a grid whose size, resolution or origin cannot be used.
struct CostmapInput {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  std::vector<Eigen::Vector2d> lethal;
  bool valid = false;
};

inline void fromMsg(const msg::OccupancyGrid& m, CostmapInput& out) {
  constexpr std::int8_t kLethal = 100;  // Nav2's translation of LETHAL_OBSTACLE
  out.frame_id = std::string(dds::view(m.header.frame_id));
  out.stamp_ns = toNanoseconds(m.header.stamp);
  out.lethal.clear();
  const auto data = dds::view(m.data);
  const double res = m.info.resolution;
  const auto& o = m.info.origin;
  const double yaw = tf_ros::yawFromQuaternionMsg(o.orientation);
  const std::size_t w = m.info.width;
  out.valid = std::isfinite(res) && res > 0.0 && std::isfinite(yaw) &&
              std::isfinite(o.position.x) && std::isfinite(o.position.y) &&
              data.size() == w * static_cast<std::size_t>(m.info.height);
  if (!out.valid) return;
  const geometry::Pose2 origin{o.position.x, o.position.y, yaw};
  const Eigen::Matrix2d R = origin.rotation();
  const Eigen::Vector2d t = origin.translation();
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data[i] != kLethal) continue;
    const std::size_t row = i / w;  // cells are row-major from the origin
    const Eigen::Vector2d cell((static_cast<double>(i % w) + 0.5) * res,
                               (static_cast<double>(row) + 0.5) * res);
    out.lethal.emplace_back(R * cell + t);
  }
}

/// amr_msgs/TrackedObstacleArray as tracks (position, velocity, radius, moving).
inline std::string fromMsg(const msg::TrackedObstacleArray& m,
                           std::vector<perception::Track>& out) {
  out.clear();
  for (const auto& o : dds::view(m.obstacles)) {
    perception::Track t;
    t.id = o.id;
    t.position_m = {o.pose.position.x, o.pose.position.y};
    t.velocity_mps = {o.velocity.x, o.velocity.y};
    t.radius_m = o.radius;
    t.confirmed = true;
    t.moving = o.moving;
    t.age_s = o.age;
    out.push_back(t);
  }
  return std::string(dds::view(m.header.frame_id));
}

/// amr_msgs/ControllerEnable, the navigator's switch. A tolerance that is not finite reads as 0
/// (the node's parameter), so two samples compare equal when they mean the same.
struct EnableInput {
  bool enabled = false;
  std::string goal_id;                  // the plan request followed; empty when off
  double xy_goal_tolerance_m = 0.0;     // <= 0: the node's parameter
  double yaw_goal_tolerance_rad = 0.0;  // 0: the node's parameter; < 0: any heading
  bool operator==(const EnableInput&) const = default;
};

inline EnableInput fromMsg(const msg::ControllerEnable& m) {
  const auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };
  return {m.enabled, std::string(dds::view(m.goal_id)), finite(m.xy_goal_tolerance_m),
          finite(m.yaw_goal_tolerance_rad)};
}

/// The controller's parameters for an enabled goal: its tolerances where given (> 0), else the
/// node's; any heading (yaw < 0) as pi, the largest yaw error there is.
inline control::ControllerParams withGoalTolerances(control::ControllerParams k,
                                                    const EnableInput& e) {
  if (e.xy_goal_tolerance_m > 0.0) k.xy_goal_tolerance_m = e.xy_goal_tolerance_m;
  if (e.yaw_goal_tolerance_rad > 0.0) k.yaw_goal_tolerance_rad = e.yaw_goal_tolerance_rad;
  if (e.yaw_goal_tolerance_rad < 0.0) k.yaw_goal_tolerance_rad = geometry::kPi;
  return k;
}

inline msg::Twist toMsg(const geometry::Twist2& t) {
  msg::Twist out{};
  out.linear.x = t.vx;
  out.linear.y = t.vy;
  out.angular.z = t.wz;
  return out;
}

inline msg::Vector3 toMsg(const Eigen::Vector2d& v) {
  msg::Vector3 out{};
  out.x = v.x();
  out.y = v.y();
  return out;
}

inline std::uint8_t statusCode(control::ControlStatus s) {
  using C = msg::ControllerStatusConstants;
  switch (s) {
    case control::ControlStatus::kNoPath:
      return C::NO_PATH;
    case control::ControlStatus::kNoState:
      return C::NO_STATE;
    case control::ControlStatus::kInvalidInput:
      return C::INVALID_INPUT;
    case control::ControlStatus::kFollowing:
      return C::FOLLOWING;
    case control::ControlStatus::kEscaping:
      return C::ESCAPING;
    case control::ControlStatus::kStuck:
      return C::STUCK;
    case control::ControlStatus::kGoalReached:
      return C::GOAL_REACHED;
    case control::ControlStatus::kYielding:
      return C::YIELDING;
  }
  return C::NO_PATH;
}

inline std::uint8_t monitorCode(control::MonitorState s) {
  using C = msg::ControllerStatusConstants;
  switch (s) {
    case control::MonitorState::kPass:
      return C::MONITOR_PASS;
    case control::MonitorState::kSlow:
      return C::MONITOR_SLOW;
    case control::MonitorState::kStop:
      return C::MONITOR_STOP;
  }
  return C::MONITOR_STOP;
}

/// Strings the status message borrows: the node keeps them.
struct StatusStrings {
  std::string frame_id;
  std::string algorithm;
  std::string status_name;
  std::string trap;
  std::string monitor_reason;
};

/// amr_msgs/ControllerStatus of one cycle. `have_path`: distances are -1 without one;
/// `points_stamp_ns`: the stamp of the points the cycle used (0: none yet); `disabled`: the
/// navigator switched the controller off (status NO_PATH, named "disabled").
inline void toMsg(const control::ControlOutput& c, const control::MonitorResult& m, bool have_path,
                  double points_age_s, std::int64_t points_stamp_ns, std::int64_t stamp_ns,
                  bool disabled, StatusStrings& strings, msg::ControllerStatus& out) {
  out = msg::ControllerStatus{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, strings.frame_id);
  dds::borrow(out.algorithm, strings.algorithm);
  out.status = disabled ? msg::ControllerStatusConstants::NO_PATH : statusCode(c.status);
  strings.status_name = disabled ? "disabled" : control::toString(c.status);
  strings.trap = control::toString(c.trap);
  strings.monitor_reason = control::toString(m.reason);
  dds::borrow(out.status_name, strings.status_name);
  dds::borrow(out.trap, strings.trap);
  dds::borrow(out.monitor_reason, strings.monitor_reason);
  out.local_goal.x = c.local_goal_m.x();
  out.local_goal.y = c.local_goal_m.y();
  out.local_goal_arc_m = c.local_goal_arc_m;
  out.attraction_local = toMsg(c.forces.attraction_local);
  out.attraction_goal = toMsg(c.forces.attraction_goal);
  out.repulsion = toMsg(c.forces.repulsion);
  out.repulsion_goal = toMsg(c.forces.repulsion_goal);
  out.dynamic_perpendicular = toMsg(c.forces.dynamic_perpendicular);
  out.dynamic_along = toMsg(c.forces.dynamic_along);
  out.escape = toMsg(c.forces.escape);
  out.total = toMsg(c.forces.total);
  out.controller_twist = toMsg(c.twist);
  out.cmd_vel = toMsg(m.twist);
  out.monitor_state = monitorCode(m.state);
  out.time_to_collision_s = m.time_to_collision_s;
  out.distance_remaining_m = have_path ? c.distance_remaining_m : -1.0;
  out.goal_distance_m = have_path ? c.goal_distance_m : -1.0;
  out.clearance_m = std::min(c.min_clearance_m, m.min_distance_m);
  out.speed_scale = c.speed_scale;
  out.escapes = c.escapes;
  out.points_age_s = points_age_s;
  out.points_stamp = toTimeMsg(points_stamp_ns);
}

}  // namespace amr::controller_node
