// amr_mecanum_base conversions: library values -> messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "amr/dds/sequence.hpp"
#include "conversions.hpp"

namespace {

using namespace amr::mecanum_base;
namespace bd = amr::base_driver;

TEST(MecanumBaseConversions, OdometryPoseTwistAndPlanarCovariance) {
  bd::OdometryEstimate odom;
  odom.pose = {1.0, -2.0, 0.5};
  odom.twist = {0.1, 0.2, 0.3};
  odom.pose_covariance << 1, 2, 3, 2, 4, 5, 3, 5, 6;
  odom.twist_covariance = Eigen::Vector3d(7, 8, 9).asDiagonal();
  const OdometryStorage storage{"odom", "base_footprint"};
  const auto msg = toOdometryMsg(odom, amr::toTimeMsg(1'500'000'000), storage);
  EXPECT_EQ(std::string(amr::dds::view(msg.header.frame_id)), "odom");
  EXPECT_EQ(std::string(amr::dds::view(msg.child_frame_id)), "base_footprint");
  EXPECT_EQ(msg.header.stamp.sec, 1);
  EXPECT_EQ(msg.header.stamp.nanosec, 500'000'000U);
  EXPECT_DOUBLE_EQ(msg.pose.pose.position.x, 1.0);
  EXPECT_DOUBLE_EQ(msg.pose.pose.position.y, -2.0);
  EXPECT_NEAR(2.0 * std::atan2(msg.pose.pose.orientation.z, msg.pose.pose.orientation.w), 0.5,
              1e-12);
  EXPECT_DOUBLE_EQ(msg.twist.twist.linear.y, 0.2);
  EXPECT_DOUBLE_EQ(msg.twist.twist.angular.z, 0.3);
  // (x, y, yaw) land on rows/columns 0, 1, 5 of the 6x6.
  const auto& c = msg.pose.covariance;
  EXPECT_EQ(c[0], 1);
  EXPECT_EQ(c[1], 2);
  EXPECT_EQ(c[5], 3);
  EXPECT_EQ(c[6], 2);
  EXPECT_EQ(c[7], 4);
  EXPECT_EQ(c[11], 5);
  EXPECT_EQ(c[30], 3);
  EXPECT_EQ(c[31], 5);
  EXPECT_EQ(c[35], 6);
  for (int k : {2, 3, 4})
    EXPECT_EQ(c[k * 6 + k], amr::tf_ros::kUnmeasuredAxisVariance);
  EXPECT_EQ(c[2 * 6 + 0], 0.0);
  EXPECT_EQ(msg.twist.covariance[35], 9);
  EXPECT_EQ(msg.twist.covariance[7], 8);
}

TEST(MecanumBaseConversions, OdomTransformAndJointStates) {
  bd::OdometryEstimate odom;
  odom.pose = {0.5, 0.25, -1.0};
  const OdometryStorage storage{"odom", "base_footprint"};
  const auto t = toOdomTransform(odom, 42, storage);
  EXPECT_EQ(t.parent_frame, "odom");
  EXPECT_EQ(t.child_frame, "base_footprint");
  EXPECT_EQ(t.stamp.count(), 42);
  EXPECT_NEAR(t.transform.translation.x(), 0.5, 1e-12);
  EXPECT_NEAR(t.transform.translation.y(), 0.25, 1e-12);

  bd::WheelState w;
  w.position_rad = {1, 2, 3, 4};
  w.velocity_radps = {-1, -2, -3, -4};
  w.current_a = {0.1, 0.2, 0.3, 0.4};
  JointStateStorage js;
  js.names = {"fl", "fr", "rl", "rr"};
  const auto msg = toJointStateMsg(w, amr::toTimeMsg(0), js);
  ASSERT_EQ(msg.name._length, 4U);
  EXPECT_EQ(std::string(msg.name._buffer[3]), "rr");
  EXPECT_EQ(amr::dds::view(msg.position)[2], 3.0);
  EXPECT_EQ(amr::dds::view(msg.velocity)[1], -2.0);
  EXPECT_EQ(amr::dds::view(msg.effort)[0], 0.1);
}

TEST(MecanumBaseConversions, BaseStateCarriesWhyTheCommandIsZero) {
  using C = amr::msg::BaseStateConstants;
  bd::BaseState s;
  s.command_state = bd::CommandState::EStop;
  s.estop = true;
  s.vehicle_state = amr::protocols::agilex::VehicleState::EStop;
  s.control_mode = amr::protocols::agilex::ControlMode::CanCommand;
  s.control_mode_known = true;
  s.error_bits = 0x0012;
  const std::string text = "e-stop: zero";
  auto msg = toBaseStateMsg(s, true, amr::toTimeMsg(0), text);
  EXPECT_EQ(msg.command_state, C::COMMAND_ESTOP);
  EXPECT_TRUE(msg.estop);
  EXPECT_EQ(msg.vehicle_state, 1);
  EXPECT_EQ(msg.control_mode, C::CONTROL_CAN);
  EXPECT_EQ(msg.error_bits, 0x12U);
  EXPECT_FALSE(msg.command_timeout);
  EXPECT_EQ(std::string(amr::dds::view(msg.status_text)), text);

  s.command_state = bd::CommandState::Timeout;
  s.control_mode_known = false;
  msg = toBaseStateMsg(s, true, amr::toTimeMsg(0), text);
  EXPECT_TRUE(msg.command_timeout);
  EXPECT_EQ(msg.command_state, C::COMMAND_TIMEOUT);
  EXPECT_EQ(msg.control_mode, C::CONTROL_UNKNOWN);
  // A link that is down overrides whatever the controller last decided.
  msg = toBaseStateMsg(s, false, amr::toTimeMsg(0), text);
  EXPECT_EQ(msg.command_state, C::COMMAND_LINK_DOWN);
  EXPECT_FALSE(msg.can_link_up);
}

TEST(MecanumBaseConversions, ClearErrorsTargetsMapToThe0x441CodesAndOthersAreRejected) {
  using CE = amr::msg::BaseClearErrorsConstants;
  using amr::protocols::agilex::FaultClear;
  amr::msg::BaseClearErrors r{};
  const std::pair<uint8_t, FaultClear> known[] = {{CE::TARGET_ALL, FaultClear::All},
                                                  {CE::TARGET_MOTOR_1, FaultClear::Motor1},
                                                  {CE::TARGET_MOTOR_2, FaultClear::Motor2},
                                                  {CE::TARGET_MOTOR_3, FaultClear::Motor3},
                                                  {CE::TARGET_MOTOR_4, FaultClear::Motor4}};
  for (const auto& [target, code] : known) {
    r.target = target;
    EXPECT_EQ(fromMsg(r), code) << int(target);
    EXPECT_EQ(static_cast<uint8_t>(code), target);  // the target is the 0x441 byte
  }
  for (const uint8_t target : {5, 8, 0x7F, 0xFF}) {
    r.target = target;
    EXPECT_EQ(fromMsg(r), std::nullopt) << int(target);
  }
}

}  // namespace
