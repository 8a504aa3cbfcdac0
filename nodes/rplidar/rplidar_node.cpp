#include "rplidar_node.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>

#include "amr/runtime/topics.hpp"
#include "conversions.hpp"

namespace amr::rplidar_node {

using protocols::Time;

std::vector<std::string> Params::validate() const {
  std::vector<std::string> errors;
  if (device.empty()) errors.emplace_back("device must not be empty");
  if (topic.empty()) errors.emplace_back("topic must not be empty");
  if (frame_id.empty()) errors.emplace_back("frame_id must not be empty");
  if (!(retry_max_s >= retry_initial_s))
    errors.emplace_back("retry_max_s must be >= retry_initial_s");
  // A rate termios cannot set would fail every open: a start-up error, not a retry loop.
  io::SerialParams serial;
  serial.baud = baud;
  for (const auto& e : serial.validate())
    errors.push_back(e);
  // The session checks its parser and scan conversion (range_min_m < range_max_m among them):
  // each problem is reported once.
  for (const auto& e : session.validate())
    errors.push_back(e);
  return errors;
}

void RplidarNode::declareParams(params::Registry& r, Params& p) {
  auto& s = p.session;
  r.declare("device", p.device,
            {.description = "serial device (udev name, see docs/drivers/lidar.md)"});
  r.declare("topic", p.topic, {.description = "scan topic: scan_front or scan_rear"});
  r.declare("frame_id", p.frame_id, {.description = "frame of the scan (URDF lidar link)"});
  r.declare("baud", p.baud,
            {.description = "serial rate (A1: 115200, 8N1)",
             .unit = "baud",
             .min = 9600,
             .max = 4000000});
  r.declare("exclusive", p.exclusive, {.description = "TIOCEXCL + flock: refuse a second opener"});
  r.declare("poll_period_ms", p.poll_period_ms,
            {.description = "serial poll period", .unit = "ms", .min = 1, .max = 50});
  r.declare("retry_initial_s", p.retry_initial_s,
            {.description = "first reconnect delay", .unit = "s", .min = 0.01, .max = 60.0});
  r.declare("retry_max_s", p.retry_max_s,
            {.description = "longest reconnect delay", .unit = "s", .min = 0.01, .max = 600.0});
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
  r.declare("range_min_m", s.conversion.range_min_m,
            {.description = "shorter real returns become -inf (REP-117)",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  r.declare("range_max_m", s.conversion.range_max_m,
            {.description = "longer returns become +inf", .unit = "m", .min = 0.01, .max = 100.0});
  r.declare("bins", p.bins,
            {.description = "fixed equal rays over one turn in sweep order from device 0 (nearest "
                            "return per bin); 0 = one ray per sample",
             .min = 0,
             .max = 100000});
  r.declare("flip", s.conversion.flip, {.description = "mounted upside down"});
  r.declare("yaw_offset_rad", s.conversion.yaw_offset_rad,
            {.description = "added to every angle after the clockwise->CCW sign change",
             .unit = "rad",
             .min = -7.0,
             .max = 7.0});
  r.declare("response_timeout_s", s.response_timeout_s,
            {.description = "wait for a GET_HEALTH/GET_INFO/GET_SAMPLERATE reply",
             .unit = "s",
             .min = 0.01,
             .max = 10.0});
  r.declare("request_retries", s.request_retries,
            {.description = "re-sent requests before reconnecting", .min = 0, .max = 10});
  r.declare("stop_settle_s", s.stop_settle_s,
            {.description = "wait after STOP", .unit = "s", .min = 0.001, .max = 5.0});
  r.declare("reset_settle_s", s.reset_settle_s,
            {.description = "wait after RESET", .unit = "s", .min = 0.002, .max = 10.0});
  r.declare("max_resets", s.max_resets,
            {.description = "RESETs on health error before failing", .min = 0, .max = 10});
  r.declare("motor_spinup_s", s.motor_spinup_s,
            {.description = "motor on -> SCAN", .unit = "s", .min = 0.001, .max = 10.0});
  r.declare("data_timeout_s", s.data_timeout_s,
            {.description = "no valid scan data for this long: report, close, reconnect",
             .unit = "s",
             .min = 0.05,
             .max = 60.0});
  r.declare("latency_s", s.latency_s,
            {.description = "device measurement-to-send latency subtracted from stamps",
             .unit = "s",
             .min = 0.0,
             .max = 0.5});
  r.declare("min_samples_per_scan", p.min_samples_per_scan,
            {.description = "complete revolutions with fewer samples are dropped",
             .min = 1,
             .max = 100000});
}

namespace {
io::BackoffParams backoffParams(const Params& p) {
  io::BackoffParams b;
  b.initial_s = p.retry_initial_s;
  b.max_s = p.retry_max_s;
  return b;
}
rplidar_driver::SessionParams sessionParams(const Params& p) {
  rplidar_driver::SessionParams s = p.session;
  s.baud_rate = p.baud;
  if (p.bins > 0) s.conversion.bins = static_cast<std::size_t>(p.bins);
  s.min_samples_per_scan = static_cast<std::size_t>(std::max(1, p.min_samples_per_scan));
  return s;
}
}  // namespace

RplidarNode::RplidarNode(Node& node, const Params& p)
    : node_(node),
      p_(p),
      session_(sessionParams(p)),
      backoff_(backoffParams(p), std::hash<std::string>{}(p.device)),
      buffer_(4096),
      diagnostics_(node, p.diagnostics_period_s) {
  scan_pub_ = node.createPublisher<msg::LaserScan>(p.topic, topics::kScanFront.qos.writer);
  node.createTimer(std::chrono::milliseconds(p.poll_period_ms), [this] { tick(); });
  // Status "<node>: /scan_front"; the hardware id is the device until its info is known.
  diagnostics_.add(node.resolveTopic(p.topic), [this](DiagnosticStatusBuilder& s) {
    toDiagnosticStatus(session_.status(), p_.device, s);
  });
  node.log().info("{} -> {} (frame {}), {} baud", p.device, node.resolveTopic(p.topic), p.frame_id,
                  p.baud);
  tick();
}

RplidarNode::~RplidarNode() {
  // Shutdown: STOP and motor off while the port is still open.
  session_.shutdown();
  execute(steadyNow());
  if (port_) node_.log().info("{}: stopped, motor off", p_.device);
  diagnostics_.forceUpdate();  // the last status says stopped
}

Time RplidarNode::steadyNow() const {
  return std::chrono::duration_cast<Time>(std::chrono::steady_clock::now().time_since_epoch());
}

void RplidarNode::tryOpen(Time now) {
  io::SerialParams sp;
  sp.baud = p_.baud;
  sp.exclusive = p_.exclusive;
  auto r = io::SerialPort::open(p_.device, sp);
  if (!r) {
    const std::string msg = r.error().message();
    if (msg != last_open_error_) node_.log().warn("{}", msg);  // once per distinct error
    last_open_error_ = msg;
    session_.linkClosed(now, msg);
    next_open_ = now + protocols::fromSeconds(backoff_.next());
    return;
  }
  last_open_error_.clear();
  port_.emplace(std::move(r).value());
  node_.log().info("{}: opened", p_.device);
  session_.start(now);
}

void RplidarNode::closePort(Time now, const std::string& reason, bool tell_session) {
  if (tell_session) session_.linkClosed(now, reason);
  port_.reset();
  const double delay = backoff_.next();
  next_open_ = now + protocols::fromSeconds(delay);
  node_.log().warn("{}: {}; reopening in {:.2f} s", p_.device, reason, delay);
}

void RplidarNode::tick() {
  Time now = steadyNow();
  if (!port_) {
    if (now < next_open_) return;
    tryOpen(now);
    execute(now);
    if (!port_) return;
  }
  // Drain what has arrived; `now` is taken after each read so reception times stay honest.
  for (int i = 0; i < 64 && port_; ++i) {
    const io::SerialReadResult r = port_->read(buffer_, 0);
    now = steadyNow();
    if (r.status == io::IoStatus::Timeout) break;
    if (r.status != io::IoStatus::Ok) {
      closePort(now,
                std::string("read: ") + std::string(io::toString(r.status)) + " (" +
                    std::strerror(r.err) + ")",
                true);
      break;
    }
    session_.receive(std::span<const uint8_t>(buffer_.data(), r.bytes), now);
    execute(now);
  }
  session_.update(now);
  execute(now);
  publishScans(now);
  logEvents();
}

void RplidarNode::execute(Time now) {
  for (const rplidar_driver::Command& c : session_.takeCommands()) {
    if (!port_) break;  // the link went away: nothing more to send
    switch (c.kind) {
      case rplidar_driver::Command::Kind::Write: {
        const auto w = port_->write(c.bytes, 100);
        if (w.status != io::IoStatus::Ok) {
          closePort(now, std::string("write: ") + std::string(io::toString(w.status)), true);
        }
        break;
      }
      case rplidar_driver::Command::Kind::FlushInput:
        (void)port_->flushInput();
        break;
      case rplidar_driver::Command::Kind::Motor: {
        // A1: the motor enable is DTR, inverted by the SDK: cleared = spinning (doc 2.7).
        const io::IoStatus s = port_->setDtr(!c.motor_on);
        if (s == io::IoStatus::NotSupported && !dtr_warned_) {
          dtr_warned_ = true;
          node_.log().warn("{}: no DTR line (pty?): motor control skipped", p_.device);
        }
        break;
      }
      case rplidar_driver::Command::Kind::Close:
        closePort(now, c.reason, false);
        break;
    }
  }
}

void RplidarNode::publishScans(Time now) {
  const int64_t wall_ns = node_.nowNs();
  for (auto& scan : session_.takeScans()) {
    // Session times are steady; stamps are on the node's clock.
    const int64_t stamp_ns = wall_ns - (now.count() - scan.stamp_ns);
    scan_pub_->publish(toLaserScanMsg(scan, p_.frame_id, stamp_ns));
    if (session_.status().counters.scans == 1 || backoff_.attempts() > 0) {
      backoff_.reset();  // a working device: the next failure retries quickly again
    }
  }
}

void RplidarNode::logEvents() {
  const auto events = session_.takeEvents();
  for (const auto& e : events) {
    switch (e.level) {
      case rplidar_driver::Level::Ok:
        node_.log().info("{}: {}", p_.device, e.text);
        break;
      case rplidar_driver::Level::Warn:
        node_.log().warn("{}: {}", p_.device, e.text);
        break;
      default:
        node_.log().error("{}: {}", p_.device, e.text);
        break;
    }
  }
  if (!events.empty()) diagnostics_.forceUpdate();  // a state change does not wait for the period
}

}  // namespace amr::rplidar_node
