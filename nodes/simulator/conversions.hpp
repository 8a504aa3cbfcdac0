// simulator: message <-> simulation library types, in one place. Outgoing messages BORROW the
// strings and buffers of the data they are made from (amr::dds::borrow), so that data must
// outlive the publish call; the *Message structs below own whatever a message needs beyond it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/geometry/se3.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/time.hpp"
#include "amr/simulation/world.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::simulator {

// The simulation library stores 3x3 covariances row-major in std::array<double, 9>.
using RowMajor3 = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;

// /cmd_vel: tf_ros::fromMsg(const msg::Twist&), shared with the base (NaN/inf rejected).

inline msg::Pose toPoseMsg(const geometry::Pose2& pose, double z_m = 0.0) {
  msg::Pose out{};
  out.position.x = pose.x;
  out.position.y = pose.y;
  out.position.z = z_m;
  out.orientation = tf_ros::yawToQuaternionMsg(pose.yaw);
  return out;
}

inline msg::Twist toTwistMsg(const geometry::Twist2& twist) {
  msg::Twist out{};
  out.linear.x = twist.vx;
  out.linear.y = twist.vy;
  out.angular.z = twist.wz;
  return out;
}

inline msg::Header toHeader(std::int64_t stamp_ns, const std::string& frame_id) {
  msg::Header h{};
  h.stamp = toTimeMsg(stamp_ns);
  dds::borrow(h.frame_id, frame_id);
  return h;
}

/// sensor_msgs/LaserScan borrowing the ranges, intensities and frame id of `scan`.
inline void toMsg(simulation::LaserScanData& scan, std::int64_t stamp_offset_ns,
                  msg::LaserScan& out) {
  out = msg::LaserScan{};
  out.header = toHeader(scan.stamp_ns + stamp_offset_ns, scan.frame_id);
  out.angle_min = scan.angle_min_rad;
  out.angle_max = scan.angle_max_rad;
  out.angle_increment = scan.angle_increment_rad;
  out.time_increment = scan.time_increment_s;
  out.scan_time = scan.scan_time_s;
  out.range_min = scan.range_min_m;
  out.range_max = scan.range_max_m;
  dds::borrow(out.ranges, scan.ranges_m);
  dds::borrow(out.intensities, scan.intensities);
}

/// A depth image as sensor_msgs/Image (16UC1, little endian, mm) and its CameraInfo.
struct DepthMessages {
  std::vector<std::uint8_t> bytes;
  std::array<double, 5> distortion{};  // plumb_bob, all zero
  msg::Image image{};
  msg::CameraInfo info{};
};

inline const std::string kDepthEncoding = "16UC1";
inline const std::string kDistortionModel = "plumb_bob";

/// Fills `out` from `depth`; frame ids borrow `depth.frame_id`.
inline void toMsg(const simulation::DepthImageData& depth, std::int64_t stamp_offset_ns,
                  DepthMessages& out) {
  const auto width = static_cast<std::uint32_t>(depth.width);
  const auto height = static_cast<std::uint32_t>(depth.height);
  out.bytes.resize(depth.depth_mm.size() * 2);
  for (std::size_t i = 0; i < depth.depth_mm.size(); ++i) {
    out.bytes[2 * i] = static_cast<std::uint8_t>(depth.depth_mm[i] & 0xFFU);
    out.bytes[2 * i + 1] = static_cast<std::uint8_t>(depth.depth_mm[i] >> 8U);
  }
  const msg::Header header = toHeader(depth.stamp_ns + stamp_offset_ns, depth.frame_id);
  out.image = msg::Image{};
  out.image.header = header;
  out.image.height = height;
  out.image.width = width;
  dds::borrow(out.image.encoding, kDepthEncoding);
  out.image.is_bigendian = 0;
  out.image.step = width * 2;
  dds::borrow(out.image.data, out.bytes);

  out.info = msg::CameraInfo{};
  out.info.header = header;
  out.info.height = height;
  out.info.width = width;
  dds::borrow(out.info.distortion_model, kDistortionModel);
  dds::borrow(out.info.d, out.distortion.data(), out.distortion.size());
  const std::array<double, 9> k{depth.fx, 0.0, depth.cx, 0.0, depth.fy, depth.cy, 0.0, 0.0, 1.0};
  const std::array<double, 9> r{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  const std::array<double, 12> p{depth.fx, 0.0, depth.cx, 0.0, 0.0, depth.fy,
                                 depth.cy, 0.0, 0.0,      0.0, 1.0, 0.0};
  for (std::size_t i = 0; i < k.size(); ++i) {
    out.info.k[i] = k[i];
    out.info.r[i] = r[i];
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    out.info.p[i] = p[i];
}

/// sensor_msgs/Imu without orientation (orientation_covariance[0] = -1, REP 145).
inline msg::Imu toMsg(const simulation::ImuData& imu, std::int64_t stamp_offset_ns) {
  msg::Imu out{};
  out.header = toHeader(imu.stamp_ns + stamp_offset_ns, imu.frame_id);
  out.orientation.w = 1.0;
  out.orientation_covariance[0] = -1.0;
  out.angular_velocity.x = imu.angular_velocity_radps.x();
  out.angular_velocity.y = imu.angular_velocity_radps.y();
  out.angular_velocity.z = imu.angular_velocity_radps.z();
  out.linear_acceleration.x = imu.linear_acceleration_mps2.x();
  out.linear_acceleration.y = imu.linear_acceleration_mps2.y();
  out.linear_acceleration.z = imu.linear_acceleration_mps2.z();
  for (std::size_t i = 0; i < 3; ++i) {
    out.angular_velocity_covariance[4 * i] = imu.gyro_variance;
    out.linear_acceleration_covariance[4 * i] = imu.accel_variance;
  }
  return out;
}

/// /odom from the simulated encoders; frame ids borrow the given strings.
inline msg::Odometry toMsg(const simulation::OdometryData& odom, std::int64_t stamp_offset_ns,
                           const std::string& odom_frame, const std::string& base_frame) {
  msg::Odometry out{};
  out.header = toHeader(odom.stamp_ns + stamp_offset_ns, odom_frame);
  dds::borrow(out.child_frame_id, base_frame);
  out.pose.pose = toPoseMsg(odom.pose);
  tf_ros::planarCovarianceToMsg(RowMajor3(odom.pose_covariance_xyyaw.data()), out.pose.covariance);
  out.twist.twist = toTwistMsg(odom.twist);
  tf_ros::planarCovarianceToMsg(RowMajor3(odom.twist_covariance.data()), out.twist.covariance);
  return out;
}

/// /sim/ground_truth: the true base_footprint pose in the map frame, body-frame twist, zero
/// covariance.
inline msg::Odometry toGroundTruthMsg(const simulation::RobotTruth& truth,
                                      std::int64_t stamp_offset_ns, const std::string& map_frame,
                                      const std::string& base_frame) {
  msg::Odometry out{};
  out.header = toHeader(truth.stamp_ns + stamp_offset_ns, map_frame);
  dds::borrow(out.child_frame_id, base_frame);
  out.pose.pose = toPoseMsg(truth.pose);
  out.twist.twist = toTwistMsg(truth.twist_body);
  return out;
}

/// odom -> base_footprint from the encoder odometry.
inline tf::StampedTransform toOdomTransform(const simulation::OdometryData& odom,
                                            std::int64_t stamp_offset_ns,
                                            const std::string& odom_frame,
                                            const std::string& base_frame) {
  tf::StampedTransform out;
  out.parent_frame = odom_frame;
  out.child_frame = base_frame;
  out.stamp = tf::TimePoint{odom.stamp_ns + stamp_offset_ns};
  out.transform.translation = Eigen::Vector3d(odom.pose.x, odom.pose.y, 0.0);
  out.transform.rotation = geometry::quaternionFromYaw(odom.pose.yaw);
  return out;
}

/// /joint_states of the four wheels (encoder positions and speeds).
struct JointStateMessage {
  std::array<char*, 4> names{};
  std::array<double, 4> position{};
  std::array<double, 4> velocity{};
  msg::JointState msg{};
};

/// `joint_names` (FL, FR, RL, RR) must outlive the message.
inline void toMsg(const simulation::OdometryData& odom, std::int64_t stamp_offset_ns,
                  const std::array<std::string, 4>& joint_names, JointStateMessage& out) {
  for (std::size_t i = 0; i < 4; ++i) {
    out.names[i] = const_cast<char*>(joint_names[i].c_str());
    out.position[i] = odom.wheel_position_rad[i];
    out.velocity[i] = odom.wheel_velocity_radps[i];
  }
  out.msg = msg::JointState{};
  out.msg.header.stamp = toTimeMsg(odom.stamp_ns + stamp_offset_ns);
  dds::borrow(out.msg.name, out.names.data(), out.names.size());
  dds::borrow(out.msg.position, out.position.data(), out.position.size());
  dds::borrow(out.msg.velocity, out.velocity.data(), out.velocity.size());
}

inline std::uint8_t toShapeConstant(simulation::ShapeKind kind) {
  switch (kind) {
    case simulation::ShapeKind::kBox:
      return msg::SimObstacleConstants::BOX;
    case simulation::ShapeKind::kCylinder:
      return msg::SimObstacleConstants::CYLINDER;
    case simulation::ShapeKind::kSphere:
      return msg::SimObstacleConstants::SPHERE;
  }
  return msg::SimObstacleConstants::BOX;
}

/// One obstacle: pose of the centre of the 3D shape, full extents as size.
inline msg::SimObstacle toMsg(const simulation::ObstacleTruth& obstacle) {
  const simulation::ShapeSpec& s = obstacle.shape;
  msg::SimObstacle out{};
  dds::borrow(out.name, obstacle.name);
  out.shape = toShapeConstant(s.kind);
  const double height = s.zMax() - s.z_min_m;
  out.pose = toPoseMsg(obstacle.pose, s.z_min_m + 0.5 * height);
  out.velocity.x = obstacle.velocity_mps.x();
  out.velocity.y = obstacle.velocity_mps.y();
  out.size.x = s.kind == simulation::ShapeKind::kBox ? s.size_x_m : 2.0 * s.radius_m;
  out.size.y = s.kind == simulation::ShapeKind::kBox ? s.size_y_m : 2.0 * s.radius_m;
  out.size.z = height;
  return out;
}

struct ObstacleArrayMessage {
  std::vector<msg::SimObstacle> items;
  msg::SimObstacleArray msg{};
};

/// `obstacles` (names) and `map_frame` must outlive the message.
inline void toMsg(const std::vector<simulation::ObstacleTruth>& obstacles, std::int64_t stamp_ns,
                  const std::string& map_frame, ObstacleArrayMessage& out) {
  out.items.clear();
  for (const auto& o : obstacles)
    out.items.push_back(toMsg(o));
  out.msg = msg::SimObstacleArray{};
  out.msg.header = toHeader(stamp_ns, map_frame);
  dds::borrow(out.msg.obstacles, out.items);
}

inline std::uint8_t toEventConstant(simulation::EventKind kind) {
  switch (kind) {
    case simulation::EventKind::kCollision:
      return msg::SimEventConstants::COLLISION;
    case simulation::EventKind::kGoalReached:
      return msg::SimEventConstants::GOAL_REACHED;
    case simulation::EventKind::kCommandTimeout:
      return msg::SimEventConstants::COMMAND_TIMEOUT;
  }
  return msg::SimEventConstants::COLLISION;
}

/// `event.detail` and `map_frame` must outlive the message.
inline msg::SimEvent toMsg(const simulation::SimEvent& event, std::int64_t stamp_offset_ns,
                           const std::string& map_frame) {
  msg::SimEvent out{};
  out.header = toHeader(event.stamp_ns + stamp_offset_ns, map_frame);
  out.kind = toEventConstant(event.kind);
  dds::borrow(out.detail, event.detail);
  out.robot_pose = toPoseMsg(event.robot_pose);
  return out;
}

inline msg::Clock toClockMsg(std::int64_t sim_time_ns) {
  msg::Clock out{};
  out.clock = toTimeMsg(sim_time_ns);
  return out;
}

}  // namespace amr::simulator
