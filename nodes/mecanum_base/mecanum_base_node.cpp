#include "mecanum_base_node.hpp"

#include <linux/can.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string_view>

#include <unistd.h>

#include "amr/protocols/socketcan_adapter.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/time.hpp"

namespace amr::mecanum_base {

namespace {

using namespace std::chrono_literals;
namespace agx = protocols::agilex;
using base_driver::CommandState;

constexpr int kMaxReadsPerTick = 256;          // bounds one tick's work even on a flooded bus
constexpr std::size_t kMaxPendingClears = 16;  // bounds the 0x441 backlog of a request flood

// A filter mask without these flags also passes extended and RTR frames whose low 11 bits match
// (linux/can.h); the codec drops those, so they must be filtered (and counted) here.
constexpr canid_t kStandardDataOnly = CAN_EFF_FLAG | CAN_RTR_FLAG;
constexpr canid_t kExact = CAN_SFF_MASK | kStandardDataOnly;

// Everything the base (v2) sends, plus the v1 feedback ids so old firmware is recognised.
constexpr std::array<can_filter, 15> kReceiveFilters{{
    {agx::ids::kSystemState, kExact},
    {agx::ids::kMotionState, kExact},
    {agx::ids::kLightState, kExact},
    {agx::ids::kRcState, kExact},
    {0x250, 0x7F8 | kStandardDataOnly},  // 0x251..0x254 actuator high speed
    {0x260, 0x7F8 | kStandardDataOnly},  // 0x261..0x264 actuator low speed
    {agx::ids::kOdometry, kExact},
    {agx::ids::kBmsBasic, kExact},
    {agx::ids::kBmsExtended, kExact},
    {agx::ids::kVersionResponseNumeric, kExact},
    {agx::ids::kVersionText, kExact},
    {0x131, kExact},                     // v1 motion state
    {0x141, kExact},                     // v1 light state
    {0x151, kExact},                     // v1 system state
    {0x200, 0x7FC | kStandardDataOnly},  // v1 per-motor 0x200..0x203
}};

std::string hex(uint32_t v) {
  std::array<char, 16> buf{};
  std::snprintf(buf.data(), buf.size(), "0x%04x", v);
  return buf.data();
}

double rate(uint64_t now, uint64_t before, double dt_s) {
  return dt_s > 0.0 ? static_cast<double>(now - before) / dt_s : 0.0;
}

base_driver::OdometrySource odometrySourceOf(const std::string& s) {
  return s == "wheel_speeds" ? base_driver::OdometrySource::WheelSpeeds
                             : base_driver::OdometrySource::MotionState;
}

base_driver::BaseControllerParams controllerParams(const Params& p) {
  base_driver::BaseControllerParams c = p.controller;
  c.odometry_source = odometrySourceOf(p.odometry_source);
  return c;
}

io::BackoffParams backoffParams(const Params& p) {
  io::BackoffParams b;
  b.initial_s = p.reconnect_initial_s;
  b.max_s = p.reconnect_max_s;
  return b;
}

}  // namespace

std::vector<std::string> Params::validate() const {
  std::vector<std::string> errors = controller.validate();
  for (const auto& e : io::validateCanSpec(can_interface))
    errors.push_back("can_interface " + e);
  if (odometry_source != "motion_state" && odometry_source != "wheel_speeds")
    errors.emplace_back("odometry_source must be motion_state or wheel_speeds");
  if (odom_frame.empty() || base_frame.empty())
    errors.emplace_back("odom_frame and base_frame must not be empty");
  if (wheel_joints.size() != 4)
    errors.emplace_back("wheel_joints must name 4 joints (FL, FR, RL, RR)");
  if (io_period_s > controller.command_period_s)
    errors.emplace_back("io_period_s must not exceed command_period_s");
  if (reconnect_max_s < reconnect_initial_s)
    errors.emplace_back("reconnect_max_s must be >= reconnect_initial_s");
  return errors;
}

void MecanumBase::declareParams(params::Registry& r, Params& p) {
  r.declare("can_interface", p.can_interface,
            {.description = "SocketCAN interface (can0) or unix:PATH (amr emulate scout)"});
  auto& c = p.controller;
  r.declare("cmd_timeout_s", c.cmd_timeout_s,
            {.description = "command zero when the newest /cmd_vel is older than this",
             .unit = "s",
             .min = 0.02,
             .max = 5.0});
  r.declare("command_period_s", c.command_period_s,
            {.description = "0x111 motion command period (the base stops after 0.5 s without)",
             .unit = "s",
             .min = 0.005,
             .max = 0.1});
  r.declare("enable_retry_s", c.enable_retry_s,
            {.description = "resend 0x421 (CAN command mode) this often while the base is in "
                            "standby",
             .unit = "s",
             .min = 0.05,
             .max = 60.0});
  r.declare("feedback_timeout_s", c.feedback_timeout_s,
            {.description = "report the base silent after this long without feedback",
             .unit = "s",
             .min = 0.05,
             .max = 60.0});
  r.declare("stop_without_feedback", c.stop_without_feedback,
            {.description = "command zero while the base sends no feedback (e-stop and RC state "
                            "unknown)"});
  r.declare("gear_ratio", c.gear_ratio,
            {.description = "motor revolutions per wheel revolution in 0x251..0x254 rpm",
             .min = 0.01,
             .max = 1000.0});
  r.declare("odometry_source", p.odometry_source,
            {.description = "odometry from the base's 0x221 velocities or from the wheel speeds "
                            "through forward kinematics",
             .allowed = {"motion_state", "wheel_speeds"}});
  auto limits = r.group("limits");
  limits.declare("max_vx_mps", c.limits.max_vx_mps,
                 {.description = "forward speed limit", .unit = "m/s", .min = 0.01, .max = 3.0});
  limits.declare("max_vy_mps", c.limits.max_vy_mps,
                 {.description = "lateral speed limit", .unit = "m/s", .min = 0.01, .max = 2.0});
  limits.declare("max_wz_radps", c.limits.max_wz_radps,
                 {.description = "turn rate limit", .unit = "rad/s", .min = 0.01, .max = 2.5235});
  limits.declare("max_wheel_speed_radps", c.limits.max_wheel_speed_radps,
                 {.description = "wheel speed limit", .unit = "rad/s", .min = 0.1, .max = 100.0});
  limits.declare(
      "max_accel_x_mps2", c.limits.max_accel_x_mps2,
      {.description = "forward acceleration limit", .unit = "m/s^2", .min = 0.01, .max = 20.0});
  limits.declare(
      "max_accel_y_mps2", c.limits.max_accel_y_mps2,
      {.description = "lateral acceleration limit", .unit = "m/s^2", .min = 0.01, .max = 20.0});
  limits.declare(
      "max_accel_wz_radps2", c.limits.max_accel_wz_radps2,
      {.description = "angular acceleration limit", .unit = "rad/s^2", .min = 0.01, .max = 50.0});
  auto geometry = r.group("geometry");
  geometry.declare("wheel_radius_m", c.geometry.wheel_radius_m,
                   {.description = "wheel radius", .unit = "m", .min = 0.01, .max = 1.0});
  geometry.declare(
      "half_length_m", c.geometry.half_length_m,
      {.description = "body centre to the axles", .unit = "m", .min = 0.01, .max = 2.0});
  geometry.declare("half_width_m", c.geometry.half_width_m,
                   {.description = "body centre to the wheel contact, sideways",
                    .unit = "m",
                    .min = 0.01,
                    .max = 2.0});
  auto odom = r.group("odometry");
  odom.declare("translation_variance_m2_per_m", c.odometry.translation_variance_m2_per_m,
               {.description = "position variance added per metre travelled",
                .unit = "m^2/m",
                .min = 0.0,
                .max = 1.0});
  odom.declare("rotation_variance_rad2_per_rad", c.odometry.rotation_variance_rad2_per_rad,
               {.description = "heading variance added per radian turned",
                .unit = "rad^2/rad",
                .min = 0.0,
                .max = 1.0});
  odom.declare("rotation_variance_rad2_per_m", c.odometry.rotation_variance_rad2_per_m,
               {.description = "heading variance added per metre travelled",
                .unit = "rad^2/m",
                .min = 0.0,
                .max = 1.0});
  odom.declare("twist_stddev_mps", c.twist_stddev_mps,
               {.description = "reported velocity standard deviation",
                .unit = "m/s",
                .min = 0.0,
                .max = 10.0});
  odom.declare("twist_stddev_radps", c.twist_stddev_radps,
               {.description = "reported turn rate standard deviation",
                .unit = "rad/s",
                .min = 0.0,
                .max = 10.0});
  r.declare("publish_tf", p.publish_tf,
            {.description = "publish odom -> base_footprint on /tf (off when a filter does)"});
  r.declare("odom_frame", p.odom_frame, {.description = "odometry frame"});
  r.declare("base_frame", p.base_frame, {.description = "robot frame of /odom and /tf"});
  r.declare("wheel_joints", p.wheel_joints,
            {.description = "/joint_states names, order FL, FR, RL, RR"});
  r.declare("io_period_s", p.io_period_s,
            {.description = "CAN receive and controller step period",
             .unit = "s",
             .min = 0.001,
             .max = 0.05});
  r.declare("state_rate_hz", p.state_rate_hz,
            {.description = "/base_state rate (also published at once on every change)",
             .unit = "Hz",
             .min = 0.1,
             .max = 100.0});
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
  r.declare("reconnect_initial_s", p.reconnect_initial_s,
            {.description = "first CAN reopen delay (exponential back-off)",
             .unit = "s",
             .min = 0.01,
             .max = 60.0});
  r.declare("reconnect_max_s", p.reconnect_max_s,
            {.description = "longest CAN reopen delay", .unit = "s", .min = 0.01, .max = 600.0});
  r.declare("candump_file", p.candump_file,
            {.description = "write a candump -l trace of both directions here (empty: off)"});
  r.declare("clear_errors_on_start", p.clear_errors_on_start,
            {.description = "send 0x441 (clear all errors) when the link first comes up"});
}

MecanumBase::MecanumBase(Node& node, const Params& params)
    : node_(node),
      params_(params),
      controller_(controllerParams(params)),
      backoff_(backoffParams(params), static_cast<uint64_t>(::getpid())),
      start_steady_ns_(steadyNs()),
      diagnostics_(node, params.diagnostics_period_s, "scout_mini") {
  if (!params_.candump_file.empty()) {
    candump_stream_.open(params_.candump_file, std::ios::out | std::ios::app);
    if (!candump_stream_) throw ConfigError("candump_file: cannot open " + params_.candump_file);
    candump_ = std::make_unique<io::CandumpLogger>(
        candump_stream_,
        params_.can_interface.rfind("unix:", 0) == 0 ? "vcan0" : params_.can_interface);
  }
  odom_storage_.frame_id = params_.odom_frame;
  odom_storage_.child_frame_id = params_.base_frame;
  joint_storage_.names = params_.wheel_joints;

  dds::SubscriptionEvents events;
  events.on_liveliness_changed = [this](const dds::LivelinessChanged& c) {
    if (c.alive_count == 0 && (c.alive_count_change < 0 || c.not_alive_count_change > 0)) {
      controller_.setCommandPublisherAlive(false);
      node_.log().warn("/cmd_vel publisher lost (liveliness): commanding zero");
    }
  };
  events.on_matched = [this](const dds::MatchedChanged& m) {
    if (m.current_count == 0 && m.current_count_change < 0) {
      controller_.setCommandPublisherAlive(false);
    }
  };
  cmd_sub_ = node.createSubscription(
      topics::kCmdVel, [this](const msg::Twist& t, const dds::SampleInfo&) { onCmdVel(t); },
      std::move(events));
  clear_sub_ = node.createSubscription(
      topics::kBaseClearErrors,
      [this](const msg::BaseClearErrors& r, const dds::SampleInfo&) { onClearErrors(r); });
  odom_pub_ = node.createPublisher(topics::kOdom);
  state_pub_ = node.createPublisher(topics::kBaseState);
  joint_pub_ = node.createPublisher(topics::kJointStates);
  if (params_.publish_tf) tf_ = std::make_unique<tf_ros::TransformBroadcaster>(node);

  tryOpen(controlTime());
  node.createTimer(
      std::chrono::duration_cast<Duration>(std::chrono::duration<double>(params_.io_period_s)),
      [this] { tick(); });
  diagnostics_.add("CAN " + params_.can_interface,
                   [this](DiagnosticStatusBuilder& s) { diagnoseBus(s); });
  diagnostics_.add("base", [this](DiagnosticStatusBuilder& s) { diagnoseBase(s); });
  node_.log().info("{}: cmd_timeout {} s, 0x111 every {} s, odometry from {}",
                   params_.can_interface, params_.controller.cmd_timeout_s,
                   params_.controller.command_period_s, params_.odometry_source);
}

MecanumBase::~MecanumBase() {
  controller_.requestShutdown();
  const auto now = controlTime();
  const auto frames = controller_.update(now);
  const bool link_up = can_.has_value();
  if (link_up) send(frames, now);
  publishState();
  node_.log().info("shut down: {}, CAN commands stopped",
                   link_up ? "zero command sent" : "CAN link down, nothing sent");
}

int64_t MecanumBase::steadyNs() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

base_driver::Time MecanumBase::controlTime() const {
  return base_driver::Time{steadyNs() - start_steady_ns_};
}

void MecanumBase::onCmdVel(const msg::Twist& twist) {
  const tf_ros::PlanarCommand command = tf_ros::fromMsg(twist);
  if (!command.twist) {
    if (commands_rejected_++ == 0 || command.rejection != last_command_rejection_) {
      node_.log().warn("/cmd_vel rejected: {} (counted on /diagnostics)", command.rejection);
    }
    last_command_rejection_ = command.rejection;
    return;
  }
  controller_.setCommand(*command.twist, controlTime());
}

void MecanumBase::onClearErrors(const msg::BaseClearErrors& request) {
  const auto what = fromMsg(request);
  if (!what) {
    ++clear_.rejected;
    clear_.last_rejected_target = request.target;
    node_.log().warn("/base/clear_errors: target {} rejected (0x441 knows 0 all, 1..4 motor)",
                     request.target);
    return;
  }
  if (pending_clears_.size() >= kMaxPendingClears) {
    ++clear_.dropped;
    return;
  }
  ++clear_.accepted;
  pending_clears_.push_back(*what);
  node_.log().info("/base/clear_errors: clearing target {}", request.target);
}

void MecanumBase::tryOpen(base_driver::Time now) {
  auto opened = io::CanTransport::open(params_.can_interface, kReceiveFilters);
  if (!opened) {
    ++link_.open_failures;
    link_error_ = opened.error().message();
    const double delay = backoff_.next();
    next_open_ = now + protocols::fromSeconds(delay);
    node_.log().warn("CAN {}: {}; retrying in {:.2f} s", params_.can_interface, link_error_, delay);
    return;
  }
  can_.emplace(std::move(opened.value()));
  controller_.linkRestored();
  backoff_.reset();
  if (link_.reconnects++ == 0 && params_.clear_errors_on_start) controller_.requestErrorClear();
  link_error_.clear();
  bus_off_active_ = false;
  node_.log().info("CAN {} open", params_.can_interface);
}

void MecanumBase::linkDown(const std::string& why, base_driver::Time now) {
  ++link_.link_down;
  link_error_ = why;
  can_.reset();
  const double delay = backoff_.next();
  next_open_ = now + protocols::fromSeconds(delay);
  node_.log().warn("CAN {} down ({}); reopening in {:.2f} s", params_.can_interface, why, delay);
}

void MecanumBase::trace(const can_frame& frame) {
  if (!candump_) return;
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  candump_->log(frame, us);
}

void MecanumBase::drain(base_driver::Time now) {
  for (int i = 0; i < kMaxReadsPerTick && can_; ++i) {
    const io::CanReadResult r = can_->read(0);
    switch (r.status) {
      case io::IoStatus::Ok:
        if (r.frame) {
          bus_off_active_ = false;
          trace(*r.frame);
          if (auto f = agx::fromSocketCan(*r.frame)) controller_.receive(*f, now);
        }
        break;
      case io::IoStatus::ErrorFrame:
        ++error_frames_;
        break;
      case io::IoStatus::BusOff:
        ++bus_off_;
        if (!bus_off_active_) node_.log().error("CAN {}: bus-off", params_.can_interface);
        bus_off_active_ = true;
        break;
      case io::IoStatus::LinkDown:
      case io::IoStatus::Error:
        linkDown(std::string(io::toString(r.status)) + ": " + std::to_string(r.err), now);
        return;
      default:
        return;  // Timeout: nothing more queued
    }
  }
}

void MecanumBase::send(const std::vector<base_driver::CanFrame>& frames, base_driver::Time now) {
  for (const auto& f : frames) {
    if (!can_) return;
    const can_frame out = agx::toSocketCan(f);
    const io::IoStatus s = can_->write(out);
    if (s == io::IoStatus::Ok) {
      trace(out);
    } else if (s == io::IoStatus::LinkDown || s == io::IoStatus::Error) {
      linkDown("write: " + std::string(io::toString(s)), now);
    } else {
      ++link_.write_failures;  // Busy: the queue is full; the next period sends a fresh frame
    }
  }
}

void MecanumBase::tick() {
  const auto now = controlTime();
  if (!can_ && now >= next_open_) tryOpen(now);
  if (can_) drain(now);
  // Held while the link is down, so a request is not lost in a frame that cannot be sent.
  if (can_ && !pending_clears_.empty()) {
    controller_.requestErrorClear(pending_clears_.front());
    pending_clears_.pop_front();
  }
  const auto frames = controller_.update(now);
  if (can_) send(frames, now);
  if (candump_) candump_stream_.flush();  // a trace must survive a crash or SIGKILL
  publishOutputs();
  const uint8_t cs = toCommandStateMsg(controller_.state().command_state, can_.has_value());
  const std::string status = statusText();
  const int64_t t = steadyNs();
  if (cs != last_command_state_ || status != last_status_ || t >= next_state_ns_) {
    const bool changed = status != last_status_;
    if (changed) node_.log().info("base: {}", status);
    last_command_state_ = cs;
    last_status_ = status;
    next_state_ns_ = t + static_cast<int64_t>(1e9 / params_.state_rate_hz);
    publishState();
    if (changed) diagnostics_.forceUpdate();  // a state change does not wait for the period
  }
}

void MecanumBase::publishOutputs() {
  const auto& odom = controller_.odometry();
  if (odom.valid && odom.updates != last_odom_update_) {
    last_odom_update_ = odom.updates;
    const int64_t stamp_ns = node_.nowNs();
    odom_pub_->publish(toOdometryMsg(odom, toTimeMsg(stamp_ns), odom_storage_));
    if (tf_) tf_->send(toOdomTransform(odom, stamp_ns, odom_storage_));
  }
  const uint64_t wheel_rx = controller_.counters().rx_actuator_hs;
  if (controller_.wheels().speeds_seen && wheel_rx >= last_wheel_rx_ + agx::kMotorCount) {
    last_wheel_rx_ = wheel_rx;
    joint_pub_->publish(toJointStateMsg(controller_.wheels(), node_.now(), joint_storage_));
  }
}

std::string MecanumBase::statusText() const {
  const auto& s = controller_.state();
  std::string text = base_driver::toString(s.command_state);
  if (!can_) text += "; CAN link down (" + link_error_ + ")";
  if (bus_off_active_) text += "; bus-off";
  if (s.feedback_timeout && s.command_state != CommandState::NoFeedback)
    text += "; no feedback from the base";
  if (s.estop && s.command_state != CommandState::EStop) text += "; e-stop engaged";
  if (s.remote_control && s.command_state != CommandState::RemoteControl)
    text += "; RC transmitter has control";
  if (s.error_bits != 0) text += "; error bits " + hex(s.error_bits);
  return text;
}

void MecanumBase::publishState() {
  state_text_ = statusText();
  state_pub_->publish(
      toBaseStateMsg(controller_.state(), can_.has_value(), node_.now(), state_text_));
}

void MecanumBase::diagnoseBus(DiagnosticStatusBuilder& st) {
  using L = DiagnosticLevel;
  const int64_t t = steadyNs();
  const double dt = diag_prev_ns_ == 0 ? 0.0 : 1e-9 * static_cast<double>(t - diag_prev_ns_);
  const auto& c = controller_.counters();
  const io::CanCounters cc = can_ ? can_->counters() : io::CanCounters{};
  const auto& s = controller_.state();

  st.hardwareId(params_.can_interface);
  if (!can_) {
    st.summary(L::Error, "link down: " + link_error_);
  } else if (bus_off_active_) {
    st.summary(L::Warn, "bus-off");
  } else if (s.feedback_timeout) {
    st.summary(L::Warn, "no feedback from the base");
  } else {
    st.summary(L::Ok, "ok");
  }
  // A reopened transport restarts its counters: rates are only computed within one link.
  const bool same_link = cc.frames_rx >= diag_prev_can_.frames_rx;
  st.add("link", can_ ? "up" : "down");
  st.add("rx_frames_per_s", same_link ? rate(cc.frames_rx, diag_prev_can_.frames_rx, dt) : 0.0, 1);
  st.add("tx_frames_per_s", same_link ? rate(cc.frames_tx, diag_prev_can_.frames_tx, dt) : 0.0, 1);
  st.add("system_state_hz", rate(c.rx_system_state, diag_prev_.rx_system_state, dt), 1);
  st.add("motion_state_hz", rate(c.rx_motion_state, diag_prev_.rx_motion_state, dt), 1);
  st.add("actuator_hs_frames_per_s", rate(c.rx_actuator_hs, diag_prev_.rx_actuator_hs, dt), 1);
  st.add("motion_commands_per_s", rate(c.tx_motion, diag_prev_.tx_motion, dt), 1);
  st.add("rx_unknown_id", c.rx_unknown_id);
  st.add("rx_filtered", cc.filtered);
  st.add("rx_bad_length", c.rx_bad_length);
  st.add("rx_malformed_packets", cc.malformed);
  st.add("rx_protocol_v1", c.rx_protocol_v1);
  st.add("rx_host_commands", c.rx_host_commands);
  st.add("error_frames", error_frames_);
  st.add("bus_off", bus_off_);
  st.add("tx_busy", link_.write_failures);
  st.add("link_down", link_.link_down);
  st.add("open_failures", link_.open_failures);
  st.add("commands_rejected", c.commands_rejected + commands_rejected_);
  st.add("last_command_rejection",
         last_command_rejection_.empty() ? "none" : last_command_rejection_);
  st.add("zero_commands", c.zero_commands);
  st.add("clear_requests", clear_.accepted);
  st.add("clear_requests_rejected", clear_.rejected);
  st.add("clear_requests_dropped", clear_.dropped);
  st.add("clear_last_rejected_target", clear_.last_rejected_target
                                           ? std::to_string(*clear_.last_rejected_target)
                                           : std::string("none"));
  st.add("error_clears_sent", c.tx_error_clear);
  diag_prev_ = c;
  diag_prev_can_ = cc;
  diag_prev_ns_ = t;
}

void MecanumBase::diagnoseBase(DiagnosticStatusBuilder& st) {
  using L = DiagnosticLevel;
  const auto& s = controller_.state();
  const auto& w = controller_.wheels();
  st.summary(s.protocol_v1                                        ? L::Error
             : (s.estop || s.remote_control || s.error_bits != 0) ? L::Warn
                                                                  : L::Ok,
             statusText());
  st.add("command_state", base_driver::toString(s.command_state));
  if (s.control_mode_known) {
    st.add("control_mode", static_cast<int>(s.control_mode));
  } else {
    st.add("control_mode", "unknown");
  }
  st.add("vehicle_state", static_cast<int>(s.vehicle_state));
  st.add("error_bits", hex(s.error_bits));
  st.add("battery_voltage_v", s.battery_voltage_v, 1);
  if (s.battery_soc_pct) {
    st.add("battery_soc_pct", *s.battery_soc_pct);
  } else {
    st.add("battery_soc_pct", "unknown");
  }
  st.add("battery_temperature_degc", s.battery_temperature_degc, 1);
  st.add("slip_residual_radps", s.slip_residual_radps);
  st.add("odometer_left_m", s.odometer_left_m);
  st.add("odometer_right_m", s.odometer_right_m);
  static constexpr std::array<std::string_view, 4> kWheel{"fl", "fr", "rl", "rr"};
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string k(kWheel[i]);
    st.add(k + "_driver_temp_degc", w.driver_temp_degc[i], 0);
    st.add(k + "_motor_temp_degc", w.motor_temp_degc[i], 0);
    st.add(k + "_driver_state", hex(w.driver_state[i]));
  }
}

}  // namespace amr::mecanum_base
