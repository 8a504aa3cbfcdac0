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
#include "amr/maps/occupancy_grid.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"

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
  const auto& q = m.info.origin.orientation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  out.grid.origin.x = m.info.origin.position.x;
  out.grid.origin.y = m.info.origin.position.y;
  out.grid.origin.yaw =
      std::isfinite(norm) && norm > 1e-9
          ? std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
          : NAN;
  const auto data = dds::view(m.data);
  out.grid.data.assign(data.begin(), data.end());
}

enum class CloudStatus {
  kOk,
  kNoXyz,      // no float32 x, y, z fields inside the point
  kBigEndian,  // the floats are not in this host's (little-endian) order
  kBadSize,    // point_step 0, row_step < width * point_step, or fewer bytes than height rows
};

inline std::string_view toString(CloudStatus s) {
  switch (s) {
    case CloudStatus::kOk:
      return "ok";
    case CloudStatus::kNoXyz:
      return "no_xyz_float32";
    case CloudStatus::kBigEndian:
      return "big_endian";
    case CloudStatus::kBadSize:
      return "bad_size";
  }
  return "unknown";
}

/// The returns of a sensor_msgs/PointCloud2 in its own frame (the DDS sample is a loan).
struct Cloud {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  std::vector<Eigen::Vector3f> points;  // finite only
  std::uint64_t non_finite = 0;         // points left out: a NaN or inf coordinate
};

/// x, y, z float32 (any offsets, any point_step) of every point; non-finite points are left out
/// and counted in out.non_finite.
inline CloudStatus fromMsg(const msg::PointCloud2& m, Cloud& out) {
  out.frame_id = std::string(dds::view(m.header.frame_id));
  out.stamp_ns = toNanoseconds(m.header.stamp);
  out.points.clear();
  out.non_finite = 0;
  if (m.is_bigendian) return CloudStatus::kBigEndian;
  std::uint32_t offset[3] = {0, 0, 0};
  bool found[3] = {false, false, false};
  constexpr std::string_view kNames[3] = {"x", "y", "z"};
  for (const auto& f : dds::view(m.fields)) {
    for (int k = 0; k < 3; ++k) {
      if (dds::view(f.name) != kNames[k]) continue;
      if (f.datatype != msg::PointFieldConstants::FLOAT32 || f.count < 1)
        return CloudStatus::kNoXyz;
      offset[k] = f.offset;
      found[k] = true;
    }
  }
  if (!found[0] || !found[1] || !found[2]) return CloudStatus::kNoXyz;
  for (const std::uint32_t o : offset) {
    if (static_cast<std::uint64_t>(o) + 4 > m.point_step) return CloudStatus::kNoXyz;
  }
  const auto data = dds::view(m.data);
  if (m.point_step == 0 ||
      static_cast<std::uint64_t>(m.row_step) < static_cast<std::uint64_t>(m.width) * m.point_step ||
      static_cast<std::uint64_t>(data.size()) < static_cast<std::uint64_t>(m.row_step) * m.height)
    return CloudStatus::kBadSize;
  out.points.reserve(static_cast<std::size_t>(m.width) * m.height);
  for (std::size_t row = 0; row < m.height; ++row) {
    const std::uint8_t* base = data.data() + row * m.row_step;
    for (std::size_t i = 0; i < m.width; ++i) {
      const std::uint8_t* point = base + i * m.point_step;
      float v[3];
      for (int k = 0; k < 3; ++k)
        std::memcpy(&v[k], point + offset[k], sizeof(float));
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
        ++out.non_finite;
        continue;
      }
      out.points.emplace_back(v[0], v[1], v[2]);
    }
  }
  return CloudStatus::kOk;
}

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
