// planner: messages <-> amr_planning / amr_costmap types, in one place. Outgoing messages BORROW
// the buffers of the data they are made from (amr::dds::borrow), so that data must outlive the
// publish call.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "amr/costmap/costmap.hpp"
#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/msg/types.hpp"
#include "amr/planning/global_planner.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::planner_node {

/// A goal as received: its frame and its planar pose in that frame.
struct GoalInput {
  std::string frame_id;
  geometry::Pose2 pose;
};

inline GoalInput fromMsg(const msg::PoseStamped& m) {
  return {std::string(dds::view(m.header.frame_id)),
          {m.pose.position.x, m.pose.position.y, tf_ros::yawFromQuaternionMsg(m.pose.orientation)}};
}

/// nav_msgs/OccupancyGrid (the global costmap, Nav2's cost translation) into costs. Returns an
/// empty string, or why it was refused (frame, rotated, geometry, data size).
inline std::string fromMsg(const msg::OccupancyGrid& m, std::string_view expected_frame,
                           costmap::Costmap& out) {
  const std::string frame(dds::view(m.header.frame_id));
  if (frame != expected_frame)
    return "frame '" + frame + "', not '" + std::string(expected_frame) + "'";
  const double yaw = tf_ros::yawFromQuaternionMsg(m.info.origin.orientation);
  if (!(std::abs(yaw) < 1e-6)) return "origin rotated (costmaps are axis-aligned)";
  costmap::CostmapGeometry g;
  g.resolution_m = m.info.resolution;
  g.origin_x_m = m.info.origin.position.x;
  g.origin_y_m = m.info.origin.position.y;
  g.width = m.info.width;
  g.height = m.info.height;
  const auto problems = g.validate();
  if (!problems.empty()) return problems.front();
  if (g.width == 0 || g.height == 0) return "empty grid";
  const auto data = dds::view(m.data);
  if (data.size() != static_cast<std::size_t>(g.width) * g.height)
    return std::to_string(data.size()) + " values for " + std::to_string(g.width) + " x " +
           std::to_string(g.height) + " cells";
  if (out.geometry() != g) out = costmap::Costmap(g, costmap::kNoInformation);
  auto& cells = out.data();
  for (std::size_t i = 0; i < data.size(); ++i)
    cells[i] = planning::costFromOccupancyValue(data[i]);
  return {};
}

/// map_msgs/OccupancyGridUpdate as costs.
struct UpdateInput {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  std::int64_t x = 0;
  std::int64_t y = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> costs;
};

inline void fromMsg(const msg::OccupancyGridUpdate& m, UpdateInput& out) {
  out.frame_id = std::string(dds::view(m.header.frame_id));
  out.stamp_ns = toNanoseconds(m.header.stamp);
  out.x = m.x;
  out.y = m.y;
  out.width = m.width;
  out.height = m.height;
  const auto data = dds::view(m.data);
  out.costs.resize(data.size());
  for (std::size_t i = 0; i < data.size(); ++i)
    out.costs[i] = planning::costFromOccupancyValue(data[i]);
}

inline void toMsg(const geometry::Pose2& p, msg::Pose& out) {
  out = msg::Pose{};
  out.position.x = p.x;
  out.position.y = p.y;
  out.orientation = tf_ros::yawToQuaternionMsg(p.yaw);
}

/// nav_msgs/Path of the smoothed path; `poses` is the reused storage the message borrows, and
/// `frame_id` must outlive the publish too.
inline void toMsg(const std::vector<planning::PathPose>& path, std::int64_t stamp_ns,
                  const std::string& frame_id, std::vector<msg::PoseStamped>& poses,
                  msg::Path& out) {
  out = msg::Path{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  poses.assign(path.size(), msg::PoseStamped{});
  for (std::size_t i = 0; i < path.size(); ++i) {
    poses[i].header = out.header;
    toMsg({path[i].x_m, path[i].y_m, path[i].yaw_rad}, poses[i].pose);
  }
  dds::borrow(out.poses, poses.data(), poses.size());
}

}  // namespace amr::planner_node
