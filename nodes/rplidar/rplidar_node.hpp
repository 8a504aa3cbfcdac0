// amr_rplidar: owns the serial port, the poll loop, reconnect back-off and DDS around
// rplidar_driver::Session (which holds the protocol logic).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/io/backoff.hpp"
#include "amr/io/serial_port.hpp"
#include "amr/params/registry.hpp"
#include "amr/rplidar_driver/session.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"

namespace amr::rplidar_node {

struct Params {
  std::string device = "/dev/rplidar_front";
  std::string topic = "scan_front";  // topics.hpp: scan_front or scan_rear
  std::string frame_id = "lidar_front";
  int32_t baud = 115200;
  bool exclusive = true;
  int32_t poll_period_ms = 5;
  double retry_initial_s = 0.5;
  double retry_max_s = 10.0;
  double diagnostics_period_s = 1.0;
  int32_t bins = 0;  // 0 = one ray per sample
  int32_t min_samples_per_scan = 100;
  rplidar_driver::SessionParams session{};

  std::vector<std::string> validate() const;
};

class RplidarNode {
 public:
  using Params = rplidar_node::Params;
  static void declareParams(params::Registry& r, Params& p);

  RplidarNode(Node& node, const Params& p);
  ~RplidarNode();
  RplidarNode(const RplidarNode&) = delete;
  RplidarNode& operator=(const RplidarNode&) = delete;

 private:
  protocols::Time steadyNow() const;
  void tick();
  void tryOpen(protocols::Time now);
  void closePort(protocols::Time now, const std::string& reason, bool tell_session);
  void execute(protocols::Time now);
  void publishScans(protocols::Time now);
  void logEvents();

  Node& node_;
  Params p_;
  rplidar_driver::Session session_;
  io::Backoff backoff_;
  std::optional<io::SerialPort> port_;
  protocols::Time next_open_{0};
  std::string last_open_error_;
  bool dtr_warned_ = false;
  std::vector<uint8_t> buffer_;
  std::shared_ptr<dds::Publisher<msg::LaserScan>> scan_pub_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::rplidar_node
