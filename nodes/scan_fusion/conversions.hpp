// scan_fusion: messages <-> amr_fusion types, in one place. Outgoing messages BORROW the buffers
// of the data they are made from (amr::dds::borrow), so that data must outlive the publish call.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/fusion/scan_merger.hpp"
#include "amr/geometry/laser_scan.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::scan_fusion {

using tf_ros::fromMsg;  // sensor_msgs/LaserScan (amr/tf_ros/conversions.hpp)

/// CameraInfo K and size; the distortion is assumed zero (rectified depth, as the D435i gives).
inline fusion::CameraIntrinsics fromMsg(const msg::CameraInfo& m) {
  return {static_cast<int>(m.width), static_cast<int>(m.height), m.k[0], m.k[4], m.k[2], m.k[5]};
}

enum class ImageStatus { kOk, kUnsupportedEncoding, kBadStep };

/// A depth image as the node holds it in its tf filter (the DDS sample is only a loan), with the
/// CameraInfo that was the latest when it arrived.
struct DepthFrame {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> depth_mm;
  fusion::CameraIntrinsics intrinsics;

  fusion::DepthImageView view() const { return {frame_id, stamp_ns, width, height, depth_mm}; }
};

/// A 16UC1 image (depth in mm) into `depth_mm` (host order); 32FC1 and others are refused.
inline ImageStatus fromMsg(const msg::Image& m, std::vector<std::uint16_t>& depth_mm) {
  if (dds::view(m.encoding) != "16UC1" && dds::view(m.encoding) != "mono16")
    return ImageStatus::kUnsupportedEncoding;
  const auto data = dds::view(m.data);
  const std::size_t row_bytes = static_cast<std::size_t>(m.width) * 2;
  if (m.step < row_bytes || data.size() < static_cast<std::size_t>(m.step) * m.height)
    return ImageStatus::kBadStep;
  depth_mm.resize(static_cast<std::size_t>(m.width) * m.height);
  for (std::size_t v = 0; v < m.height; ++v) {
    const std::uint8_t* row = data.data() + v * m.step;
    for (std::size_t u = 0; u < m.width; ++u) {
      const std::uint16_t lo = row[2 * u];
      const std::uint16_t hi = row[2 * u + 1];
      depth_mm[v * m.width + u] = m.is_bigendian != 0 ? static_cast<std::uint16_t>((lo << 8U) | hi)
                                                      : static_cast<std::uint16_t>((hi << 8U) | lo);
    }
  }
  return ImageStatus::kOk;
}

/// sensor_msgs/LaserScan borrowing the ranges and frame id of `scan`.
inline void toMsg(geometry::LaserScanData& scan, msg::LaserScan& out) {
  out = msg::LaserScan{};
  out.header.stamp = toTimeMsg(scan.stamp_ns);
  dds::borrow(out.header.frame_id, scan.frame_id);
  out.angle_min = static_cast<float>(scan.angle_min_rad);
  out.angle_max = static_cast<float>(scan.angle_max_rad);
  out.angle_increment = static_cast<float>(scan.angle_increment_rad);
  out.time_increment = static_cast<float>(scan.time_increment_s);
  out.scan_time = static_cast<float>(scan.scan_time_s);
  out.range_min = static_cast<float>(scan.range_min_m);
  out.range_max = static_cast<float>(scan.range_max_m);
  dds::borrow(out.ranges, scan.ranges_m);
}

/// The x, y, z float32 layout of /scan_points (what RViz and the costmap obstacle layer read).
struct PointCloudMessage {
  std::array<std::string, 3> names{"x", "y", "z"};
  std::array<msg::PointField, 3> fields{};
  std::vector<std::uint8_t> bytes;
  msg::PointCloud2 cloud{};
};

inline void toMsg(const std::vector<fusion::Point3f>& points, std::int64_t stamp_ns,
                  const std::string& frame_id, PointCloudMessage& out) {
  static_assert(sizeof(fusion::Point3f) == 12);
  out.bytes.resize(points.size() * sizeof(fusion::Point3f));
  if (!points.empty()) std::memcpy(out.bytes.data(), points.data(), out.bytes.size());
  for (std::size_t i = 0; i < 3; ++i) {
    out.fields[i] = msg::PointField{};
    dds::borrow(out.fields[i].name, out.names[i]);
    out.fields[i].offset = static_cast<std::uint32_t>(4 * i);
    out.fields[i].datatype = msg::PointFieldConstants::FLOAT32;
    out.fields[i].count = 1;
  }
  out.cloud = msg::PointCloud2{};
  out.cloud.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.cloud.header.frame_id, frame_id);
  out.cloud.height = 1;
  out.cloud.width = static_cast<std::uint32_t>(points.size());
  dds::borrow(out.cloud.fields, out.fields.data(), out.fields.size());
  out.cloud.is_bigendian = false;  // x86/ARM little endian, as the floats are copied
  out.cloud.point_step = 12;
  out.cloud.row_step = static_cast<std::uint32_t>(out.bytes.size());
  dds::borrow(out.cloud.data, out.bytes);
  out.cloud.is_dense = true;  // only real returns
}

}  // namespace amr::scan_fusion
