#include "amr/fusion/scan_merger.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace amr::fusion {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kNsPerS = 1e9;
// Velocity for extrapolation: over the newest 10 ms of odometry (within its newest interval at
// 50 Hz or faster, so the newest measured velocity, not an average over older motion).
constexpr std::int64_t kVelocityWindowNs = 10'000'000;

bool finite(double v) {
  return std::isfinite(v);
}

double wrap(double a) {
  double w = std::remainder(a, kTwoPi);
  if (w <= -kPi) w += kTwoPi;
  return w;
}

bool inSectors(double a, const std::vector<AngularSector>& sectors) {
  return std::any_of(sectors.begin(), sectors.end(),
                     [a](const AngularSector& s) { return a >= s.first && a <= s.second; });
}

Eigen::Vector3d applyPlane(const Eigen::Matrix<double, 3, 2>& linear, const Eigen::Vector3d& offset,
                           double x, double y) {
  return linear.col(0) * x + linear.col(1) * y + offset;
}

}  // namespace

std::string_view toString(InputStatus status) {
  switch (status) {
    case InputStatus::kUsed:
      return "used";
    case InputStatus::kMissing:
      return "missing";
    case InputStatus::kStale:
      return "stale";
    case InputStatus::kNoTransform:
      return "no_transform";
  }
  return "unknown";
}

std::string_view toString(AddStatus status) {
  switch (status) {
    case AddStatus::kAccepted:
      return "accepted";
    case AddStatus::kWrongFrame:
      return "wrong_frame";
    case AddStatus::kEmpty:
      return "empty";
    case AddStatus::kMalformed:
      return "malformed";
    case AddStatus::kCameraInfoMismatch:
      return "camera_info_mismatch";
    case AddStatus::kOutOfOrder:
      return "out_of_order";
  }
  return "unknown";
}

std::vector<std::string> ScanMergerParams::validate() const {
  std::vector<std::string> errors;
  if (base_frame.empty()) errors.emplace_back("base_frame must not be empty");
  if (odom_frame.empty()) errors.emplace_back("odom_frame must not be empty");
  if (lidars.empty() && camera_frames.empty())
    errors.emplace_back("at least one lidar or camera is needed");
  for (const auto& lidar : lidars) {
    if (lidar.frame_id.empty()) errors.emplace_back("a lidar frame_id is empty");
    for (const auto& [from, to] : lidar.blocked_sectors_rad) {
      if (!finite(from) || !finite(to) || from > to || from < -kPi - 1e-9 || to > kPi + 1e-9)
        errors.emplace_back("blocked sector of " + lidar.frame_id +
                            " must satisfy -pi <= from <= to <= pi");
    }
  }
  for (const auto& frame : camera_frames)
    if (frame.empty()) errors.emplace_back("a camera frame is empty");
  if (!finite(bin_size_rad) || bin_size_rad < 1e-4 || bin_size_rad > kPi / 2)
    errors.emplace_back("bin_size_rad must be in [1e-4, pi/2]");
  if (!finite(output_range_min_m) || output_range_min_m < 0.0)
    errors.emplace_back("output_range_min_m must be >= 0");
  if (!finite(output_range_max_m) || output_range_max_m <= output_range_min_m)
    errors.emplace_back("output_range_max_m must be finite and > output_range_min_m");
  if (!finite(max_age_s) || max_age_s <= 0.0) errors.emplace_back("max_age_s must be > 0");
  if (!finite(deskew_step_s) || deskew_step_s < 1e-4 || deskew_step_s > 1.0)
    errors.emplace_back("deskew_step_s must be in [1e-4, 1]");
  if (!finite(transform_wait_s) || transform_wait_s < 0.0)
    errors.emplace_back("transform_wait_s must be >= 0");
  if (!finite(max_extrapolation_s) || max_extrapolation_s < 0.0 || max_extrapolation_s > 1.0)
    errors.emplace_back("max_extrapolation_s must be in [0, 1]");
  if (depth_decimation < 1 || depth_decimation > 64)
    errors.emplace_back("depth_decimation must be in [1, 64]");
  if (!finite(depth_min_height_m) || !finite(depth_max_height_m) ||
      depth_min_height_m >= depth_max_height_m)
    errors.emplace_back("depth_min_height_m must be < depth_max_height_m");
  if (!finite(depth_range_max_m) || depth_range_max_m <= 0.0)
    errors.emplace_back("depth_range_max_m must be > 0");
  return errors;
}

ScanMerger::ScanMerger(ScanMergerParams params) : params_(std::move(params)) {
  const auto errors = params_.validate();
  if (!errors.empty()) {
    std::string message = "ScanMergerParams:";
    for (const auto& e : errors)
      message += " " + e + ";";
    throw std::invalid_argument(message);
  }
  bins_ = static_cast<std::size_t>(std::max(1L, std::lround(kTwoPi / params_.bin_size_rad)));
  lidars_.resize(params_.lidars.size());
  cameras_.resize(params_.camera_frames.size());
  input_counters_.resize(lidars_.size() + cameras_.size());
  bin_free_.assign(bins_, 0);
  bin_range_.assign(bins_, 0.0F);
}

std::string_view ScanMerger::inputFrame(std::size_t input) const {
  if (input < params_.lidars.size()) return params_.lidars[input].frame_id;
  return params_.camera_frames.at(input - params_.lidars.size());
}

int ScanMerger::binOf(double x, double y) const {
  const double a = std::atan2(y, x);  // [-pi, pi]
  auto i = static_cast<long>(std::floor((a + kPi) * (static_cast<double>(bins_) / kTwoPi)));
  if (i >= static_cast<long>(bins_)) i -= static_cast<long>(bins_);
  if (i < 0) i = 0;
  return static_cast<int>(i);
}

template <typename F>
void ScanMerger::forBins(double x, double y, double half_width_m, F&& f) const {
  const double r = std::hypot(x, y);
  const double a = std::atan2(y, x);
  // An offset lidar's rays do not fall one per bin as seen from the base: a ray fills every bin
  // its footprint spans, so a wall at 1 m has no gaps between the rays (at most a few bins).
  const double hw = r > 1e-6 ? std::min(half_width_m / r, 0.25) : 0.0;
  const double scale = static_cast<double>(bins_) / kTwoPi;
  const auto n = static_cast<long>(bins_);
  const auto lo = static_cast<long>(std::floor((a - hw + kPi) * scale));
  const auto hi = static_cast<long>(std::floor((a + hw + kPi) * scale));
  for (long b = lo; b <= hi; ++b)
    f(static_cast<std::size_t>(((b % n) + n) % n));
}

AddStatus ScanMerger::addScan(const geometry::LaserScanData& scan) {
  std::size_t index = 0;
  while (index < params_.lidars.size() && params_.lidars[index].frame_id != scan.frame_id)
    ++index;
  if (index == params_.lidars.size()) {
    ++counters_.wrong_frame;
    return AddStatus::kWrongFrame;
  }
  InputCounters& c = input_counters_[index];
  ++c.received;
  if (scan.ranges_m.empty()) {
    ++c.empty;
    return AddStatus::kEmpty;
  }
  if (!finite(scan.angle_min_rad) || !finite(scan.angle_increment_rad) ||
      scan.angle_increment_rad == 0.0 || !finite(scan.time_increment_s) ||
      !finite(scan.range_min_m) || !finite(scan.range_max_m) || scan.range_min_m < 0.0 ||
      scan.range_max_m <= scan.range_min_m ||
      std::abs(scan.time_increment_s) * static_cast<double>(scan.ranges_m.size()) > 10.0) {
    ++c.malformed;
    return AddStatus::kMalformed;
  }
  LidarState& s = lidars_[index];
  if (s.has && scan.stamp_ns < s.stamp_ns) {
    ++c.out_of_order;
    return AddStatus::kOutOfOrder;
  }
  const auto& sectors = params_.lidars[index].blocked_sectors_rad;
  s.rays.clear();
  const std::size_t n = scan.ranges_m.size();
  const double half_inc = 0.5 * std::abs(scan.angle_increment_rad);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = scan.ranges_m[i];
    const double a = wrap(scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad);
    // Blocked first: whatever the lidar reports there is the robot or nothing, never the world.
    if (inSectors(a, sectors)) {
      ++c.rays_blocked;
      continue;
    }
    if (std::isnan(r)) {
      ++c.rays_nan;
      continue;
    }
    const auto dt = static_cast<float>(static_cast<double>(i) * scan.time_increment_s);
    const double ca = std::cos(a);
    const double sa = std::sin(a);
    if (std::isinf(r)) {
      if (r < 0.0F) {
        ++c.rays_too_close;
        continue;
      }
      ++c.rays_free;
      s.rays.push_back({dt, static_cast<float>(scan.range_max_m * ca),
                        static_cast<float>(scan.range_max_m * sa),
                        static_cast<float>(scan.range_max_m * half_inc), false});
      continue;
    }
    if (r < scan.range_min_m || r > scan.range_max_m) {
      ++c.rays_out_of_bounds;
      continue;
    }
    s.rays.push_back({dt, static_cast<float>(r * ca), static_cast<float>(r * sa),
                      static_cast<float>(r * half_inc), true});
  }
  s.has = true;
  s.merged = false;
  s.stamp_ns = scan.stamp_ns;
  const double last_dt_s = static_cast<double>(n - 1) * scan.time_increment_s;
  s.end_ns = scan.stamp_ns + std::llround(std::max(0.0, last_dt_s) * kNsPerS);
  s.first_ns = scan.stamp_ns + std::llround(std::min(0.0, last_dt_s) * kNsPerS);
  s.scan_time_s = scan.scan_time_s;
  return AddStatus::kAccepted;
}

AddStatus ScanMerger::addDepth(const DepthImageView& image, const CameraIntrinsics& k) {
  std::size_t index = 0;
  while (index < params_.camera_frames.size() && params_.camera_frames[index] != image.frame_id)
    ++index;
  if (index == params_.camera_frames.size()) {
    ++counters_.wrong_frame;
    return AddStatus::kWrongFrame;
  }
  InputCounters& c = input_counters_[lidars_.size() + index];
  ++c.received;
  if (image.width <= 0 || image.height <= 0 || image.depth_mm.empty()) {
    ++c.empty;
    return AddStatus::kEmpty;
  }
  const auto w = static_cast<std::size_t>(image.width);
  const auto h = static_cast<std::size_t>(image.height);
  if (image.depth_mm.size() != w * h) {
    ++c.malformed;
    return AddStatus::kMalformed;
  }
  if (k.width != image.width || k.height != image.height || !finite(k.fx) || !finite(k.fy) ||
      k.fx <= 0.0 || k.fy <= 0.0 || !finite(k.cx) || !finite(k.cy) || k.cx < 0.0 ||
      k.cx > image.width || k.cy < 0.0 || k.cy > image.height) {
    ++c.camera_info_mismatch;
    return AddStatus::kCameraInfoMismatch;
  }
  CameraState& s = cameras_[index];
  if (s.has && image.stamp_ns < s.stamp_ns) {
    ++c.out_of_order;
    return AddStatus::kOutOfOrder;
  }
  s.points.clear();
  const auto step = static_cast<std::size_t>(params_.depth_decimation);
  const double inv_fx = 1.0 / k.fx;
  const double inv_fy = 1.0 / k.fy;
  const auto max_mm =
      static_cast<std::uint32_t>(std::min(65535.0, params_.depth_range_max_m * 1000.0));
  for (std::size_t v = 0; v < h; v += step) {
    const double ry = (static_cast<double>(v) - k.cy) * inv_fy;
    const std::uint16_t* row = image.depth_mm.data() + v * w;
    for (std::size_t u = 0; u < w; u += step) {
      const std::uint16_t mm = row[u];
      if (mm == 0) {
        ++c.pixels_no_data;
        continue;
      }
      if (mm > max_mm) {
        ++c.pixels_out_of_band;
        continue;
      }
      const double z = 1e-3 * mm;
      s.points.push_back({static_cast<float>((static_cast<double>(u) - k.cx) * inv_fx * z),
                          static_cast<float>(ry * z), static_cast<float>(z)});
    }
  }
  s.has = true;
  s.merged = false;
  s.counted = false;
  s.stamp_ns = image.stamp_ns;
  return AddStatus::kAccepted;
}

MergeStatus ScanMerger::merge(std::int64_t now_ns, const tf::TransformBuffer& tf,
                              MergeOutput& out) {
  const std::size_t n_lidars = lidars_.size();
  const std::size_t n_inputs = n_lidars + cameras_.size();
  const auto max_age_ns = static_cast<std::int64_t>(std::llround(params_.max_age_s * kNsPerS));
  auto endOf = [&](std::size_t i) {
    return i < n_lidars ? lidars_[i].end_ns : cameras_[i - n_lidars].stamp_ns;
  };
  auto hasData = [&](std::size_t i) {
    return i < n_lidars ? lidars_[i].has : cameras_[i - n_lidars].has;
  };

  // One output per new revolution (per new image when there are no lidars).
  bool fresh_trigger = false;
  std::int64_t out_ns = std::numeric_limits<std::int64_t>::min();
  for (std::size_t i = 0; i < n_inputs; ++i) {
    if (!hasData(i) || now_ns - endOf(i) > max_age_ns) continue;
    const bool is_trigger = n_lidars > 0 ? i < n_lidars : true;
    if (!is_trigger) continue;
    const bool merged = i < n_lidars ? lidars_[i].merged : cameras_[i - n_lidars].merged;
    if (!merged) fresh_trigger = true;
    out_ns = std::max(out_ns, endOf(i));
  }
  if (!fresh_trigger) return MergeStatus::kNoInput;

  // The robot's motion: T_odom_base at the output stamp, and whether odometry reaches it.
  bool have_motion = true;
  std::int64_t motion_limit_ns = std::numeric_limits<std::int64_t>::max();
  geometry::Transform3 odom_base_out;
  // Past the newest odometry within max_extrapolation_s: poses continue from `to` at the
  // velocity from `from` (kVelocityWindowNs earlier) to `to`.
  bool extrapolate = false;
  geometry::Transform3 extrapolate_from;
  geometry::Transform3 extrapolate_to;
  if (have_motion) {
    const auto latest = tf.latestCommonTime(params_.odom_frame, params_.base_frame);
    if (!latest.ok()) {
      have_motion = false;
      ++counters_.no_motion;
    } else if (latest.value().count() != 0) {  // 0: all static, no motion to follow
      motion_limit_ns = latest.value().count();
      if (out_ns > motion_limit_ns) {
        const bool within_extrapolation =
            static_cast<double>(out_ns - motion_limit_ns) <= params_.max_extrapolation_s * kNsPerS;
        if (within_extrapolation) {
          const auto before = tf.lookup(params_.odom_frame, params_.base_frame,
                                        tf::TimePoint(motion_limit_ns - kVelocityWindowNs));
          const auto newest =
              tf.lookup(params_.odom_frame, params_.base_frame, tf::TimePoint(motion_limit_ns));
          if (before.ok() && newest.ok()) {
            extrapolate_from = before.value().transform;
            extrapolate_to = newest.value().transform;
            extrapolate = true;
            ++counters_.motion_extrapolated;
          }
        }
        if (!extrapolate) {
          // Not within the bound, or a single odometry sample (no velocity): wait, then clamp.
          if (static_cast<double>(now_ns - out_ns) < params_.transform_wait_s * kNsPerS) {
            ++counters_.not_ready;
            return MergeStatus::kNotReady;
          }
          ++counters_.motion_clamped;
        }
      }
    }
  }
  auto motionAt = [&](std::int64_t t_ns) -> tf::Result<geometry::Transform3> {
    if (extrapolate && t_ns > motion_limit_ns) {
      const double ratio = static_cast<double>(t_ns - motion_limit_ns + kVelocityWindowNs) /
                           static_cast<double>(kVelocityWindowNs);
      return geometry::interpolate(extrapolate_from, extrapolate_to, ratio);
    }
    const auto r = tf.lookup(params_.odom_frame, params_.base_frame,
                             tf::TimePoint(std::min(t_ns, motion_limit_ns)));
    if (!r.ok()) return r.error();
    return r.value().transform;
  };
  if (have_motion) {
    const auto r = motionAt(out_ns);
    if (!r.ok()) {
      have_motion = false;
      ++counters_.no_motion;
    } else {
      odom_base_out = r.value();
    }
  }
  const geometry::Transform3 base_out_odom = odom_base_out.inverse();
  // base(t_out) <- base(t): identity without motion.
  auto relative = [&](std::int64_t t_ns, std::string& error) -> std::optional<Eigen::Isometry3d> {
    if (!have_motion) return Eigen::Isometry3d::Identity();
    const auto r = motionAt(t_ns);
    if (!r.ok()) {
      error = r.error().message;
      return std::nullopt;
    }
    return (base_out_odom * r.value()).toIsometry();
  };

  out.inputs.resize(n_inputs);
  out.points.clear();
  out.deskewed = have_motion;
  std::fill(bin_free_.begin(), bin_free_.end(), 0);
  std::fill(bin_range_.begin(), bin_range_.end(), std::numeric_limits<float>::infinity());
  const auto out_max = static_cast<float>(params_.output_range_max_m);
  auto addReturn = [&](const Eigen::Vector3d& p, double half_width_m) {
    out.points.push_back(
        {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
    const auto r = static_cast<float>(std::hypot(p.x(), p.y()));
    if (r > out_max) {  // beyond what the output can say: free up to it
      forBins(p.x(), p.y(), half_width_m, [&](std::size_t b) { bin_free_[b] = 1; });
      return;
    }
    if (half_width_m <= 0.0) {
      auto& slot = bin_range_[static_cast<std::size_t>(binOf(p.x(), p.y()))];
      slot = std::min(slot, r);
      return;
    }
    forBins(p.x(), p.y(), half_width_m,
            [&](std::size_t b) { bin_range_[b] = std::min(bin_range_[b], r); });
  };

  std::vector<PlaneMap>& knots = knots_;
  const bool per_ray = params_.deskew && have_motion;
  for (std::size_t i = 0; i < n_inputs; ++i) {
    InputReport& report = out.inputs[i];
    report.frame_id = std::string(inputFrame(i));
    report.detail.clear();
    InputCounters& c = input_counters_[i];
    if (!hasData(i)) {
      report.status = InputStatus::kMissing;
      report.age_s = std::numeric_limits<double>::infinity();
      continue;
    }
    report.age_s = static_cast<double>(now_ns - endOf(i)) / kNsPerS;
    if (now_ns - endOf(i) > max_age_ns) {
      report.status = InputStatus::kStale;
      ++c.stale;
      continue;
    }
    if (i < n_lidars) {
      LidarState& s = lidars_[i];
      const auto mount =
          tf.lookup(params_.base_frame, params_.lidars[i].frame_id, tf::TimePoint(s.stamp_ns));
      if (!mount.ok()) {
        report.status = InputStatus::kNoTransform;
        report.detail = mount.error().message;
        ++c.no_transform;
        continue;
      }
      const Eigen::Isometry3d base_lidar = mount.value().transform.toIsometry();
      // Knots every deskew_step_s over the rays' span (either sign of time_increment).
      const std::int64_t step_ns = std::llround(params_.deskew_step_s * kNsPerS);
      const std::int64_t span_ns = s.end_ns - s.first_ns;
      const std::size_t n_knots =
          per_ray && span_ns > 0 ? static_cast<std::size_t>((span_ns + step_ns - 1) / step_ns) + 1
                                 : 1;
      knots.clear();
      bool ok = true;
      for (std::size_t k = 0; k < n_knots && ok; ++k) {
        const std::int64_t t =
            per_ray ? std::min(s.first_ns + static_cast<std::int64_t>(k) * step_ns, s.end_ns)
                    : s.end_ns;
        const auto rel = relative(t, report.detail);
        if (!rel) {
          ok = false;
          break;
        }
        const Eigen::Isometry3d m = *rel * base_lidar;
        knots.push_back({m.linear().leftCols<2>(), m.translation()});
      }
      if (!ok) {
        report.status = InputStatus::kNoTransform;
        ++c.no_transform;
        continue;
      }
      const double first_off_s = static_cast<double>(s.first_ns - s.stamp_ns) / kNsPerS;
      const double inv_step = 1.0 / params_.deskew_step_s;
      const double span_s = static_cast<double>(span_ns) / kNsPerS;
      for (const Ray& ray : s.rays) {
        Eigen::Vector3d p;
        if (knots.size() == 1) {
          p = applyPlane(knots[0].linear, knots[0].offset, ray.x, ray.y);
        } else {
          // Between two knots the pose moves by at most deskew_step_s of motion: interpolating
          // the two placed points is within a chord of the slerp (0.04 mm at 3 m, 1 rad/s).
          const double t_s = static_cast<double>(ray.dt_s) - first_off_s;  // from first_ns
          const auto k =
              std::min(static_cast<std::size_t>(std::max(0.0, t_s * inv_step)), knots.size() - 2);
          const double t0_s = static_cast<double>(k) * params_.deskew_step_s;
          const double t1_s = std::min(t0_s + params_.deskew_step_s, span_s);
          const double w = std::clamp((t_s - t0_s) / std::max(t1_s - t0_s, 1e-9), 0.0, 1.0);
          p = applyPlane(knots[k].linear, knots[k].offset, ray.x, ray.y) * (1.0 - w) +
              applyPlane(knots[k + 1].linear, knots[k + 1].offset, ray.x, ray.y) * w;
        }
        if (ray.is_return) {
          addReturn(p, ray.half_width_m);
        } else {
          // Free ray: the bins its range_max end falls in may clear.
          forBins(p.x(), p.y(), ray.half_width_m, [&](std::size_t b) { bin_free_[b] = 1; });
        }
      }
      s.merged = true;
      report.status = InputStatus::kUsed;
      continue;
    }
    CameraState& s = cameras_[i - n_lidars];
    const auto& frame = params_.camera_frames[i - n_lidars];
    const auto mount = tf.lookup(params_.base_frame, frame, tf::TimePoint(s.stamp_ns));
    const auto rel = mount.ok() ? relative(s.stamp_ns, report.detail) : std::nullopt;
    if (!mount.ok() || !rel) {
      if (!mount.ok()) report.detail = mount.error().message;
      report.status = InputStatus::kNoTransform;
      ++c.no_transform;
      continue;
    }
    const Eigen::Isometry3d base_cam = mount.value().transform.toIsometry();
    const Eigen::Isometry3d out_cam = *rel * base_cam;
    const Eigen::Matrix3d rz = base_cam.linear();
    const Eigen::Vector3d tz = base_cam.translation();
    std::uint64_t out_of_band = 0;
    for (const Point3f& q : s.points) {
      const Eigen::Vector3d pc(q.x, q.y, q.z);
      // Height above the floor at capture: base_footprint z at the image's own time.
      const double z = rz.row(2).dot(pc) + tz.z();
      if (z < params_.depth_min_height_m || z > params_.depth_max_height_m) {
        ++out_of_band;
        continue;
      }
      addReturn(out_cam * pc, 0.0);  // dense: one bin per point
    }
    if (!s.counted) c.pixels_out_of_band += out_of_band;
    s.counted = true;
    s.merged = true;
    report.status = InputStatus::kUsed;
  }

  geometry::LaserScanData& scan = out.scan;
  scan.frame_id = params_.base_frame;
  scan.stamp_ns = out_ns;
  // Bin b covers [-pi + b inc, -pi + (b + 1) inc): ray b of the LaserScan (angle_min + b inc)
  // is its centre.
  scan.angle_increment_rad = kTwoPi / static_cast<double>(bins_);
  scan.angle_min_rad = -kPi + 0.5 * scan.angle_increment_rad;
  scan.angle_max_rad =
      scan.angle_min_rad + static_cast<double>(bins_ - 1) * scan.angle_increment_rad;
  scan.time_increment_s = 0.0;  // every bin is at the output stamp (de-skewed)
  scan.scan_time_s = 0.0;
  for (const auto& l : lidars_)
    scan.scan_time_s = std::max(scan.scan_time_s, l.scan_time_s);
  scan.range_min_m = params_.output_range_min_m;
  scan.range_max_m = params_.output_range_max_m;
  scan.ranges_m.resize(bins_);
  scan.intensities.clear();
  for (std::size_t b = 0; b < bins_; ++b) {
    const float r = bin_range_[b];
    if (std::isfinite(r)) {
      scan.ranges_m[b] = r;
    } else {
      scan.ranges_m[b] = bin_free_[b] != 0 ? std::numeric_limits<float>::infinity()
                                           : std::numeric_limits<float>::quiet_NaN();
    }
  }
  ++counters_.merges;
  last_output_ns_ = out_ns;
  return MergeStatus::kOk;
}

}  // namespace amr::fusion
