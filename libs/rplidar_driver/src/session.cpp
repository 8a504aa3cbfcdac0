#include "amr/rplidar_driver/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace amr::rplidar_driver {
namespace {

// GET_SAMPLERATE exists from firmware 1.17 (doc 2.3); older A-series: the SDK's legacy value.
constexpr int kSampleRateMinFirmware = (1 << 8) | 17;
constexpr uint16_t kLegacySampleDurationUs = 476;

std::string hex16(uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%04X", static_cast<unsigned>(v));
  return buf;
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

std::string_view healthName(rp::HealthStatus s) {
  switch (s) {
    case rp::HealthStatus::Good:
      return "good";
    case rp::HealthStatus::Warning:
      return "warning";
    case rp::HealthStatus::Error:
      return "error (protection stop)";
  }
  return "unknown";
}

}  // namespace

std::vector<std::string> SessionParams::validate() const {
  std::vector<std::string> errors;
  const auto positive = [&](double v, const char* name, double max) {
    if (!(v > 0.0 && v <= max)) {
      errors.push_back(std::string(name) + " must be in (0, " + std::to_string(max) + "]");
    }
  };
  if (baud_rate <= 0) errors.emplace_back("baud_rate must be > 0");
  positive(response_timeout_s, "response_timeout_s", 10.0);
  positive(stop_settle_s, "stop_settle_s", 5.0);
  positive(reset_settle_s, "reset_settle_s", 10.0);
  positive(motor_spinup_s, "motor_spinup_s", 10.0);
  positive(data_timeout_s, "data_timeout_s", 60.0);
  if (request_retries < 0 || request_retries > 10) errors.emplace_back("request_retries in 0..10");
  if (max_resets < 0 || max_resets > 10) errors.emplace_back("max_resets in 0..10");
  if (!(latency_s >= 0.0 && latency_s < 1.0)) errors.emplace_back("latency_s in [0, 1)");
  if (min_samples_per_scan == 0) errors.emplace_back("min_samples_per_scan must be > 0");
  for (const auto& e : parser.validate())
    errors.push_back("parser: " + e);
  for (const auto& e : conversion.validate())
    errors.push_back("conversion: " + e);
  return errors;
}

std::string_view toString(State state) {
  switch (state) {
    case State::Closed:
      return "closed";
    case State::Stopping:
      return "stopping";
    case State::Health:
      return "health";
    case State::Resetting:
      return "resetting";
    case State::Info:
      return "info";
    case State::SampleRate:
      return "sample_rate";
    case State::SpinningUp:
      return "spinning_up";
    case State::Scanning:
      return "scanning";
  }
  return "unknown";
}

Session::Session(const SessionParams& params) : params_(params), parser_(params.parser) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument("rplidar SessionParams: " + errors.front());
}

void Session::event(Level level, std::string text) {
  events_.push_back({level, std::move(text)});
}

void Session::setStatus(Level level, std::string message) {
  status_.level = level;
  status_.message = std::move(message);
}

void Session::write(std::vector<uint8_t> bytes) {
  Command c;
  c.kind = Command::Kind::Write;
  c.bytes = std::move(bytes);
  commands_.push_back(std::move(c));
}

void Session::enter(State state, Time now, double wait_s) {
  status_.state = state;
  deadline_ = now + protocols::fromSeconds(wait_s);
}

void Session::start(Time now) {
  ++status_.counters.sessions;
  resets_done_ = 0;
  response_.clear();
  parser_.reset();
  first_revolution_ = true;
  announced_ = false;
  last_scan_stamp_.reset();
  write(rp::encodeStop());
  enter(State::Stopping, now, params_.stop_settle_s);
  setStatus(Level::Warn, "starting");
}

void Session::linkClosed(Time /*now*/, const std::string& reason) {
  if (status_.state == State::Closed) {  // e.g. a failed reopen: only the reason changes
    setStatus(Level::Error, reason);
    return;
  }
  status_.state = State::Closed;
  response_.clear();
  parser_.reset();
  setStatus(Level::Error, reason);
  event(Level::Error, "link closed: " + reason);
}

void Session::closeLink(const std::string& reason, Level level) {
  ++status_.counters.link_faults;
  Command c;
  c.kind = Command::Kind::Close;
  c.reason = reason;
  commands_.push_back(std::move(c));
  status_.state = State::Closed;
  response_.clear();
  parser_.reset();
  setStatus(level, reason);
  event(level, reason);
}

void Session::shutdown() {
  if (status_.state != State::Closed) {
    write(rp::encodeStop());
    Command motor;
    motor.kind = Command::Kind::Motor;
    motor.motor_on = false;
    commands_.push_back(std::move(motor));
  }
  status_.state = State::Closed;
  setStatus(Level::Stale, "shut down");
}

std::vector<uint8_t> Session::requestFor(State state) const {
  switch (state) {
    case State::Health:
      return rp::encodeGetHealth();
    case State::Info:
      return rp::encodeGetInfo();
    case State::SampleRate:
      return rp::encodeGetSampleRate();
    default:
      return {};
  }
}

rp::ResponseDescriptor Session::expectedDescriptor() const {
  switch (status_.state) {
    case State::Health:
      return rp::kHealthDescriptor;
    case State::Info:
      return rp::kInfoDescriptor;
    default:
      return rp::kSampleRateDescriptor;
  }
}

void Session::sendRequest(const std::vector<uint8_t>& bytes, State state, Time now) {
  response_.clear();
  write(bytes);
  enter(state, now, params_.response_timeout_s);
}

std::optional<std::vector<uint8_t>> Session::takeResponse(const rp::ResponseDescriptor& expected) {
  // Skip to a descriptor; anything else (old scan data, a reboot banner) is dropped and counted.
  std::size_t i = 0;
  while (response_.size() - i >= 2) {
    if (response_[i] != rp::kSyncByte || response_[i + 1] != rp::kSyncByte2) {
      ++i;
      ++status_.counters.response_bytes_skipped;
      continue;
    }
    if (response_.size() - i < rp::kDescriptorSize) break;
    const auto d = rp::parseDescriptor(std::span(response_).subspan(i));
    if (!d || !(*d == expected)) {
      i += 2;  // another response's descriptor: not ours
      status_.counters.response_bytes_skipped += 2;
      continue;
    }
    const std::size_t begin = i + rp::kDescriptorSize;
    if (response_.size() < begin + expected.length) break;
    std::vector<uint8_t> payload(
        response_.begin() + static_cast<std::ptrdiff_t>(begin),
        response_.begin() + static_cast<std::ptrdiff_t>(begin + expected.length));
    response_.clear();
    return payload;
  }
  if (response_.size() - i == 1 && response_[i] != rp::kSyncByte) {
    ++i;
    ++status_.counters.response_bytes_skipped;
  }
  response_.erase(response_.begin(), response_.begin() + static_cast<std::ptrdiff_t>(i));
  if (response_.size() > 4096) {  // bounded: a chatty line cannot grow it forever
    status_.counters.response_bytes_skipped += response_.size();
    response_.clear();
  }
  return std::nullopt;
}

void Session::receive(std::span<const uint8_t> bytes, Time now) {
  switch (status_.state) {
    case State::Closed:
    case State::Stopping:
    case State::Resetting:
    case State::SpinningUp:
      return;  // stale stream data or a reboot banner; the next request flushes input first
    case State::Scanning:
      feedScan(bytes, now);
      return;
    case State::Health:
    case State::Info:
    case State::SampleRate: {
      response_.insert(response_.end(), bytes.begin(), bytes.end());
      const auto payload = takeResponse(expectedDescriptor());
      if (payload) onResponse(*payload, now);
      return;
    }
  }
}

void Session::onResponse(std::span<const uint8_t> payload, Time now) {
  if (status_.state == State::Health) {
    const auto health = rp::decodeDeviceHealth(payload);
    status_.health = health;
    if (health->status != rp::HealthStatus::Error) {
      event(health->status == rp::HealthStatus::Warning ? Level::Warn : Level::Ok,
            "device health " + std::string(healthName(health->status)) + ", code " +
                hex16(health->error_code));
      sendRequest(rp::encodeGetInfo(), State::Info, now);
      retries_left_ = params_.request_retries;
      return;
    }
    if (resets_done_ < params_.max_resets) {
      ++resets_done_;
      ++status_.counters.resets;
      event(Level::Warn, "device health error, code " + hex16(health->error_code) + ": RESET (" +
                             std::to_string(resets_done_) + "/" +
                             std::to_string(params_.max_resets) + ")");
      write(rp::encodeReset());
      enter(State::Resetting, now, params_.reset_settle_s);
      return;
    }
    closeLink("device health error (protection stop), code " + hex16(health->error_code) +
                  ", still after " + std::to_string(resets_done_) + " RESET(s)",
              Level::Error);
    return;
  }
  if (status_.state == State::Info) {
    const auto info = rp::decodeDeviceInfo(payload);
    status_.info = info;
    char buf[160];
    std::snprintf(
        buf, sizeof buf, "device %s (model 0x%02X), firmware %u.%02u, hardware %u, serial %s",
        info->modelName().c_str(), static_cast<unsigned>(info->model),
        static_cast<unsigned>(info->firmware_major), static_cast<unsigned>(info->firmware_minor),
        static_cast<unsigned>(info->hardware_version), info->serialHex().c_str());
    event(Level::Ok, buf);
    const int fw = (info->firmware_major << 8) | info->firmware_minor;
    if (fw >= kSampleRateMinFirmware) {
      retries_left_ = params_.request_retries;
      sendRequest(rp::encodeGetSampleRate(), State::SampleRate, now);
    } else {
      status_.sample_rate.reset();
      event(Level::Ok, "firmware < 1.17: no GET_SAMPLERATE, assuming " +
                           std::to_string(kLegacySampleDurationUs) + " us per sample");
      startScan(now);
    }
    return;
  }
  if (status_.state == State::SampleRate) {
    status_.sample_rate = rp::decodeSampleRate(payload);
    event(Level::Ok,
          "sample duration " + std::to_string(status_.sample_rate->std_sample_duration_us) +
              " us (standard), " + std::to_string(status_.sample_rate->express_sample_duration_us) +
              " us (express)");
    startScan(now);
  }
}

void Session::startScan(Time now) {
  Command motor;
  motor.kind = Command::Kind::Motor;
  motor.motor_on = true;
  commands_.push_back(std::move(motor));
  enter(State::SpinningUp, now, params_.motor_spinup_s);
}

void Session::update(Time now) {
  switch (status_.state) {
    case State::Closed:
      return;
    case State::Stopping:
    case State::Resetting:
      if (now < deadline_) return;
      commands_.push_back({Command::Kind::FlushInput, {}, false, {}});
      retries_left_ = params_.request_retries;
      sendRequest(rp::encodeGetHealth(), State::Health, now);
      return;
    case State::Health:
    case State::Info:
    case State::SampleRate: {
      if (now < deadline_) return;
      ++status_.counters.request_timeouts;
      if (status_.state == State::SampleRate) {
        // Not supported after all: carry on with the legacy figure.
        status_.sample_rate.reset();
        event(Level::Warn, "no reply to GET_SAMPLERATE, assuming " +
                               std::to_string(kLegacySampleDurationUs) + " us per sample");
        startScan(now);
        return;
      }
      if (retries_left_ > 0) {
        --retries_left_;
        sendRequest(requestFor(status_.state), status_.state, now);
        return;
      }
      closeLink(std::string("no reply to ") +
                    (status_.state == State::Health ? "GET_HEALTH" : "GET_INFO") + " within " +
                    seconds(params_.response_timeout_s) + " s (" +
                    std::to_string(params_.request_retries + 1) + " tries)",
                Level::Error);
      return;
    }
    case State::SpinningUp:
      if (now < deadline_) return;
      commands_.push_back({Command::Kind::FlushInput, {}, false, {}});
      parser_.reset();
      write(rp::encodeScan());
      status_.state = State::Scanning;
      last_node_time_ = now;
      last_accepted_nodes_ = parser_.acceptedNodes();
      first_revolution_ = true;
      setStatus(Level::Warn, "scan started, waiting for the first revolution");
      return;
    case State::Scanning:
      if (now - last_node_time_ > protocols::fromSeconds(params_.data_timeout_s)) {
        closeLink("no scan data for " + seconds(params_.data_timeout_s) + " s", Level::Error);
      }
      return;
  }
}

void Session::feedScan(std::span<const uint8_t> bytes, Time now) {
  // Bytes arrived back to back at the line rate: byte k of n came about (n - 1 - k) byte times
  // before `now`. Feeding node-sized pieces gives each node its own reception time.
  const double byte_s = 10.0 / params_.baud_rate;  // 8N1
  const std::size_t n = bytes.size();
  for (std::size_t at = 0; at < n; at += rp::kNodeSize) {
    const std::size_t len = std::min(rp::kNodeSize, n - at);
    const Time t = now - protocols::fromSeconds(byte_s * static_cast<double>(n - (at + len)));
    for (const rp::Revolution& rev : parser_.feed(bytes.subspan(at, len), t))
      emit(rev);
  }
  status_.counters.dropped_bytes = parser_.droppedBytes();
  status_.counters.bad_nodes = parser_.badNodes();
  if (parser_.acceptedNodes() != last_accepted_nodes_) {
    last_accepted_nodes_ = parser_.acceptedNodes();
    last_node_time_ = now;
  }
}

void Session::emit(const rp::Revolution& rev) {
  if (first_revolution_) {
    first_revolution_ = false;
    if (!rev.complete) return;  // began mid-turn: expected, not a loss
  }
  if (!rev.complete || rev.samples.size() < params_.min_samples_per_scan) {
    ++status_.counters.revolutions_dropped;
    return;
  }
  rp::LaserScanData scan = rp::toLaserScan(rev, params_.conversion);
  // The A1 samples at a fixed rate, so a turn lasts samples x sample duration; the device's own
  // figure is steadier than host reception times (USB packets, scheduling).
  const double sample_s = 1e-6 * (status_.sample_rate ? status_.sample_rate->std_sample_duration_us
                                                      : kLegacySampleDurationUs);
  scan.scan_time_s = sample_s * static_cast<double>(rev.samples.size());
  scan.time_increment_s = scan.scan_time_s / static_cast<double>(scan.ranges_m.size());
  // The parser stamps a node when it takes it, i.e. when the next node has arrived (its
  // in-sync check): back off two node transmissions to the start of the first node, and the
  // device's own latency.
  const double node_s = 10.0 * static_cast<double>(rp::kNodeSize) / params_.baud_rate;
  const Time stamp =
      rev.first_sample_time - protocols::fromSeconds(2.0 * node_s + params_.latency_s);
  scan.stamp_ns = stamp.count();
  if (last_scan_stamp_ && stamp > *last_scan_stamp_) {
    status_.scan_rate_hz = 1.0 / protocols::toSeconds(stamp - *last_scan_stamp_);
  }
  last_scan_stamp_ = stamp;
  status_.samples_per_scan = scan.ranges_m.size();
  ++status_.counters.scans;
  if (!announced_) {
    announced_ = true;
    event(Level::Ok, "scanning, " + std::to_string(status_.samples_per_scan) + " rays per scan");
  }
  const bool warn = status_.health && status_.health->status == rp::HealthStatus::Warning;
  setStatus(warn ? Level::Warn : Level::Ok, warn ? "scanning, device health warning" : "scanning");
  scans_.push_back(std::move(scan));
}

std::vector<Command> Session::takeCommands() {
  return std::exchange(commands_, {});
}
std::vector<rp::LaserScanData> Session::takeScans() {
  return std::exchange(scans_, {});
}
std::vector<Event> Session::takeEvents() {
  return std::exchange(events_, {});
}

}  // namespace amr::rplidar_driver
