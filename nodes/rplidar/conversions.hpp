// amr_rplidar's only message conversions: LaserScanData -> sensor_msgs/LaserScan (the message
// borrows the scan's storage) and session Status -> its /diagnostics status.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/msg/types.hpp"
#include "amr/rplidar_driver/session.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/time.hpp"

namespace amr::rplidar_node {

// `stamp_ns` is the scan's first-sample time on the node's clock.
inline msg::LaserScan toLaserScanMsg(protocols::rplidar::LaserScanData& scan,
                                     const std::string& frame_id, int64_t stamp_ns) {
  msg::LaserScan m{};
  m.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(m.header.frame_id, frame_id);
  m.angle_min = static_cast<float>(scan.angle_min_rad);
  m.angle_max = static_cast<float>(scan.angle_max_rad);
  m.angle_increment = static_cast<float>(scan.angle_increment_rad);
  m.time_increment = static_cast<float>(scan.time_increment_s);
  m.scan_time = static_cast<float>(scan.scan_time_s);
  m.range_min = static_cast<float>(scan.range_min_m);
  m.range_max = static_cast<float>(scan.range_max_m);
  dds::borrow(m.ranges, scan.ranges_m);
  dds::borrow(m.intensities, scan.intensities);
  return m;
}

// The session's status as this node's /diagnostics status (DiagnosticsUpdater task).
inline DiagnosticLevel toDiagnosticLevel(rplidar_driver::Level level) {
  switch (level) {
    case rplidar_driver::Level::Ok:
      return DiagnosticLevel::Ok;
    case rplidar_driver::Level::Warn:
      return DiagnosticLevel::Warn;
    case rplidar_driver::Level::Error:
      return DiagnosticLevel::Error;
    case rplidar_driver::Level::Stale:
      return DiagnosticLevel::Stale;
  }
  return DiagnosticLevel::Error;
}

inline void toDiagnosticStatus(const rplidar_driver::Status& st, const std::string& device,
                               DiagnosticStatusBuilder& d) {
  using protocols::rplidar::HealthStatus;
  d.summary(toDiagnosticLevel(st.level), st.message);
  d.hardwareId(st.info ? st.info->modelName() + " " + st.info->serialHex() : device);
  const auto& c = st.counters;
  d.add("device", device);
  d.add("state", rplidar_driver::toString(st.state));
  if (st.info) {
    d.add("model", st.info->modelName());
    d.add("firmware",
          std::to_string(st.info->firmware_major) + "." + std::to_string(st.info->firmware_minor));
    d.add("hardware", st.info->hardware_version);
    d.add("serial", st.info->serialHex());
  }
  if (st.health) {
    d.add("health", st.health->status == HealthStatus::Good      ? "good"
                    : st.health->status == HealthStatus::Warning ? "warning"
                                                                 : "error");
    d.add("health_error_code", st.health->error_code);
  }
  if (st.sample_rate) {
    d.add("sample_duration_us", st.sample_rate->std_sample_duration_us);
  } else {
    d.add("sample_duration_us", "476 (assumed)");
  }
  d.add("scan_rate_hz", st.scan_rate_hz);
  d.add("samples_per_scan", st.samples_per_scan);
  d.add("scans", c.scans);
  d.add("revolutions_dropped", c.revolutions_dropped);
  d.add("dropped_bytes", c.dropped_bytes);
  d.add("bad_nodes", c.bad_nodes);
  d.add("response_bytes_skipped", c.response_bytes_skipped);
  d.add("request_timeouts", c.request_timeouts);
  d.add("resets", c.resets);
  d.add("link_faults", c.link_faults);
  d.add("sessions", c.sessions);
}

}  // namespace amr::rplidar_node
