// The DDS type names must be ROS 2's, so a ROS 2 machine on the same domain can read our topics.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <string>

#include "amr/msg/reflection.hpp"
#include "amr/msg/types.hpp"

namespace {

template <class T>
std::string ddsName() {
  return amr::dds::TypeSupport<T>::descriptor()->m_typename;
}

TEST(TypeNames, MatchRos2Names) {
  EXPECT_EQ(ddsName<amr::msg::LaserScan>(), "sensor_msgs::msg::dds_::LaserScan_");
  EXPECT_EQ(ddsName<amr::msg::Twist>(), "geometry_msgs::msg::dds_::Twist_");
  EXPECT_EQ(ddsName<amr::msg::Odometry>(), "nav_msgs::msg::dds_::Odometry_");
  EXPECT_EQ(ddsName<amr::msg::OccupancyGrid>(), "nav_msgs::msg::dds_::OccupancyGrid_");
  EXPECT_EQ(ddsName<amr::msg::TFMessage>(), "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(ddsName<amr::msg::DiagnosticArray>(), "diagnostic_msgs::msg::dds_::DiagnosticArray_");
  EXPECT_EQ(ddsName<amr::msg::Time>(), "builtin_interfaces::msg::dds_::Time_");
  EXPECT_EQ(ddsName<amr::msg::Header>(), "std_msgs::msg::dds_::Header_");
  EXPECT_EQ(ddsName<amr::msg::Imu>(), "sensor_msgs::msg::dds_::Imu_");
  EXPECT_EQ(ddsName<amr::msg::Clock>(), "rosgraph_msgs::msg::dds_::Clock_");
  EXPECT_EQ(ddsName<amr::msg::BaseState>(), "amr_msgs::msg::dds_::BaseState_");
  EXPECT_EQ(amr::dds::TypeSupport<amr::msg::LaserScan>::kRosName, "sensor_msgs/msg/LaserScan");
}

TEST(TypeNames, RegistryIsConsistentWithDescriptors) {
  const auto types = amr::msg::allTypes();
  EXPECT_GE(types.size(), 40u);
  for (const auto& t : types) {
    const auto* desc = reinterpret_cast<const dds_topic_descriptor_t*>(t.descriptor);
    EXPECT_EQ(t.dds_name, desc->m_typename);
    EXPECT_EQ(t.size, desc->m_size) << t.ros_name;
    // pkg/msg/Name <-> pkg::msg::dds_::Name_
    const std::string ros(t.ros_name);
    const std::string pkg = ros.substr(0, ros.find('/'));
    const std::string name = ros.substr(ros.rfind('/') + 1);
    EXPECT_EQ(t.dds_name, pkg + "::msg::dds_::" + name + "_");
    EXPECT_EQ(amr::msg::findType(t.ros_name), &t);
    EXPECT_EQ(amr::msg::findType(t.dds_name), &t);
    EXPECT_EQ(amr::msg::findType(pkg + "/" + name), &t);
  }
  EXPECT_EQ(amr::msg::findType("sensor_msgs/msg/NoSuchType"), nullptr);
}

TEST(TypeNames, FieldLayoutMirrorsRos2) {
  // Spot checks of field order and types against the ROS 2 definitions.
  amr::msg::Imu imu{};
  EXPECT_EQ(sizeof(imu.orientation_covariance) / sizeof(double), 9u);
  amr::msg::PoseWithCovariance pwc{};
  EXPECT_EQ(sizeof(pwc.covariance) / sizeof(double), 36u);
  amr::msg::CameraInfo ci{};
  EXPECT_EQ(sizeof(ci.p) / sizeof(double), 12u);
  EXPECT_EQ(amr::msg::DiagnosticStatusConstants::ERROR, 2);
  EXPECT_EQ(amr::msg::NavigationStatusConstants::SUCCEEDED, 5);
  EXPECT_EQ(amr::msg::NavigationStatusConstants::REJECTED, 8);
  static_assert(std::is_same_v<decltype(amr::msg::OccupancyGrid{}.data._buffer), int8_t*>);
  static_assert(std::is_same_v<decltype(amr::msg::Image{}.data._buffer), uint8_t*>);
  static_assert(std::is_same_v<decltype(amr::msg::LaserScan{}.ranges._buffer), float*>);
}

}  // namespace
