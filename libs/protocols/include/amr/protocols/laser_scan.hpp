#pragma once

// Revolution (device convention) -> ROS sensor_msgs/LaserScan convention, without ROS types.
//
// Angles: the A1 reports clockwise degrees (seen from above, top of the device up). ROS wants
// counter-clockwise radians about +z of the sensor frame, so ros = -deg2rad(device) (+ yaw
// offset), normalised to [-pi, pi) for the first ray only.
//
// Rays stay in MEASUREMENT order so that ray i was measured at stamp + i * time_increment
// exactly and lies at angle_min + i * angle_increment. The A1 turns clockwise, i.e. towards
// decreasing ROS angle: angle_increment is negative (positive when `flip`), and angle_max =
// angle_min + (n - 1) * angle_increment may lie below -pi (LaserScan allows any angles).
//
// Ranges follow REP-117: a real return closer than range_min is -inf; no return (distance 0) or
// a return beyond range_max is +inf.
// The device's 0 degree direction is NOT stated in the protocol
// doc we work from (hardware-protocols.md has no figure for it); UNCONFIRMED: we assume device 0
// degrees lies along the sensor frame's +x and leave `yaw_offset_rad` for the mounting / URDF to
// correct (rplidar_ros is known to publish the A1 rotated by pi, so expect to need it).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "amr/geometry/laser_scan.hpp"
#include "amr/protocols/scan_stream_parser.hpp"
#include "amr/protocols/time.hpp"

namespace amr::protocols::rplidar {

struct ScanConversionParams {
  double range_min_m = 0.15;
  double range_max_m = 12.0;
  // Fixed number of equal bins over one turn in sweep order, bin 0 at device 0 degrees
  // (+ yaw_offset), the nearest return per bin; nullopt = one ray per sample in measurement
  // order with the mean spacing of the sweep.
  std::optional<std::size_t> bins;
  bool flip = false;            // mounted upside down: device clockwise becomes counter-clockwise
  double yaw_offset_rad = 0.0;  // added after the sign change

  std::vector<std::string> validate() const;
};

// The scan type is amr_geometry's (shared with the simulator): frame_id stays empty (the node
// names the frame); stamp_ns is the protocols::Time of the first measured sample of the
// revolution; time_increment_s is scan_time / bins when binned; intensities are the quality.
using LaserScanData = geometry::LaserScanData;

// Device clockwise degrees -> ROS counter-clockwise radians in [-pi, pi).
double deviceToRosAngle(double device_angle_deg, bool flip, double yaw_offset_rad);

LaserScanData toLaserScan(const Revolution& revolution, const ScanConversionParams& params = {});

}  // namespace amr::protocols::rplidar
