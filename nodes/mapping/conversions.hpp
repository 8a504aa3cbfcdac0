// mapping: messages <-> library types (geometry, maps), in one place. Outgoing messages BORROW
// the buffers of the data they are made from (amr::dds::borrow), so that data must outlive the
// publish call.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/geometry/conversions.hpp"
#include "amr/geometry/laser_scan.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/geometry/se3.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"
#include "amr/tf_ros/point_cloud.hpp"

namespace amr::mapping {

using tf_ros::fromMsg;  // LaserScan (tf_ros/conversions.hpp), PointCloud2 (tf_ros/point_cloud.hpp)

// Pose2 <-> Transform3 and quaternion yaw: libs/geometry (conversions.hpp, angles.hpp).
using geometry::toPose2;
using geometry::toTransform3;

/// The returns of `scan` (finite, within its range limits) as points in the frame `base_T_scan`
/// maps into: a scan of a sensor frame used in base_footprint.
inline void scanPoints(const geometry::LaserScanData& scan, const geometry::Transform3& base_T_scan,
                       std::vector<Eigen::Vector2d>& out) {
  out.clear();
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r) || r < scan.range_min_m || r > scan.range_max_m) continue;
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const Eigen::Vector3d p = base_T_scan.apply({r * std::cos(a), r * std::sin(a), 0.0});
    out.emplace_back(p.x(), p.y());
  }
}

// /scan_points: the one PointCloud2 parser (amr/tf_ros/point_cloud.hpp).
using tf_ros::Cloud;
using tf_ros::CloudStatus;
using tf_ros::toString;

/// x and y of the points whose z is within [min_z_m, max_z_m] (the lidars' plane); returns how
/// many were outside.
inline std::uint64_t pointsInBand(const std::vector<Eigen::Vector3f>& points, double min_z_m,
                                  double max_z_m, std::vector<Eigen::Vector2d>& out) {
  out.clear();
  std::uint64_t outside = 0;
  for (const Eigen::Vector3f& p : points) {
    const double z = p.z();
    if (z < min_z_m || z > max_z_m) {
      ++outside;
      continue;
    }
    out.emplace_back(p.x(), p.y());
  }
  return outside;
}

/// A pose with covariance as received (RViz's /initialpose), checked.
struct PoseInput {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  geometry::Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // x, y, yaw
  std::string problem;                                   // empty: usable
};

inline PoseInput fromMsg(const msg::PoseWithCovarianceStamped& m) {
  PoseInput in;
  in.frame_id = std::string(dds::view(m.header.frame_id));
  in.stamp_ns = toNanoseconds(m.header.stamp);
  const auto& p = m.pose.pose.position;
  const auto& q = m.pose.pose.orientation;
  const double values[] = {p.x, p.y, q.x, q.y, q.z, q.w};
  const char* names[] = {"position.x",    "position.y",    "orientation.x",
                         "orientation.y", "orientation.z", "orientation.w"};
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(values[i])) {
      in.problem =
          std::string("pose.") + names[i] + (std::isnan(values[i]) ? " is NaN" : " is inf");
      return in;
    }
  }
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (norm < 1e-6) {
    in.problem = "pose.orientation is a zero quaternion";
    return in;
  }
  in.pose = {p.x, p.y, geometry::yawFromQuaternion(Eigen::Quaterniond(q.w, q.x, q.y, q.z))};
  constexpr int kAxis[] = {0, 1, 5};  // x, y, rotation about z in ROS's 6x6
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double v = m.pose.covariance[kAxis[r] * 6 + kAxis[c]];
      if (!std::isfinite(v)) {
        in.problem = "pose.covariance is not finite";
        return in;
      }
      in.covariance(r, c) = v;
    }
  }
  return in;
}

/// The (x, y, yaw) covariance of an Odometry pose (ROS's row-major 6x6).
inline Eigen::Matrix3d planarCovariance(const msg::Odometry& m) {
  constexpr int kAxis[] = {0, 1, 5};
  Eigen::Matrix3d c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      c(r, k) = m.pose.covariance[kAxis[r] * 6 + kAxis[k]];
  return c;
}

/// geometry_msgs/PoseWithCovarianceStamped (/amcl_pose) borrowing `frame_id`.
inline void toMsg(const geometry::Pose2& pose, const Eigen::Matrix3d& covariance,
                  std::int64_t stamp_ns, const std::string& frame_id,
                  msg::PoseWithCovarianceStamped& out) {
  out = msg::PoseWithCovarianceStamped{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  out.pose.pose.position.x = pose.x;
  out.pose.pose.position.y = pose.y;
  out.pose.pose.orientation = tf_ros::yawToQuaternionMsg(pose.yaw);
  tf_ros::planarCovarianceToMsg(covariance, out.pose.covariance);
}

/// nav_msgs/OccupancyGrid borrowing the cells of `grid` and `frame_id`.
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

}  // namespace amr::mapping
