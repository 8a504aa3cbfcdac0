#pragma once

// The one planar laser scan of the libraries: sensor_msgs/LaserScan without ROS types. The
// RPLIDAR conversion (amr_protocols) and the simulated lidars (amr_simulation) produce it;
// localization, SLAM and costmaps will consume it. Nodes convert it to and from the message.

#include <cstdint>
#include <string>
#include <vector>

namespace amr::geometry {

/// Ray i lies at angle_min_rad + i * angle_increment_rad (sensor frame, counter-clockwise about
/// +z, REP-103) and was measured at stamp_ns + i * time_increment_s.
/// Ranges follow REP-117: +inf = no return (nothing within range_max, dropout, blocked sector),
/// -inf = a return closer than range_min.
struct LaserScanData {
  std::string frame_id;       // empty when the producer does not know it (device codecs)
  std::int64_t stamp_ns = 0;  // first ray, on the producer's clock (device steady / sim time)
  double angle_min_rad = 0.0;
  double angle_max_rad = 0.0;        // angle_min + (n - 1) * increment; any value (not wrapped)
  double angle_increment_rad = 0.0;  // negative for a clockwise sweep
  double time_increment_s = 0.0;     // between rays, >= 0
  double scan_time_s = 0.0;          // one turn
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<float> ranges_m;
  std::vector<float> intensities;  // device units (RPLIDAR quality 0..63), empty if none
};

}  // namespace amr::geometry
