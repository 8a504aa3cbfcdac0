// Message <-> library conversions of amr_tf_ros and the robot_state_publisher's joint states.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "amr/tf_ros/conversions.hpp"
#include "conversions.hpp"

namespace {

namespace tf_ros = amr::tf_ros;
using amr::geometry::Transform3;
using amr::tf::StampedTransform;
using amr::tf::TimePoint;

Transform3 sample() {
  Transform3 t;
  t.translation = {0.336, -0.235, 0.12};
  t.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 3).normalized()));
  return t;
}

// Stamps: amr/runtime/time.hpp, tested in tests/middleware/test_time.cpp.

TEST(TfRosConversions, CmdVelKeepsThePlanarTwist) {
  amr::msg::Twist t{};
  t.linear.x = 0.15;
  t.linear.y = -0.2;
  t.angular.z = 0.3;
  t.linear.z = 5.0;                                        // ignored: planar robot
  t.angular.x = std::numeric_limits<double>::quiet_NaN();  // ignored too, even when not finite
  const tf_ros::PlanarCommand c = tf_ros::fromMsg(t);
  ASSERT_TRUE(c.twist.has_value()) << c.rejection;
  EXPECT_EQ(c.twist->vx, 0.15);
  EXPECT_EQ(c.twist->vy, -0.2);
  EXPECT_EQ(c.twist->wz, 0.3);
  EXPECT_EQ(c.rejection, "");
}

TEST(TfRosConversions, CmdVelWithNaNOrInfIsRejectedWithTheComponentNamed) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  struct Case {
    double vx, vy, wz;
    const char* rejection;
  };
  for (const Case& k :
       {Case{kNaN, 0.0, 0.0, "linear.x is NaN"}, Case{0.1, kInf, 0.0, "linear.y is +inf"},
        Case{0.1, 0.0, -kInf, "angular.z is -inf"},
        Case{kInf, kNaN, 0.0, "linear.x is +inf"}}) {  // the first one is named
    amr::msg::Twist t{};
    t.linear.x = k.vx;
    t.linear.y = k.vy;
    t.angular.z = k.wz;
    const tf_ros::PlanarCommand c = tf_ros::fromMsg(t);
    EXPECT_FALSE(c.twist.has_value()) << k.rejection;
    EXPECT_EQ(c.rejection, k.rejection);
  }
}

TEST(TfRosConversions, TransformRoundTripIsExact) {
  const Transform3 t = sample();
  const amr::msg::Transform m = tf_ros::toMsg(t);
  EXPECT_EQ(m.translation.x, 0.336);
  EXPECT_EQ(m.rotation.w, t.rotation.w());
  const Transform3 back = tf_ros::fromMsg(m);
  EXPECT_EQ(back.translation, t.translation);
  EXPECT_EQ(back.rotation.coeffs(), t.rotation.coeffs());
}

TEST(TfRosConversions, StampedTransformRoundTrip) {
  StampedTransform in{"base_link", "lidar_front", TimePoint{1'700'000'000'250'000'000}, sample()};
  amr::msg::TransformStamped m{};
  tf_ros::toMsg(in, m);
  EXPECT_STREQ(m.header.frame_id, "base_link");
  EXPECT_STREQ(m.child_frame_id, "lidar_front");
  EXPECT_EQ(m.header.stamp.sec, 1'700'000'000);
  EXPECT_EQ(m.header.stamp.nanosec, 250'000'000u);
  const StampedTransform back = tf_ros::fromMsg(m);
  EXPECT_EQ(back.parent_frame, in.parent_frame);
  EXPECT_EQ(back.child_frame, in.child_frame);
  EXPECT_EQ(back.stamp, in.stamp);
  EXPECT_TRUE(back.transform.isApprox(in.transform, 0.0, 0.0));
}

TEST(TfRosConversions, NullFrameIdsBecomeEmptyAndNanSurvives) {
  amr::msg::TransformStamped m{};
  m.transform.translation.x = std::numeric_limits<double>::quiet_NaN();
  m.transform.rotation.w = 1.0;
  const StampedTransform t = tf_ros::fromMsg(m);
  EXPECT_EQ(t.parent_frame, "");
  EXPECT_EQ(t.child_frame, "");
  EXPECT_FALSE(t.transform.isFinite());  // left for the buffer to reject
}

TEST(TfRosConversions, MessageStorageHoldsEveryTransform) {
  tf_ros::TfMessageStorage storage;
  for (int i = 0; i < 20; ++i) {  // enough to reallocate: pointers must be taken afterwards
    storage.add(
        {"base_link", "frame_with_a_long_name_" + std::to_string(i), TimePoint{i}, sample()});
  }
  const amr::msg::TFMessage& m = storage.message();
  ASSERT_EQ(m.transforms._length, 20u);
  EXPECT_FALSE(m.transforms._release);
  for (uint32_t i = 0; i < m.transforms._length; ++i) {
    const StampedTransform back = tf_ros::fromMsg(m.transforms._buffer[i]);
    EXPECT_EQ(back.child_frame, "frame_with_a_long_name_" + std::to_string(i));
    EXPECT_EQ(back.stamp.count(), i);
  }
  storage.clear();
  EXPECT_EQ(storage.message().transforms._length, 0u);
}

TEST(JointStateConversions, ReadsNamesAndRejectsNonFinitePositions) {
  std::vector<std::string> names = {"front_left_wheel_joint", "front_right_wheel_joint",
                                    "rear_left_wheel_joint"};
  std::vector<char*> name_ptrs;
  for (auto& n : names)
    name_ptrs.push_back(n.data());
  std::vector<double> positions = {0.5, std::numeric_limits<double>::quiet_NaN(), -1.25};
  amr::msg::JointState js{};
  js.header.stamp.sec = 12;
  js.header.stamp.nanosec = 5;
  amr::dds::borrow(js.name, name_ptrs);
  amr::dds::borrow(js.position, positions);
  const auto in = amr::robot_state_publisher::fromMsg(js);
  EXPECT_FALSE(in.malformed);
  EXPECT_EQ(in.stamp.count(), 12'000'000'005);
  EXPECT_EQ(in.non_finite, 1u);
  ASSERT_EQ(in.positions.size(), 2u);
  EXPECT_EQ(in.positions[0].name, "front_left_wheel_joint");
  EXPECT_EQ(in.positions[0].position, 0.5);
  EXPECT_EQ(in.positions[1].name, "rear_left_wheel_joint");
  EXPECT_EQ(in.positions[1].position, -1.25);

  positions.pop_back();
  amr::dds::borrow(js.position, positions);
  const auto bad = amr::robot_state_publisher::fromMsg(js);
  EXPECT_TRUE(bad.malformed);
  EXPECT_TRUE(bad.positions.empty());
}

TEST(JointStateConversions, StampedTransformFromJointAppliesPrefix) {
  const Eigen::Isometry3d iso = sample().toIsometry();
  const auto t = amr::robot_state_publisher::toStampedTransform("base_link", "lidar_front", iso,
                                                                TimePoint{42}, "robot1/");
  EXPECT_EQ(t.parent_frame, "robot1/base_link");
  EXPECT_EQ(t.child_frame, "robot1/lidar_front");
  EXPECT_EQ(t.stamp.count(), 42);
  EXPECT_TRUE(t.transform.isApprox(sample(), 1e-12, 1e-12));
}

}  // namespace
