// amr_mecanum_base: the Scout mini (Mecanum) base over CAN. Owns the CAN transport (SocketCAN
// `can0`, or `unix:PATH` to an emulator), the timers and DDS; base_driver::BaseController does
// the protocol, the command watchdog, limiting and odometry.
#pragma once

#include <cstdint>
#include <deque>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/base_driver/base_controller.hpp"
#include "amr/io/backoff.hpp"
#include "amr/io/can_transport.hpp"
#include "amr/io/candump.hpp"
#include "amr/params/registry.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "conversions.hpp"

namespace amr::mecanum_base {

struct Params {
  // `can0` (SocketCAN raw, kernel receive filter) or `unix:PATH` (emulator socket).
  std::string can_interface = "can0";
  base_driver::BaseControllerParams controller;
  std::string odometry_source = "motion_state";  // motion_state | wheel_speeds
  bool publish_tf = true;                        // odom -> base_footprint on /tf
  std::string odom_frame = "odom";
  std::string base_frame = "base_footprint";
  std::vector<std::string> wheel_joints{"front_left_wheel_joint", "front_right_wheel_joint",
                                        "rear_left_wheel_joint", "rear_right_wheel_joint"};
  double io_period_s = 0.01;    // CAN receive drain and controller step
  double state_rate_hz = 10.0;  // /base_state, also sent at once on every change of its state
  double diagnostics_period_s = 1.0;
  double reconnect_initial_s = 0.1;
  double reconnect_max_s = 5.0;
  std::string candump_file;  // empty: no trace; else a `candump -l` log of both directions
  bool clear_errors_on_start = false;  // send 0x441 (clear all) once the link is up

  std::vector<std::string> validate() const;
};

class MecanumBase {
 public:
  using Params = mecanum_base::Params;
  static void declareParams(params::Registry& r, Params& p);

  MecanumBase(Node& node, const Params& params);
  // Sends a zero command, then nothing more.
  ~MecanumBase();
  MecanumBase(const MecanumBase&) = delete;
  MecanumBase& operator=(const MecanumBase&) = delete;

 private:
  struct LinkCounters {
    uint64_t reconnects = 0;
    uint64_t open_failures = 0;
    uint64_t link_down = 0;
    uint64_t write_failures = 0;
  };
  struct ClearRequestCounters {
    uint64_t accepted = 0;
    uint64_t rejected = 0;  // target the 0x441 frame does not have
    uint64_t dropped = 0;   // more pending than kMaxPendingClears
    std::optional<uint8_t> last_rejected_target;
  };

  int64_t steadyNs() const;
  base_driver::Time controlTime() const;
  void onCmdVel(const msg::Twist& twist);
  void onClearErrors(const msg::BaseClearErrors& request);
  void tick();
  void tryOpen(base_driver::Time now);
  void linkDown(const std::string& why, base_driver::Time now);
  void drain(base_driver::Time now);
  void send(const std::vector<base_driver::CanFrame>& frames, base_driver::Time now);
  void trace(const can_frame& frame);
  void publishOutputs();
  void publishState();
  void diagnoseBus(DiagnosticStatusBuilder& status);
  void diagnoseBase(DiagnosticStatusBuilder& status);
  std::string statusText() const;

  Node& node_;
  Params params_;
  base_driver::BaseController controller_;
  std::optional<io::CanTransport> can_;
  io::Backoff backoff_;
  base_driver::Time next_open_{};
  std::string link_error_;
  LinkCounters link_;
  // Accepted /base/clear_errors requests not yet sent: one 0x441 per request, one per tick.
  std::deque<protocols::agilex::FaultClear> pending_clears_;
  ClearRequestCounters clear_;
  // /cmd_vel twists refused for NaN or inf (tf_ros::fromMsg), before the controller sees them.
  uint64_t commands_rejected_ = 0;
  std::string last_command_rejection_;
  uint64_t bus_off_ = 0;
  uint64_t error_frames_ = 0;
  bool bus_off_active_ = false;
  std::ofstream candump_stream_;
  std::unique_ptr<io::CandumpLogger> candump_;
  int64_t start_steady_ns_ = 0;

  uint64_t last_odom_update_ = 0;
  uint64_t last_wheel_rx_ = 0;
  std::string last_status_;
  uint8_t last_command_state_ = 255;
  int64_t next_state_ns_ = 0;
  base_driver::FrameCounters diag_prev_{};
  io::CanCounters diag_prev_can_{};
  int64_t diag_prev_ns_ = 0;

  OdometryStorage odom_storage_;
  JointStateStorage joint_storage_;
  std::string state_text_;

  std::shared_ptr<dds::Subscription<msg::Twist>> cmd_sub_;
  std::shared_ptr<dds::Subscription<msg::BaseClearErrors>> clear_sub_;
  std::shared_ptr<dds::Publisher<msg::Odometry>> odom_pub_;
  std::shared_ptr<dds::Publisher<msg::BaseState>> state_pub_;
  std::shared_ptr<dds::Publisher<msg::JointState>> joint_pub_;
  std::unique_ptr<tf_ros::TransformBroadcaster> tf_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::mecanum_base
