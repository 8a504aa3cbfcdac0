// simulator conversions: library data -> ROS messages (values, units, frames, layouts).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/runtime/time.hpp"
#include "conversions.hpp"

namespace {

namespace sim = amr::simulation;
namespace conv = amr::simulator;

constexpr std::int64_t kOffsetNs = 5'000'000'000;

double yawOf(const amr::msg::Quaternion& q) {
  return amr::geometry::yawFromQuaternion(Eigen::Quaterniond(q.w, q.x, q.y, q.z));
}

TEST(SimulatorConversions, LaserScanCopiesGeometryAndBorrowsRanges) {
  sim::LaserScanData scan;
  scan.frame_id = "lidar_front";
  scan.stamp_ns = 1'250'000'000;
  scan.angle_min_rad = -3.0F;
  scan.angle_max_rad = 3.0F;
  scan.angle_increment_rad = 0.5F;
  scan.time_increment_s = 0.001F;
  scan.scan_time_s = 0.14F;
  scan.range_min_m = 0.15F;
  scan.range_max_m = 12.0F;
  scan.ranges_m = {1.0F, INFINITY, -INFINITY, 2.5F};  // REP-117: +inf none, -inf too close
  scan.intensities = {10.0F, 0.0F, 0.0F, 5.0F};
  amr::msg::LaserScan out{};
  conv::toMsg(scan, kOffsetNs, out);
  EXPECT_EQ(amr::toNanoseconds(out.header.stamp), 6'250'000'000);
  EXPECT_EQ(amr::dds::view(out.header.frame_id), "lidar_front");
  EXPECT_FLOAT_EQ(out.angle_min, -3.0F);
  EXPECT_FLOAT_EQ(out.angle_increment, 0.5F);
  EXPECT_FLOAT_EQ(out.scan_time, 0.14F);
  EXPECT_FLOAT_EQ(out.range_max, 12.0F);
  ASSERT_EQ(out.ranges._length, 4U);
  EXPECT_EQ(out.ranges._buffer, scan.ranges_m.data());
  EXPECT_EQ(out.ranges._buffer[1], INFINITY);
  EXPECT_EQ(out.ranges._buffer[2], -INFINITY);
  EXPECT_EQ(out.intensities._length, 4U);
}

TEST(SimulatorConversions, DepthIsLittleEndianMillimetresWithPinholeCameraInfo) {
  sim::DepthImageData depth;
  depth.frame_id = "camera_front_depth_optical_frame";
  depth.stamp_ns = 10;
  depth.width = 3;
  depth.height = 2;
  depth.depth_mm = {0x1234, 0, 3000, 1, 65535, 256};
  depth.fx = 80.0;
  depth.fy = 81.0;
  depth.cx = 1.5;
  depth.cy = 1.0;
  conv::DepthMessages out;
  conv::toMsg(depth, kOffsetNs, out);
  const auto& img = out.image;
  EXPECT_EQ(img.width, 3U);
  EXPECT_EQ(img.height, 2U);
  EXPECT_EQ(img.step, 6U);
  EXPECT_EQ(img.is_bigendian, 0);
  EXPECT_EQ(amr::dds::view(img.encoding), "16UC1");
  ASSERT_EQ(img.data._length, 12U);
  EXPECT_EQ(img.data._buffer[0], 0x34);
  EXPECT_EQ(img.data._buffer[1], 0x12);
  EXPECT_EQ(img.data._buffer[4], 3000 & 0xFF);
  EXPECT_EQ(img.data._buffer[5], 3000 >> 8);
  EXPECT_EQ(img.data._buffer[10], 0x00);
  EXPECT_EQ(img.data._buffer[11], 0x01);
  EXPECT_EQ(amr::toNanoseconds(img.header.stamp), kOffsetNs + 10);
  const auto& info = out.info;
  EXPECT_EQ(amr::dds::view(info.header.frame_id), "camera_front_depth_optical_frame");
  EXPECT_EQ(amr::toNanoseconds(info.header.stamp), kOffsetNs + 10);
  EXPECT_EQ(info.width, 3U);
  EXPECT_EQ(amr::dds::view(info.distortion_model), "plumb_bob");
  EXPECT_EQ(info.d._length, 5U);
  EXPECT_DOUBLE_EQ(info.k[0], 80.0);
  EXPECT_DOUBLE_EQ(info.k[2], 1.5);
  EXPECT_DOUBLE_EQ(info.k[4], 81.0);
  EXPECT_DOUBLE_EQ(info.k[5], 1.0);
  EXPECT_DOUBLE_EQ(info.k[8], 1.0);
  EXPECT_DOUBLE_EQ(info.r[0] + info.r[4] + info.r[8], 3.0);
  EXPECT_DOUBLE_EQ(info.p[0], 80.0);
  EXPECT_DOUBLE_EQ(info.p[2], 1.5);
  EXPECT_DOUBLE_EQ(info.p[5], 81.0);
  EXPECT_DOUBLE_EQ(info.p[6], 1.0);
  EXPECT_DOUBLE_EQ(info.p[10], 1.0);
  EXPECT_DOUBLE_EQ(info.p[3], 0.0);
}

TEST(SimulatorConversions, ImuHasNoOrientationAndDiagonalCovariances) {
  sim::ImuData imu;
  imu.frame_id = "camera_front_imu_frame";
  imu.stamp_ns = 7;
  imu.angular_velocity_radps = {0.1, 0.2, 0.3};
  imu.linear_acceleration_mps2 = {0.0, 0.5, 9.8};
  imu.gyro_variance = 1e-5;
  imu.accel_variance = 4e-4;
  const amr::msg::Imu out = conv::toMsg(imu, 0);
  EXPECT_DOUBLE_EQ(out.orientation_covariance[0], -1.0);
  EXPECT_DOUBLE_EQ(out.angular_velocity.z, 0.3);
  EXPECT_DOUBLE_EQ(out.linear_acceleration.z, 9.8);
  for (int i = 0; i < 9; ++i) {
    const bool diagonal = i % 4 == 0;
    EXPECT_DOUBLE_EQ(out.angular_velocity_covariance[i], diagonal ? 1e-5 : 0.0) << i;
    EXPECT_DOUBLE_EQ(out.linear_acceleration_covariance[i], diagonal ? 4e-4 : 0.0) << i;
  }
  EXPECT_EQ(amr::dds::view(out.header.frame_id), "camera_front_imu_frame");
}

TEST(SimulatorConversions, OdometryPlacesThePlanarCovarianceInTheSixBySix) {
  sim::OdometryData odom;
  odom.stamp_ns = 20'000'000;
  odom.pose = {1.5, -0.5, 2.0};
  odom.twist = {0.3, 0.1, -0.2};
  odom.pose_covariance_xyyaw = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  odom.twist_covariance = {0.1, 0, 0, 0, 0.2, 0, 0, 0, 0.3};
  const std::string odom_frame = "odom";
  const std::string base = "base_footprint";
  const amr::msg::Odometry out = conv::toMsg(odom, kOffsetNs, odom_frame, base);
  EXPECT_EQ(amr::dds::view(out.header.frame_id), "odom");
  EXPECT_EQ(amr::dds::view(out.child_frame_id), "base_footprint");
  EXPECT_EQ(amr::toNanoseconds(out.header.stamp), kOffsetNs + 20'000'000);
  EXPECT_DOUBLE_EQ(out.pose.pose.position.x, 1.5);
  EXPECT_DOUBLE_EQ(out.pose.pose.position.y, -0.5);
  EXPECT_NEAR(yawOf(out.pose.pose.orientation), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(out.twist.twist.linear.y, 0.1);
  EXPECT_DOUBLE_EQ(out.twist.twist.angular.z, -0.2);
  const double* c = out.pose.covariance;
  EXPECT_DOUBLE_EQ(c[0], 1);                                      // x x
  EXPECT_DOUBLE_EQ(c[1], 2);                                      // x y
  EXPECT_DOUBLE_EQ(c[5], 3);                                      // x yaw
  EXPECT_DOUBLE_EQ(c[6], 4);                                      // y x
  EXPECT_DOUBLE_EQ(c[7], 5);                                      // y y
  EXPECT_DOUBLE_EQ(c[11], 6);                                     // y yaw
  EXPECT_DOUBLE_EQ(c[30], 7);                                     // yaw x
  EXPECT_DOUBLE_EQ(c[31], 8);                                     // yaw y
  EXPECT_DOUBLE_EQ(c[35], 9);                                     // yaw yaw
  EXPECT_DOUBLE_EQ(c[14], amr::tf_ros::kUnmeasuredAxisVariance);  // z
  EXPECT_DOUBLE_EQ(c[21], amr::tf_ros::kUnmeasuredAxisVariance);  // roll
  EXPECT_DOUBLE_EQ(c[28], amr::tf_ros::kUnmeasuredAxisVariance);  // pitch
  EXPECT_DOUBLE_EQ(c[2], 0.0);
  EXPECT_DOUBLE_EQ(out.twist.covariance[35], 0.3);

  const amr::tf::StampedTransform tf = conv::toOdomTransform(odom, kOffsetNs, odom_frame, base);
  EXPECT_EQ(tf.parent_frame, "odom");
  EXPECT_EQ(tf.child_frame, "base_footprint");
  EXPECT_EQ(tf.stamp.count(), kOffsetNs + 20'000'000);
  EXPECT_DOUBLE_EQ(tf.transform.translation.x(), 1.5);
  EXPECT_NEAR(amr::geometry::yawFromQuaternion(tf.transform.rotation), 2.0, 1e-12);
}

TEST(SimulatorConversions, GroundTruthIsInTheMapFrame) {
  sim::RobotTruth truth;
  truth.stamp_ns = 3;
  truth.pose = {10.0, 0.5, -1.0};
  truth.twist_body = {0.5, 0.0, 0.1};
  const std::string map = "map";
  const std::string base = "base_footprint";
  const amr::msg::Odometry out = conv::toGroundTruthMsg(truth, 0, map, base);
  EXPECT_EQ(amr::dds::view(out.header.frame_id), "map");
  EXPECT_DOUBLE_EQ(out.pose.pose.position.x, 10.0);
  EXPECT_NEAR(yawOf(out.pose.pose.orientation), -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(out.twist.twist.linear.x, 0.5);
  EXPECT_EQ(amr::toNanoseconds(out.header.stamp), 3);
}

TEST(SimulatorConversions, JointStatesNameTheFourWheels) {
  sim::OdometryData odom;
  odom.stamp_ns = 100;
  odom.wheel_position_rad = {1.0, 2.0, 3.0, 4.0};
  odom.wheel_velocity_radps = {-1.0, -2.0, -3.0, -4.0};
  const std::array<std::string, 4> names = {"fl", "fr", "rl", "rr"};
  conv::JointStateMessage out;
  conv::toMsg(odom, 0, names, out);
  ASSERT_EQ(out.msg.name._length, 4U);
  ASSERT_EQ(out.msg.position._length, 4U);
  ASSERT_EQ(out.msg.velocity._length, 4U);
  EXPECT_EQ(out.msg.effort._length, 0U);
  EXPECT_EQ(amr::dds::view(out.msg.name._buffer[2]), "rl");
  EXPECT_DOUBLE_EQ(out.msg.position._buffer[3], 4.0);
  EXPECT_DOUBLE_EQ(out.msg.velocity._buffer[1], -2.0);
  EXPECT_EQ(amr::toNanoseconds(out.msg.header.stamp), 100);
}

TEST(SimulatorConversions, ObstaclesReportTheirShapeCentreAndExtents) {
  std::vector<sim::ObstacleTruth> obstacles(3);
  obstacles[0].name = "box";
  obstacles[0].shape.kind = sim::ShapeKind::kBox;
  obstacles[0].shape.size_x_m = 0.6;
  obstacles[0].shape.size_y_m = 0.4;
  obstacles[0].shape.height_m = 0.5;
  obstacles[0].pose = {2.0, 1.0, 0.3};
  obstacles[0].velocity_mps = {-0.4, 0.0};
  obstacles[1].name = "cyl";
  obstacles[1].shape.kind = sim::ShapeKind::kCylinder;
  obstacles[1].shape.radius_m = 0.25;
  obstacles[1].shape.height_m = 1.7;
  obstacles[2].name = "ball";
  obstacles[2].shape.kind = sim::ShapeKind::kSphere;
  obstacles[2].shape.radius_m = 0.2;
  obstacles[2].shape.z_min_m = 0.1;
  const std::string map = "map";
  conv::ObstacleArrayMessage out;
  conv::toMsg(obstacles, 42, map, out);
  ASSERT_EQ(out.msg.obstacles._length, 3U);
  EXPECT_EQ(amr::dds::view(out.msg.header.frame_id), "map");
  EXPECT_EQ(amr::toNanoseconds(out.msg.header.stamp), 42);
  const auto& box = out.msg.obstacles._buffer[0];
  EXPECT_EQ(amr::dds::view(box.name), "box");
  EXPECT_EQ(box.shape, amr::msg::SimObstacleConstants::BOX);
  EXPECT_DOUBLE_EQ(box.pose.position.z, 0.25);
  EXPECT_NEAR(yawOf(box.pose.orientation), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(box.size.x, 0.6);
  EXPECT_DOUBLE_EQ(box.size.y, 0.4);
  EXPECT_DOUBLE_EQ(box.size.z, 0.5);
  EXPECT_DOUBLE_EQ(box.velocity.x, -0.4);
  const auto& cyl = out.msg.obstacles._buffer[1];
  EXPECT_EQ(cyl.shape, amr::msg::SimObstacleConstants::CYLINDER);
  EXPECT_DOUBLE_EQ(cyl.size.x, 0.5);
  EXPECT_DOUBLE_EQ(cyl.size.z, 1.7);
  EXPECT_DOUBLE_EQ(cyl.pose.position.z, 0.85);
  const auto& ball = out.msg.obstacles._buffer[2];
  EXPECT_EQ(ball.shape, amr::msg::SimObstacleConstants::SPHERE);
  EXPECT_DOUBLE_EQ(ball.size.z, 0.4);
  EXPECT_DOUBLE_EQ(ball.pose.position.z, 0.3);  // centre = z_min + r
}

TEST(SimulatorConversions, EventsKeepKindDetailAndPose) {
  const std::string map = "map";
  sim::SimEvent e;
  e.stamp_ns = 1'000;
  e.detail = "wall";
  e.robot_pose = {27.5, 0.1, 0.0};
  for (const auto& [kind, constant] : std::vector<std::pair<sim::EventKind, std::uint8_t>>{
           {sim::EventKind::kCollision, amr::msg::SimEventConstants::COLLISION},
           {sim::EventKind::kGoalReached, amr::msg::SimEventConstants::GOAL_REACHED},
           {sim::EventKind::kCommandTimeout, amr::msg::SimEventConstants::COMMAND_TIMEOUT}}) {
    e.kind = kind;
    const amr::msg::SimEvent out = conv::toMsg(e, kOffsetNs, map);
    EXPECT_EQ(out.kind, constant);
    EXPECT_EQ(amr::dds::view(out.detail), "wall");
    EXPECT_DOUBLE_EQ(out.robot_pose.position.x, 27.5);
    EXPECT_EQ(amr::toNanoseconds(out.header.stamp), kOffsetNs + 1'000);
  }
}

TEST(SimulatorConversions, ClockIsTheSimTime) {
  const amr::msg::Clock c = conv::toClockMsg(3'500'000'001);
  EXPECT_EQ(c.clock.sec, 3);
  EXPECT_EQ(c.clock.nanosec, 500'000'001U);
}

}  // namespace
