// amr_odom_fusion: every message <-> library conversion. Incoming messages become plain inputs
// (stamps in ns, frames as views into the sample); the outgoing Odometry borrows its frame ids
// from OdometryStorage, which must outlive the publish call.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "amr/dds/sequence.hpp"
#include "amr/fusion/odometry_ekf.hpp"
#include "amr/geometry/conversions.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::odom_fusion {

// /odom: the body twist and its reported (vx, vy, wz) covariance. The pose is not used: the
// filter integrates the twist itself.
struct WheelInput {
  std::int64_t stamp_ns = 0;
  std::string_view frame_id;
  std::string_view child_frame_id;
  geometry::Twist2 twist;
  // Rows/columns x, y, yaw of the 6x6; empty when any entry is non-finite or a variance is
  // negative (the filter then uses its own floors).
  std::optional<Eigen::Matrix3d> twist_covariance;
};

// The (x, y, yaw) block of a ROS row-major 6x6 covariance, or nullopt when it is unusable.
inline std::optional<Eigen::Matrix3d> planarCovarianceFromMsg(const double (&c)[36]) {
  static constexpr std::array<int, 3> kAxes{0, 1, 5};
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      const double v =
          c[kAxes[static_cast<std::size_t>(r)] * 6 + kAxes[static_cast<std::size_t>(k)]];
      if (!std::isfinite(v)) return std::nullopt;
      out(r, k) = v;
    }
    if (out(r, r) < 0.0) return std::nullopt;
  }
  return out;
}

inline WheelInput fromMsg(const msg::Odometry& m) {
  WheelInput in;
  in.stamp_ns = toNanoseconds(m.header.stamp);
  in.frame_id = dds::view(m.header.frame_id);
  in.child_frame_id = dds::view(m.child_frame_id);
  in.twist = {m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z};
  in.twist_covariance = planarCovarianceFromMsg(m.twist.covariance);
  return in;
}

// /imu: angular velocity and specific force in the IMU frame (orientation is not used).
struct ImuInput {
  std::int64_t stamp_ns = 0;
  std::string_view frame_id;
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
  // Mean of the angular-velocity variances (rad^2/s^2); 0 when unknown (REP 145: -1 in [0]) or
  // unusable, so only the filter's floor applies.
  double gyro_variance = 0.0;
};

inline double gyroVarianceFromMsg(const double (&c)[9]) {
  if (c[0] == -1.0) return 0.0;
  const double mean = (c[0] + c[4] + c[8]) / 3.0;
  return std::isfinite(mean) && mean > 0.0 ? mean : 0.0;
}

inline ImuInput fromMsg(const msg::Imu& m) {
  ImuInput in;
  in.stamp_ns = toNanoseconds(m.header.stamp);
  in.frame_id = dds::view(m.header.frame_id);
  in.gyro_radps = {m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z};
  in.accel_mps2 = {m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z};
  in.gyro_variance = gyroVarianceFromMsg(m.angular_velocity_covariance);
  return in;
}

struct OdometryStorage {
  std::string frame_id;
  std::string child_frame_id;
};

// The filter's state and its own covariance (pose: x, y, yaw; twist: vx, vy, wz in the body).
inline msg::Odometry toOdometryMsg(const fusion::OdometryEkf& ekf, const OdometryStorage& storage) {
  msg::Odometry out{};
  out.header.stamp = toTimeMsg(ekf.timeNs());
  dds::borrow(out.header.frame_id, storage.frame_id);
  dds::borrow(out.child_frame_id, storage.child_frame_id);
  const geometry::Pose2 pose = ekf.pose();
  out.pose.pose.position.x = pose.x;
  out.pose.pose.position.y = pose.y;
  out.pose.pose.orientation = tf_ros::yawToQuaternionMsg(pose.yaw);
  tf_ros::planarCovarianceToMsg(ekf.poseCovariance(), out.pose.covariance);
  const geometry::Twist2 twist = ekf.twist();
  out.twist.twist.linear.x = twist.vx;
  out.twist.twist.linear.y = twist.vy;
  out.twist.twist.angular.z = twist.wz;
  tf_ros::planarCovarianceToMsg(ekf.twistCovariance(), out.twist.covariance);
  return out;
}

inline tf::StampedTransform toOdomTransform(const fusion::OdometryEkf& ekf,
                                            const OdometryStorage& storage) {
  tf::StampedTransform t;
  t.parent_frame = storage.frame_id;
  t.child_frame = storage.child_frame_id;
  t.stamp = tf::TimePoint{ekf.timeNs()};
  t.transform = geometry::toTransform3(ekf.pose());
  return t;
}

}  // namespace amr::odom_fusion
