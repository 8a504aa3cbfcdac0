#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "amr/dds/sequence.hpp"
#include "amr/msg/reflection.hpp"
#include "amr/msg/types.hpp"

namespace {

using amr::msg::findType;

std::string print(const amr::msg::TypeInfo& t, const void* sample,
                  amr::msg::Printer::Options o = {}) {
  std::ostringstream s;
  amr::msg::printSample(t, sample, s, o);
  return s.str();
}

TEST(Reflection, PrintsTwistLikeRos2Echo) {
  amr::msg::Twist t{};
  t.linear.x = 0.15;
  t.linear.y = 0.2;
  t.angular.z = -0.3;
  EXPECT_EQ(print(*findType("geometry_msgs/msg/Twist"), &t),
            "linear:\n  x: 0.15\n  y: 0.2\n  z: 0.0\nangular:\n  x: 0.0\n  y: 0.0\n  z: -0.3\n");
}

TEST(Reflection, PrintsNestedSequencesAndStrings) {
  amr::msg::TFMessage m{};
  amr::msg::TransformStamped ts[2]{};
  std::string parent = "base_link", child0 = "lidar_front", child1 = "odd: name";
  amr::dds::borrow(ts[0].header.frame_id, parent);
  amr::dds::borrow(ts[0].child_frame_id, child0);
  ts[0].header.stamp.sec = 7;
  ts[0].transform.rotation.w = 1.0;
  amr::dds::borrow(ts[1].header.frame_id, parent);
  amr::dds::borrow(ts[1].child_frame_id, child1);
  amr::dds::borrow(m.transforms, ts, 2);
  const std::string out = print(*findType("tf2_msgs/TFMessage"), &m);
  EXPECT_NE(out.find("transforms:\n- header:\n    stamp:\n      sec: 7\n      nanosec: 0\n"
                     "    frame_id: base_link\n  child_frame_id: lidar_front\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("  child_frame_id: 'odd: name'\n"), std::string::npos) << out;
  EXPECT_NE(out.find("    rotation:\n      x: 0.0\n      y: 0.0\n      z: 0.0\n      w: 1.0\n"),
            std::string::npos)
      << out;
}

TEST(Reflection, PrintsArraysWithLimits) {
  amr::msg::LaserScan s{};
  std::vector<float> r = {1.0f, INFINITY, 2.5f};
  amr::dds::borrow(s.ranges, r);
  const auto& type = *findType("sensor_msgs/msg/LaserScan");
  EXPECT_NE(print(type, &s).find("ranges:\n- 1.0\n- .inf\n- 2.5\nintensities: []\n"),
            std::string::npos);
  EXPECT_NE(print(type, &s, {.print_arrays = false}).find("ranges: '<sequence of 3 values>'"),
            std::string::npos);
  EXPECT_NE(print(type, &s, {.print_arrays = true, .max_array_items = 1})
                .find("ranges:\n- 1.0\n- '... 2 more'\n"),
            std::string::npos);
}

TEST(Reflection, ReadsYamlIntoSample) {
  const auto& type = *findType("geometry_msgs/msg/Twist");
  amr::msg::DynamicSample sample(type);
  ASSERT_FALSE(
      amr::msg::readSampleYaml(type, "{linear: {x: 0.5, y: -2}, angular: {z: 1e-1}}", sample));
  const auto* t = static_cast<const amr::msg::Twist*>(sample.data());
  EXPECT_DOUBLE_EQ(t->linear.x, 0.5);
  EXPECT_DOUBLE_EQ(t->linear.y, -2.0);
  EXPECT_DOUBLE_EQ(t->linear.z, 0.0);
  EXPECT_DOUBLE_EQ(t->angular.z, 0.1);
}

TEST(Reflection, ReadsStringsSequencesAndArrays) {
  const auto& type = *findType("sensor_msgs/msg/JointState");
  amr::msg::DynamicSample sample(type);
  ASSERT_FALSE(amr::msg::readSampleYaml(
      type, "{header: {frame_id: base}, name: [a, b], position: [1.5, 2], velocity: []}", sample));
  const auto* js = static_cast<const amr::msg::JointState*>(sample.data());
  EXPECT_STREQ(js->header.frame_id, "base");
  ASSERT_EQ(js->name._length, 2u);
  EXPECT_STREQ(js->name._buffer[1], "b");
  ASSERT_EQ(js->position._length, 2u);
  EXPECT_DOUBLE_EQ(js->position._buffer[1], 2.0);

  const auto& pwc_type = *findType("geometry_msgs/msg/PoseWithCovariance");
  amr::msg::DynamicSample pwc(pwc_type);
  auto err = amr::msg::readSampleYaml(pwc_type, "{covariance: [1, 2]}", pwc);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("covariance"), std::string::npos);
  EXPECT_NE(err->find("36"), std::string::npos);
}

TEST(Reflection, RejectsUnknownFieldsAndBadValues) {
  const auto& type = *findType("geometry_msgs/msg/Twist");
  amr::msg::DynamicSample a(type);
  auto err = amr::msg::readSampleYaml(type, "{linear: {q: 1}}", a);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("field 'linear': unknown field 'q'"), std::string::npos) << *err;
  amr::msg::DynamicSample b(type);
  err = amr::msg::readSampleYaml(type, "{linear: {x: fast}}", b);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("field 'linear.x': expected a number, got 'fast'"), std::string::npos)
      << *err;
  const auto& st = *findType("diagnostic_msgs/msg/DiagnosticStatus");
  amr::msg::DynamicSample c(st);
  err = amr::msg::readSampleYaml(st, "{level: 300}", c);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("out of range"), std::string::npos) << *err;
  amr::msg::DynamicSample d(type);
  EXPECT_TRUE(amr::msg::readSampleYaml(type, "[1, 2", d));  // invalid YAML
}

// Subnormal doubles are numbers (std::stod refused them); overflow is out of range, also for
// a float field that a double could hold.
TEST(Reflection, ReadsSubnormalsAndRejectsOverflow) {
  const auto& type = *findType("geometry_msgs/msg/Twist");
  amr::msg::DynamicSample a(type);
  ASSERT_FALSE(amr::msg::readSampleYaml(type, "{linear: {x: 5e-324, y: -2.2e-308}}", a));
  const auto* t = static_cast<const amr::msg::Twist*>(a.data());
  EXPECT_EQ(t->linear.x, std::numeric_limits<double>::denorm_min());
  EXPECT_LT(t->linear.y, 0.0);
  amr::msg::DynamicSample b(type);
  auto err = amr::msg::readSampleYaml(type, "{linear: {x: 1e999}}", b);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("field 'linear.x': value 1e999 out of range"), std::string::npos) << *err;
  const auto& scan = *findType("sensor_msgs/msg/LaserScan");
  amr::msg::DynamicSample c(scan);
  err = amr::msg::readSampleYaml(scan, "{range_max: 1e300}", c);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("out of range"), std::string::npos) << *err;
}

}  // namespace
