// costmap: messages <-> amr_costmap / amr_maps types, in one place. Outgoing messages BORROW the
// buffers of the data they are made from (amr::dds::borrow), so that data must outlive the
// publish call.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/costmap/costmap.hpp"
#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"
#include "amr/tf_ros/point_cloud.hpp"

namespace amr::costmap_node {

/// A /map as received: its frame (must be the costmap's) and the grid.
struct MapInput {
  std::string frame_id;
  maps::OccupancyGrid grid;
};

/// nav_msgs/OccupancyGrid into the grid; its validity (size, resolution, origin, yaw) is the
/// static layer's call (MapStatus). A non-finite or zero quaternion gives a NaN yaw.
inline void fromMsg(const msg::OccupancyGrid& m, MapInput& out) {
  out.frame_id = std::string(dds::view(m.header.frame_id));
  out.grid.resolution_m = m.info.resolution;
  out.grid.width = m.info.width;
  out.grid.height = m.info.height;
  out.grid.origin.x = m.info.origin.position.x;
  out.grid.origin.y = m.info.origin.position.y;
  out.grid.origin.yaw = tf_ros::yawFromQuaternionMsg(m.info.origin.orientation);  // any norm
  const auto data = dds::view(m.data);
  out.grid.data.assign(data.begin(), data.end());
}

// /scan_points: the one PointCloud2 parser (amr/tf_ros/point_cloud.hpp).
using tf_ros::Cloud;
using tf_ros::CloudStatus;
using tf_ros::fromMsg;
using tf_ros::toString;

/// nav_msgs/OccupancyGrid (/<instance>/costmap) borrowing the cells of `grid` and `frame_id`.
inline void toMsg(maps::OccupancyGrid& grid, std::int64_t stamp_ns, const std::string& frame_id,
                  msg::OccupancyGrid& out) {
  out = msg::OccupancyGrid{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  out.info.map_load_time = toTimeMsg(stamp_ns);
  out.info.resolution = static_cast<float>(grid.resolution_m);
  out.info.width = grid.width;
  out.info.height = grid.height;
  out.info.origin.position.x = grid.origin.x;
  out.info.origin.position.y = grid.origin.y;
  out.info.origin.orientation = tf_ros::yawToQuaternionMsg(grid.origin.yaw);
  dds::borrow(out.data, grid.data);
}

/// map_msgs/OccupancyGridUpdate (/<instance>/costmap_updates) borrowing the values of `update`
/// and `frame_id`.
inline void toMsg(costmap::OccupancyGridUpdate& update, std::int64_t stamp_ns,
                  const std::string& frame_id, msg::OccupancyGridUpdate& out) {
  out = msg::OccupancyGridUpdate{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  out.x = static_cast<std::int32_t>(update.x);
  out.y = static_cast<std::int32_t>(update.y);
  out.width = update.width;
  out.height = update.height;
  dds::borrow(out.data, update.data);
}

}  // namespace amr::costmap_node
