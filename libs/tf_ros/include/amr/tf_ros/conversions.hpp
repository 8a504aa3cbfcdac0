// Transform, twist and odometry conversions between the library types (geometry, tf) and the
// ROS messages, in one place. Stamps: amr/runtime/time.hpp.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/laser_scan.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/geometry/se3.hpp"
#include "amr/msg/types.hpp"
#include "amr/tf/time.hpp"
#include "amr/tf/transform_buffer.hpp"

namespace amr::tf_ros {

// geometry_msgs/Transform <-> Transform3. The rotation is copied as is (not normalised), so
// a bad message stays detectable: the buffer rejects non-finite or non-unit rotations.
geometry::Transform3 fromMsg(const msg::Transform& transform);
msg::Transform toMsg(const geometry::Transform3& transform);

// A /cmd_vel twist as a planar body command (vx, vy, wz), as the base and the simulator read it:
// z, roll and pitch rates are ignored. NaN or inf in vx, vy or wz rejects the command: `twist`
// is empty and `rejection` names the first bad component ("linear.x is NaN").
struct PlanarCommand {
  std::optional<geometry::Twist2> twist;
  std::string rejection;
};
PlanarCommand fromMsg(const msg::Twist& twist);

// Planar robots (odometry from the base or the simulator): a heading as a quaternion about +z.
msg::Quaternion yawToQuaternionMsg(double yaw_rad);
// The heading of a quaternion message of any norm; NaN for a zero or non-finite one.
double yawFromQuaternionMsg(const msg::Quaternion& q);

// Variance given to z, roll and pitch in a planar 6x6 covariance: wheel odometry does not
// measure them, so consumers (EKF in 2D mode) must not trust them.
inline constexpr double kUnmeasuredAxisVariance = 1e6;

// (x, y, yaw) 3x3 covariance into ROS's row-major 6x6 (x, y, z, roll, pitch, yaw); z, roll and
// pitch get kUnmeasuredAxisVariance on the diagonal, their cross terms 0.
void planarCovarianceToMsg(const Eigen::Matrix3d& xyyaw, double (&out)[36]);

// sensor_msgs/LaserScan into the library scan (ranges copied; intensities left empty: nothing
// downstream reads them).
void fromMsg(const msg::LaserScan& m, geometry::LaserScanData& out);

// header.frame_id is the parent, child_frame_id the child. Null strings become "".
tf::StampedTransform fromMsg(const msg::TransformStamped& transform);

// Fills `out`; its frame ids BORROW the strings of `in`, which must outlive any use of `out`.
void toMsg(const tf::StampedTransform& in, msg::TransformStamped& out);

// Owns a set of transforms and the TFMessage that points into them, for publishing.
class TfMessageStorage {
 public:
  void clear();
  void reserve(std::size_t n) { transforms_.reserve(n); }
  void add(tf::StampedTransform transform) { transforms_.push_back(std::move(transform)); }
  std::size_t size() const { return transforms_.size(); }
  bool empty() const { return transforms_.empty(); }
  const std::vector<tf::StampedTransform>& transforms() const { return transforms_; }
  std::vector<tf::StampedTransform>& transforms() { return transforms_; }

  // The message over all transforms; valid until the storage is next changed.
  const msg::TFMessage& message();

 private:
  std::vector<tf::StampedTransform> transforms_;
  std::vector<msg::TransformStamped> items_;
  msg::TFMessage message_{};
};

}  // namespace amr::tf_ros
