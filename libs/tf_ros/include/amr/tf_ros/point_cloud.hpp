// sensor_msgs/PointCloud2 -> points, for every node that reads /scan_points (mapping, costmap):
// one parser, so a malformed cloud is refused the same way everywhere.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/msg/types.hpp"

namespace amr::tf_ros {

enum class CloudStatus {
  kOk,
  kNoXyz,      // no float32 x, y, z fields inside the point
  kBigEndian,  // the floats are not in this host's (little-endian) order
  kBadSize,    // point_step 0, row_step < width * point_step, or fewer bytes than height rows
};

std::string_view toString(CloudStatus status);

/// The returns of a cloud in its own frame (the DDS sample is a loan, so they are copied).
struct Cloud {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  std::vector<Eigen::Vector3f> points;  // finite only
  std::uint64_t non_finite = 0;         // points left out: a NaN or inf coordinate
};

/// x, y, z float32 (any offsets, any point_step, any row_step) of every point; non-finite
/// points are left out and counted in out.non_finite. A refused cloud leaves out.points empty.
CloudStatus fromMsg(const msg::PointCloud2& m, Cloud& out);

}  // namespace amr::tf_ros
