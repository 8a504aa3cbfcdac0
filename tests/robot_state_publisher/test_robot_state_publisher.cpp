// amr_robot_state_publisher as a process: /tf_static from the URDF, wheel transforms on /tf
// from /joint_states, and start-up errors.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/conversions.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using amr::tf::TimePoint;

std::string rsp() {
  return amr::test::binDir() + "/amr_robot_state_publisher";
}
std::string amrCli() {
  return amr::test::binDir() + "/amr";
}
std::string urdf() {
  return amr::test::sourceDir() + "/config/robot/scout_mini.urdf";
}
std::string fixture(const std::string& f) {
  return amr::test::sourceDir() + "/tests/data/robot_model/" + f;
}

const std::vector<std::string> kSensorFrames = {"lidar_front",
                                                "lidar_rear",
                                                "camera_front_link",
                                                "camera_front_depth_optical_frame",
                                                "camera_front_imu_frame",
                                                "camera_rear_link",
                                                "camera_rear_depth_optical_frame"};

const std::vector<std::string> kWheelJoints = {"front_left_wheel_joint", "front_right_wheel_joint",
                                               "rear_left_wheel_joint", "rear_right_wheel_joint"};

std::unique_ptr<amr::Node> makeNode(const std::string& name) {
  amr::NodeOptions o;
  o.name = amr::test::unique(name);
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  return std::make_unique<amr::Node>(o);
}

using amr::test::spinUntil;

// Owns the strings of a JointState.
struct JointStateData {
  std::vector<std::string> names;
  std::vector<double> positions;
  std::vector<char*> name_ptrs;
  amr::msg::JointState msg{};

  const amr::msg::JointState& message(int64_t stamp_ns) {
    name_ptrs.clear();
    for (auto& n : names)
      name_ptrs.push_back(n.data());
    msg.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(msg.name, name_ptrs);
    amr::dds::borrow(msg.position, positions);
    return msg;
  }
};

TEST(RobotStatePublisher, SensorFramesOnTfStaticMatchTheUrdf) {
  auto node = makeNode("rsp_static_check");
  ChildProcess pub(rsp(), {"--name", amr::test::unique("rsp")});
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*node, buffer);
  const bool all = spinUntil(
      *node,
      [&] {
        for (const auto& f : kSensorFrames)
          if (!buffer.canTransform("base_link", f, amr::tf::kLatestTime)) return false;
        return true;
      },
      30s);
  ASSERT_TRUE(all) << pub.output();

  const auto model = amr::robot_model::loadUrdfFile(urdf());
  for (const auto& f : kSensorFrames) {
    const auto got = buffer.lookup("base_link", f, amr::tf::kLatestTime);
    ASSERT_TRUE(got.ok()) << f;
    const auto expected = model.fixedTransform("base_link", f);
    ASSERT_TRUE(expected) << f;
    const auto want = amr::geometry::Transform3::fromIsometry(*expected);
    EXPECT_TRUE(got->transform.isApprox(want, 1e-9, 1e-9))
        << f << ": " << got->transform.translation.transpose() << " vs "
        << want.translation.transpose();
  }
  // Every fixed joint, with its parent, static, and nothing rejected.
  for (const auto& j : model.fixedJoints()) {
    EXPECT_EQ(buffer.parentOf(j.child), j.parent) << j.name;
    EXPECT_EQ(buffer.timeRange(j.child), std::nullopt) << j.name;
  }
  EXPECT_EQ(listener.counters().rejected, 0u);
  EXPECT_EQ(listener.counters().messages, 1u);  // one TFMessage with all of them
  pub.signal(SIGTERM);
  EXPECT_EQ(pub.wait(10s), 0) << pub.output();
}

TEST(RobotStatePublisher, FramePrefixIsAppliedToBothFrames) {
  auto node = makeNode("rsp_prefix_check");
  ChildProcess pub(rsp(), {"--name", amr::test::unique("rsp"), "--param", "frame_prefix:=robot1/"});
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*node, buffer);
  ASSERT_TRUE(spinUntil(
      *node,
      [&] {
        return buffer.canTransform("robot1/base_link", "robot1/lidar_front", amr::tf::kLatestTime);
      },
      30s))
      << pub.output();
  EXPECT_FALSE(buffer.hasFrame("lidar_front"));
  EXPECT_EQ(buffer.parentOf("robot1/base_link"), "robot1/base_footprint");
}

TEST(RobotStatePublisher, TopicEchoShowsSensorFrames) {
  amr::test::useOwnDomain();
  ChildProcess pub(rsp(), {"--name", amr::test::unique("rsp")});
  const auto echo =
      amr::test::runCommand(amrCli(), {"topic", "echo", "/tf_static", "--once", "--timeout", "30"});
  EXPECT_EQ(echo.code, 0) << echo.output << pub.output();
  for (const auto& f : kSensorFrames) {
    EXPECT_NE(echo.output.find("child_frame_id: " + f + "\n"), std::string::npos)
        << f << " not in:\n"
        << echo.output;
  }
  EXPECT_NE(echo.output.find("frame_id: base_link\n"), std::string::npos) << echo.output;
}

TEST(RobotStatePublisher, WheelJointStatesRotateWheelsAboutY) {
  auto node = makeNode("rsp_wheels");
  ChildProcess pub(rsp(), {"--name", amr::test::unique("rsp")});
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*node, buffer);
  auto js_pub = node->createPublisher(amr::topics::kJointStates);
  JointStateData js;
  js.names = kWheelJoints;
  js.positions = {0.3, -0.7, 1.2, 2.5};
  int64_t stamp = node->nowNs();
  const std::vector<std::string> wheels = {"front_left_wheel", "front_right_wheel",
                                           "rear_left_wheel", "rear_right_wheel"};
  const bool got = spinUntil(
      *node,
      [&] {
        for (const auto& w : wheels)
          if (!buffer.canTransform("base_link", w, amr::tf::kLatestTime)) return false;
        return true;
      },
      30s,
      [&] {
        stamp += 100'000'000;  // past the 20 Hz gate every time
        js_pub->publish(js.message(stamp));
      });
  ASSERT_TRUE(got) << pub.output();

  const auto model = amr::robot_model::loadUrdfFile(urdf());
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    const auto t = buffer.lookup("base_link", wheels[i], amr::tf::kLatestTime);
    ASSERT_TRUE(t.ok()) << t.error().message;
    ASSERT_TRUE(buffer.timeRange(wheels[i])) << "wheel edges are dynamic";
    EXPECT_GT(t->stamp.count(), 0);  // the joint_states stamp
    EXPECT_LE(t->stamp.count(), stamp);
    const auto* joint = model.findMovingJoint(kWheelJoints[i]);
    ASSERT_NE(joint, nullptr);
    EXPECT_TRUE(t->transform.translation.isApprox(joint->origin.translation, 1e-12))
        << t->transform.translation.transpose();
    const Eigen::Quaterniond want(Eigen::AngleAxisd(js.positions[i], Eigen::Vector3d::UnitY()));
    EXPECT_LT(amr::geometry::angularDistance(t->transform.rotation, want), 1e-9) << wheels[i];
  }
  EXPECT_EQ(listener.counters().rejected, 0u);
}

TEST(RobotStatePublisher, WheelTransformsAreLimitedToPublishFrequency) {
  auto node = makeNode("rsp_rate");
  ChildProcess pub(rsp(),
                   {"--name", amr::test::unique("rsp"), "--param", "publish_frequency_hz:=10.0"});
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*node, buffer);
  auto js_pub = node->createPublisher(amr::topics::kJointStates);
  JointStateData js;
  js.names = kWheelJoints;
  js.positions = {0.1, 0.2, 0.3, 0.4};
  int64_t stamp = node->nowNs();
  ASSERT_TRUE(spinUntil(
      *node,
      [&] { return buffer.canTransform("base_link", "front_left_wheel", amr::tf::kLatestTime); },
      30s,
      [&] {
        stamp += 200'000'000;
        js_pub->publish(js.message(stamp));
      }))
      << pub.output();
  // Let the warm-up joint states (and the /tf they cause) drain before counting.
  const auto drain_end = std::chrono::steady_clock::now() + 500ms;
  while (std::chrono::steady_clock::now() < drain_end)
    node->spinOnce(10ms);
  const uint64_t before = listener.counters().messages;
  // 50 joint states 10 ms apart by stamp (100 Hz): 0.5 s of data at 10 Hz is 5 or 6 messages.
  for (int i = 0; i < 50; ++i) {
    stamp += 10'000'000;
    js_pub->publish(js.message(stamp));
    node->spinOnce(2ms);
  }
  const auto end = std::chrono::steady_clock::now() + 1s;
  while (std::chrono::steady_clock::now() < end)
    node->spinOnce(10ms);
  const uint64_t published = listener.counters().messages - before;
  EXPECT_GE(published, 2u);  // fewer only if joint states were dropped under load
  EXPECT_LE(published, 6u);
  const auto range = buffer.timeRange("front_left_wheel");
  ASSERT_TRUE(range);
  EXPECT_GE(range->newest.count(), stamp - 100'000'000);  // the last due one was published
}

TEST(RobotStatePublisher, UnknownJointsAndNanPositionsAreIgnored) {
  auto node = makeNode("rsp_bad_js");
  ChildProcess pub(rsp(), {"--name", amr::test::unique("rsp")});
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*node, buffer);
  auto js_pub = node->createPublisher(amr::topics::kJointStates);
  JointStateData js;
  js.names = {"front_left_wheel_joint", "gripper_joint", "rear_right_wheel_joint"};
  js.positions = {std::numeric_limits<double>::quiet_NaN(), 1.0, 0.5};
  int64_t stamp = node->nowNs();
  ASSERT_TRUE(spinUntil(
      *node,
      [&] { return buffer.canTransform("base_link", "rear_right_wheel", amr::tf::kLatestTime); },
      30s,
      [&] {
        stamp += 100'000'000;
        js_pub->publish(js.message(stamp));
      }))
      << pub.output();
  EXPECT_FALSE(buffer.hasFrame("front_left_wheel"));
  EXPECT_FALSE(buffer.hasFrame("gripper"));
  EXPECT_TRUE(pub.waitForOutput("unknown joint 'gripper_joint'", 5s)) << pub.output();
  EXPECT_TRUE(pub.waitForOutput("non-finite position", 5s)) << pub.output();
  pub.signal(SIGTERM);
  EXPECT_EQ(pub.wait(10s), 0) << pub.output();  // still running, clean exit
}

TEST(RobotStatePublisher, BadRobotDescriptionsExitWithCode2) {
  struct Case {
    std::string file;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {fixture("does_not_exist.urdf"),
       {"robot_description_file", "does_not_exist.urdf", "does not exist"}},
      {fixture("invalid_xml.urdf"), {"invalid_xml.urdf", "invalid XML"}},
      {fixture("unknown_parent.urdf"),
       {"unknown_parent.urdf", "lidar_front_joint", "chassis_plate"}},
      {fixture("no_base_link.urdf"), {"no_base_link.urdf", "no link named 'base_link'"}},
      {"relative/missing.urdf", {"relative/missing.urdf", "does not exist"}},
  };
  for (const auto& c : cases) {
    const auto r = amr::test::runCommand(rsp(), {"--param", "robot_description_file:=" + c.file});
    EXPECT_EQ(r.code, 2) << c.file << "\n" << r.output;
    for (const auto& e : c.expected) {
      EXPECT_NE(r.output.find(e), std::string::npos) << "'" << e << "' not in: " << r.output;
    }
  }
  const auto r = amr::test::runCommand(rsp(), {"--param", "publish_frequency_hz:=0.0"});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("publish_frequency_hz"), std::string::npos) << r.output;
}

TEST(RobotStatePublisher, HelpListsParameters) {
  const auto r = amr::test::runCommand(rsp(), {"--help"});
  EXPECT_EQ(r.code, 0) << r.output;
  for (const char* p : {"robot_description_file", "publish_frequency_hz", "frame_prefix"}) {
    EXPECT_NE(r.output.find(p), std::string::npos) << r.output;
  }
}

}  // namespace
