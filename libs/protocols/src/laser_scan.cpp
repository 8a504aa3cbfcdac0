#include "amr/protocols/laser_scan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace amr::protocols::rplidar {
namespace {

constexpr double kPi = std::numbers::pi;

double normalise(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  const double r = a - kPi;
  return r >= kPi ? -kPi : r;
}

}  // namespace

std::vector<std::string> ScanConversionParams::validate() const {
  std::vector<std::string> errors;
  if (!(range_min_m >= 0.0)) errors.emplace_back("range_min_m must be >= 0");
  if (!(range_max_m > range_min_m)) errors.emplace_back("range_max_m must be > range_min_m");
  if (bins && (*bins == 0 || *bins > 100000)) errors.emplace_back("bins must be in 1..100000");
  if (!std::isfinite(yaw_offset_rad)) errors.emplace_back("yaw_offset_rad must be finite");
  return errors;
}

double deviceToRosAngle(double device_angle_deg, bool flip, double yaw_offset_rad) {
  const double a = device_angle_deg * kPi / 180.0;
  return normalise((flip ? a : -a) + yaw_offset_rad);
}

LaserScanData toLaserScan(const Revolution& rev, const ScanConversionParams& p) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  LaserScanData scan;
  scan.stamp_ns = rev.first_sample_time.count();
  scan.range_min_m = p.range_min_m;
  scan.range_max_m = p.range_max_m;
  const std::size_t n = rev.samples.size();
  if (n > 1) {
    // The last gap is not observed: extrapolate one sample interval to a full turn.
    const double span_s = toSeconds(rev.last_sample_time - rev.first_sample_time);
    scan.scan_time_s = span_s * static_cast<double>(n) / static_cast<double>(n - 1);
  }
  // The device turns clockwise, i.e. towards decreasing ROS angle, unless mounted upside down.
  const double sweep_sign = p.flip ? 1.0 : -1.0;

  // REP-117: a real return closer than range_min is -inf, no return or beyond range_max +inf.
  const auto rangeOf = [&](const Sample& s) -> float {
    const double d = s.distance_m;
    if (!(d > 0.0) || d > p.range_max_m) return kInf;
    if (d < p.range_min_m) return -kInf;
    return static_cast<float>(d);
  };

  if (p.bins) {
    // Bin 0 is device 0 degrees, where the A1 starts a revolution; bins follow the sweep.
    const std::size_t bins = *p.bins;
    const auto bins_i = static_cast<int64_t>(bins);
    scan.angle_increment_rad = sweep_sign * 2.0 * kPi / static_cast<double>(bins);
    scan.angle_min_rad = deviceToRosAngle(0.0, p.flip, p.yaw_offset_rad);
    scan.angle_max_rad =
        scan.angle_min_rad + scan.angle_increment_rad * static_cast<double>(bins - 1);
    scan.time_increment_s = scan.scan_time_s / static_cast<double>(bins);
    scan.ranges_m.assign(bins, kInf);
    scan.intensities.assign(bins, 0.0F);
    std::vector<bool> filled(bins, false);
    for (const Sample& s : rev.samples) {
      const double a = deviceToRosAngle(s.angle_deg, p.flip, p.yaw_offset_rad);
      const auto k = static_cast<int64_t>(
          std::floor((a - scan.angle_min_rad) / scan.angle_increment_rad + 0.5));
      const auto idx = static_cast<std::size_t>(((k % bins_i) + bins_i) % bins_i);
      const float r = rangeOf(s);
      // Several samples in one bin: keep the nearest return (conservative for obstacles).
      if (!filled[idx] || r < scan.ranges_m[idx]) {
        filled[idx] = true;
        scan.ranges_m[idx] = r;
        scan.intensities[idx] = static_cast<float>(s.quality);
      }
    }
    return scan;
  }

  // Measurement order: ray i is sample i, measured at stamp + i * time_increment.
  if (n == 0) return scan;
  scan.angle_min_rad = deviceToRosAngle(rev.samples.front().angle_deg, p.flip, p.yaw_offset_rad);
  if (n > 1) {
    // Unwrapped clockwise sweep in device degrees (steps wrapped to [-180, 180)).
    double sweep_deg = 0.0;
    for (std::size_t i = 1; i < n; ++i) {
      const double step = rev.samples[i].angle_deg - rev.samples[i - 1].angle_deg;
      sweep_deg += step - 360.0 * std::floor((step + 180.0) / 360.0);
    }
    scan.angle_increment_rad = sweep_sign * (sweep_deg * kPi / 180.0) / static_cast<double>(n - 1);
    scan.time_increment_s = scan.scan_time_s / static_cast<double>(n);
  }
  scan.angle_max_rad = scan.angle_min_rad + scan.angle_increment_rad * static_cast<double>(n - 1);
  scan.ranges_m.reserve(n);
  scan.intensities.reserve(n);
  for (const Sample& s : rev.samples) {
    scan.ranges_m.push_back(rangeOf(s));
    scan.intensities.push_back(static_cast<float>(s.quality));
  }
  return scan;
}

}  // namespace amr::protocols::rplidar
