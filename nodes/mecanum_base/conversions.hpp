// amr_mecanum_base: every message <-> library conversion. Outgoing messages borrow strings and
// arrays from the *Storage structs, which must outlive the publish call.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "amr/base_driver/base_controller.hpp"
#include "amr/dds/sequence.hpp"
#include "amr/geometry/conversions.hpp"
#include "amr/msg/types.hpp"
#include "amr/protocols/agilex.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::mecanum_base {

// /cmd_vel: tf_ros::fromMsg(const msg::Twist&), shared with the simulator (NaN/inf rejected).

// /base/clear_errors target -> the 0x441 code; nullopt for a target the frame does not have.
inline std::optional<protocols::agilex::FaultClear> fromMsg(const msg::BaseClearErrors& request) {
  using C = msg::BaseClearErrorsConstants;
  using protocols::agilex::FaultClear;
  switch (request.target) {
    case C::TARGET_ALL:
      return FaultClear::All;
    case C::TARGET_MOTOR_1:
      return FaultClear::Motor1;
    case C::TARGET_MOTOR_2:
      return FaultClear::Motor2;
    case C::TARGET_MOTOR_3:
      return FaultClear::Motor3;
    case C::TARGET_MOTOR_4:
      return FaultClear::Motor4;
    default:
      return std::nullopt;
  }
}

struct OdometryStorage {
  std::string frame_id;
  std::string child_frame_id;
};

inline msg::Odometry toOdometryMsg(const base_driver::OdometryEstimate& odom, msg::Time stamp,
                                   const OdometryStorage& storage) {
  msg::Odometry out{};
  out.header.stamp = stamp;
  dds::borrow(out.header.frame_id, storage.frame_id);
  dds::borrow(out.child_frame_id, storage.child_frame_id);
  out.pose.pose.position.x = odom.pose.x;
  out.pose.pose.position.y = odom.pose.y;
  out.pose.pose.orientation = tf_ros::yawToQuaternionMsg(odom.pose.yaw);
  tf_ros::planarCovarianceToMsg(odom.pose_covariance, out.pose.covariance);
  out.twist.twist.linear.x = odom.twist.vx;
  out.twist.twist.linear.y = odom.twist.vy;
  out.twist.twist.angular.z = odom.twist.wz;
  tf_ros::planarCovarianceToMsg(odom.twist_covariance, out.twist.covariance);
  return out;
}

inline tf::StampedTransform toOdomTransform(const base_driver::OdometryEstimate& odom,
                                            int64_t stamp_ns, const OdometryStorage& storage) {
  tf::StampedTransform t;
  t.parent_frame = storage.frame_id;
  t.child_frame = storage.child_frame_id;
  t.stamp = tf::TimePoint{stamp_ns};
  t.transform = geometry::toTransform3(odom.pose);
  return t;
}

struct JointStateStorage {
  std::vector<std::string> names;  // FL, FR, RL, RR
  std::vector<char*> name_ptrs;
  std::vector<double> position;
  std::vector<double> velocity;
  std::vector<double> effort;  // motor current (A): the torque constant is not documented
};

inline msg::JointState toJointStateMsg(const base_driver::WheelState& wheels, msg::Time stamp,
                                       JointStateStorage& s) {
  s.name_ptrs.clear();
  for (auto& n : s.names)
    s.name_ptrs.push_back(n.data());
  s.position.assign(wheels.position_rad.begin(), wheels.position_rad.end());
  s.velocity.assign(wheels.velocity_radps.begin(), wheels.velocity_radps.end());
  s.effort.assign(wheels.current_a.begin(), wheels.current_a.end());
  msg::JointState out{};
  out.header.stamp = stamp;
  dds::borrow(out.name, s.name_ptrs);
  dds::borrow(out.position, s.position);
  dds::borrow(out.velocity, s.velocity);
  dds::borrow(out.effort, s.effort);
  return out;
}

inline uint8_t toCommandStateMsg(base_driver::CommandState s, bool link_up) {
  using C = msg::BaseStateConstants;
  if (!link_up) return C::COMMAND_LINK_DOWN;
  switch (s) {
    case base_driver::CommandState::Active:
      return C::COMMAND_ACTIVE;
    case base_driver::CommandState::NoCommand:
      return C::COMMAND_NONE;
    case base_driver::CommandState::Timeout:
      return C::COMMAND_TIMEOUT;
    case base_driver::CommandState::PublisherLost:
      return C::COMMAND_PUBLISHER_LOST;
    case base_driver::CommandState::EStop:
      return C::COMMAND_ESTOP;
    case base_driver::CommandState::RemoteControl:
      return C::COMMAND_REMOTE_CONTROL;
    case base_driver::CommandState::Unsupported:
      return C::COMMAND_UNSUPPORTED;
    case base_driver::CommandState::ShuttingDown:
      return C::COMMAND_SHUTDOWN;
    case base_driver::CommandState::NoFeedback:
      return C::COMMAND_NO_FEEDBACK;
  }
  return C::COMMAND_NONE;
}

inline uint8_t toControlModeMsg(const base_driver::BaseState& s) {
  using C = msg::BaseStateConstants;
  if (!s.control_mode_known) return C::CONTROL_UNKNOWN;
  return static_cast<uint8_t>(s.control_mode);
}

// `status_text` must outlive the publish call.
inline msg::BaseState toBaseStateMsg(const base_driver::BaseState& s, bool link_up, msg::Time stamp,
                                     const std::string& status_text) {
  msg::BaseState out{};
  out.header.stamp = stamp;
  out.control_mode = toControlModeMsg(s);
  out.vehicle_state = static_cast<uint8_t>(s.vehicle_state);
  out.estop = s.estop;
  out.command_timeout = s.command_state == base_driver::CommandState::Timeout ||
                        s.command_state == base_driver::CommandState::PublisherLost ||
                        s.command_state == base_driver::CommandState::NoCommand;
  out.error_bits = s.error_bits;
  out.battery_voltage = static_cast<float>(s.battery_voltage_v);
  out.slip_residual = static_cast<float>(s.slip_residual_radps);
  out.command_state = toCommandStateMsg(s.command_state, link_up);
  out.commanded_linear_x = s.commanded.vx;
  out.commanded_linear_y = s.commanded.vy;
  out.commanded_angular_z = s.commanded.wz;
  out.command_limited = s.command_limited;
  out.remote_control = s.remote_control;
  out.can_link_up = link_up;
  out.feedback_timeout = s.feedback_timeout;
  out.protocol_v1 = s.protocol_v1;
  dds::borrow(out.status_text, status_text);
  return out;
}

}  // namespace amr::mecanum_base
