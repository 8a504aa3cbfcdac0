#include "amr/control/track_gate.hpp"

#include <algorithm>
#include <cmath>

#include "amr/control/controller.hpp"
#include "validation.hpp"

namespace amr::control {
using detail::checked;
using detail::nonNegative;
using detail::positive;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxZones = 8;
constexpr double kZoneMergeDistanceM = 0.6;   // a crosser this near a zone's centre refreshes it
constexpr double kZoneLineHalfLengthM = 3.0;  // a zone: the crosser's line, this far each side

struct Interval {
  double lo = kInf;
  double hi = -kInf;
  bool empty() const { return lo > hi; }
  void unite(const Interval& o) {
    if (o.empty()) return;
    lo = std::min(lo, o.lo);
    hi = std::max(hi, o.hi);
  }
};

// |a + b t| <= h.
Interval slab(double a, double b, double h) {
  if (std::abs(b) < 1e-12) return std::abs(a) <= h ? Interval{-kInf, kInf} : Interval{};
  double t0 = (-h - a) / b;
  double t1 = (h - a) / b;
  if (t0 > t1) std::swap(t0, t1);
  return {t0, t1};
}

// |(a, c) + (b, d) t| <= r.
Interval disc(double a, double b, double c, double d, double r) {
  const double qa = b * b + d * d;
  const double qb = a * b + c * d;
  const double qc = a * a + c * c - r * r;
  if (qa < 1e-12) return qc <= 0.0 ? Interval{-kInf, kInf} : Interval{};
  const double discriminant = qb * qb - qa * qc;
  if (discriminant < 0.0) return {};
  const double root = std::sqrt(discriminant);
  return {(-qb - root) / qa, (-qb + root) / qa};
}

// When q0 + v t is within r of the path's section at p: the segment p +- half_width n across the
// path (tangent tau, normal n). The capsule is convex, so this is one interval: its rectangle
// part and its two end discs, united.
Interval sectionInterval(const Eigen::Vector2d& q0, const Eigen::Vector2d& v,
                         const Eigen::Vector2d& p, const Eigen::Vector2d& tau, double half_width,
                         double r) {
  const Eigen::Vector2d n(-tau.y(), tau.x());
  const Eigen::Vector2d rel = q0 - p;
  const double a = rel.dot(tau);
  const double b = v.dot(tau);
  const double c = rel.dot(n);
  const double d = v.dot(n);
  Interval out;
  const Interval along = slab(a, b, r);
  const Interval across = slab(c, d, half_width);
  const Interval rect{std::max(along.lo, across.lo), std::min(along.hi, across.hi)};
  out.unite(rect);
  out.unite(disc(a, b, c - half_width, d, r));
  out.unite(disc(a, b, c + half_width, d, r));
  return out;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

std::vector<std::string> CrossingParams::validate() const {
  std::vector<std::string> errors;
  positive(errors, horizon_s, "crossing.horizon_s");
  positive(errors, lookahead_m, "crossing.lookahead_m");
  positive(errors, step_m, "crossing.step_m");
  nonNegative(errors, min_speed_mps, "crossing.min_speed_mps");
  if (!(min_crossing_angle_rad >= 0.0 && min_crossing_angle_rad <= M_PI / 2)) {
    errors.emplace_back("crossing.min_crossing_angle_rad must be in [0, pi/2]");
  }
  nonNegative(errors, straighten_m, "crossing.straighten_m");
  nonNegative(errors, track_latency_s, "crossing.track_latency_s");
  nonNegative(errors, margin_m, "crossing.margin_m");
  nonNegative(errors, time_margin_s, "crossing.time_margin_s");
  nonNegative(errors, stop_margin_m, "crossing.stop_margin_m");
  positive(errors, go_accel_mps2, "crossing.go_accel_mps2");
  positive(errors, decel_mps2, "crossing.decel_mps2");
  nonNegative(errors, zone_memory_s, "crossing.zone_memory_s");
  nonNegative(errors, entry_window_s, "crossing.entry_window_s");
  if (std::isfinite(step_m) && std::isfinite(lookahead_m) && step_m > 0.0 &&
      lookahead_m / step_m > 2000.0) {
    errors.emplace_back("crossing.lookahead_m / step_m must be <= 2000");
  }
  return errors;
}

TrackGate::TrackGate(CrossingParams params, std::span<const Eigen::Vector2d> footprint,
                     double max_speed_mps, double accel_mps2)
    : params_(checked(params, "crossing parameters")),
      max_speed_mps_(max_speed_mps),
      accel_mps2_(std::min(accel_mps2, params_.go_accel_mps2)),
      brake_mps2_(accel_mps2) {
  if (footprint.empty() || !(max_speed_mps > 0.0) || !(accel_mps2 > 0.0)) {
    throw std::invalid_argument("TrackGate: a footprint, max speed > 0 and accel > 0 are needed");
  }
  for (const Eigen::Vector2d& v : footprint) {
    front_m_ = std::max(front_m_, v.x());
    back_m_ = std::max(back_m_, -v.x());
    half_width_m_ = std::max(half_width_m_, std::abs(v.y()));
  }
  zones_.reserve(kMaxZones);
}

void TrackGate::reset() {
  zones_.clear();
}

double TrackGate::goTime(double distance_m, double v0_mps) const {
  if (!(distance_m > 0.0)) return 0.0;
  const double v0 = std::clamp(v0_mps, 0.0, max_speed_mps_);
  const double accel_distance = (max_speed_mps_ * max_speed_mps_ - v0 * v0) / (2.0 * accel_mps2_);
  if (distance_m <= accel_distance) {
    return (std::sqrt(v0 * v0 + 2.0 * accel_mps2_ * distance_m) - v0) / accel_mps2_;
  }
  return (max_speed_mps_ - v0) / accel_mps2_ + (distance_m - accel_distance) / max_speed_mps_;
}

GateResult TrackGate::update(double dt_s, std::span<const Eigen::Vector2d> path,
                             std::size_t last_segment, const Eigen::Vector2d& robot_m,
                             const Eigen::Vector2d& velocity_mps,
                             std::span<const Obstacle> tracks) {
  const CrossingParams& p = params_;
  if (std::isfinite(dt_s) && dt_s > 0.0) time_s_ += dt_s;
  std::erase_if(zones_, [&](const Zone& z) { return time_s_ - z.last_seen_s > p.zone_memory_s; });
  GateResult result;
  result.zones = zones_.size();
  if (!p.enabled || path.size() < 2 || !robot_m.allFinite()) return result;

  // Arc lengths, and the robot projected on the path up to the local goal's segment.
  cumulative_m_.resize(path.size());
  cumulative_m_[0] = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    cumulative_m_[i] = cumulative_m_[i - 1] + (path[i] - path[i - 1]).norm();
  }
  const double length_m = cumulative_m_.back();
  const std::size_t last = std::min(last_segment, path.size() - 2);
  double s0 = 0.0;
  double best = kInf;
  Eigen::Vector2d tangent0 = Eigen::Vector2d::UnitX();
  Eigen::Vector2d foot = robot_m;  // the robot's projection on the path
  for (std::size_t i = 0; i <= last; ++i) {
    const Eigen::Vector2d d = path[i + 1] - path[i];
    const double len2 = d.squaredNorm();
    if (len2 < 1e-18) continue;
    const double t = std::clamp((robot_m - path[i]).dot(d) / len2, 0.0, 1.0);
    const double dist2 = (path[i] + t * d - robot_m).squaredNorm();
    if (dist2 < best) {
      best = dist2;
      s0 = cumulative_m_[i] + t * std::sqrt(len2);
      foot = path[i] + t * d;
      tangent0 = d / std::sqrt(len2);
    }
  }
  // Straightened: the line from the robot towards the path's point straighten_m ahead (the
  // planner's path swings around the marks a crosser leaves in the costmap, and the strips and
  // zones with it). Else the band swept along the path is widened by the robot's distance from
  // it, so that it covers the footprint where it is.
  bool straight = false;
  Eigen::Vector2d direction = tangent0;
  if (p.straighten_m > 0.0) {
    const double target_arc = std::min(length_m, s0 + p.straighten_m);
    std::size_t i = 0;
    while (i + 2 < path.size() && cumulative_m_[i + 1] < target_arc)
      ++i;
    const double seg_len = cumulative_m_[i + 1] - cumulative_m_[i];
    const double t =
        seg_len > 1e-9 ? std::clamp((target_arc - cumulative_m_[i]) / seg_len, 0.0, 1.0) : 0.0;
    // From the robot's projection: parallel to the path, not back to it (a robot waiting off
    // the centre line, on the side the crossers go to, has the longer window).
    const Eigen::Vector2d chord = path[i] + t * (path[i + 1] - path[i]) - foot;
    if (chord.norm() > 0.1) {
      straight = true;
      direction = chord.normalized();
      tangent0 = direction;
    }
  }
  const double v0 = std::max(0.0, velocity_mps.dot(tangent0));
  const double half_width = half_width_m_ + (straight ? 0.0 : std::sqrt(best));

  // Samples on a grid of the path's arc (step_m apart), from the robot's back to the lookahead.
  const double first = std::max(0.0, std::floor((s0 - back_m_) / p.step_m) * p.step_m);
  const double end = std::min(length_m, s0 + front_m_ + p.lookahead_m);
  std::size_t count = 0;
  std::size_t segment = 0;
  for (double arc = first; arc <= end + 1e-9; arc = first + static_cast<double>(count) * p.step_m) {
    while (segment + 2 < path.size() && cumulative_m_[segment + 1] < arc)
      ++segment;
    const double seg_len = cumulative_m_[segment + 1] - cumulative_m_[segment];
    if (count >= samples_.size()) samples_.resize(count + 1);
    Sample& s = samples_[count];
    s.arc_m = arc;
    const Eigen::Vector2d d = path[segment + 1] - path[segment];
    if (straight) {
      s.tangent = direction;
      s.point_m = robot_m + (arc - s0) * direction;
    } else if (seg_len > 1e-9) {
      s.tangent = d / seg_len;
      s.point_m =
          path[segment] + std::clamp((arc - cumulative_m_[segment]) / seg_len, 0.0, 1.0) * d;
    } else {
      s.point_m = path[segment];
    }
    s.occupied = false;
    s.conflict = false;
    ++count;
  }
  const double min_sin = std::sin(p.min_crossing_angle_rad);
  const auto crosses = [&](const Obstacle& track, const Sample& s) {
    const double speed = track.velocity_mps.norm();
    return speed >= p.min_speed_mps && speed > 1e-9 &&
           std::abs(cross(track.velocity_mps / speed, s.tangent)) >= min_sin;
  };
  const auto interval = [&](const Obstacle& track, const Sample& s) {
    return sectionInterval(track.position_m + p.track_latency_s * track.velocity_mps,
                           track.velocity_mps, s.point_m, s.tangent, half_width,
                           track.radius_m + p.margin_m);
  };

  // Occupancy and conflicts with the go-profile; a crosser in a strip now marks a zone.
  for (const Obstacle& track : tracks) {
    bool in_strip_now = false;
    const Sample* where = nullptr;
    for (std::size_t k = 0; k < count; ++k) {
      Sample& s = samples_[k];
      if (!crosses(track, s)) continue;
      const Interval occ = interval(track, s);
      if (occ.empty() || occ.hi < 0.0 || occ.lo > p.horizon_s) continue;
      s.occupied = true;
      const double enter = goTime(s.arc_m - s0 - front_m_, v0);
      const double leave = goTime(s.arc_m - s0 + back_m_, v0);
      if (occ.lo <= leave + p.time_margin_s && occ.hi >= enter - p.time_margin_s) {
        s.conflict = true;
        result.crosser_heading = track.velocity_mps.normalized();
      }
      if (occ.lo <= 0.0 && !in_strip_now) {
        in_strip_now = true;
        where = &s;
      }
    }
    if (!in_strip_now) continue;
    const Eigen::Vector2d& v = track.velocity_mps;
    const double t_closest = -(track.position_m - where->point_m).dot(v) / v.squaredNorm();
    const Eigen::Vector2d centre = track.position_m + t_closest * v;
    Zone* zone = nullptr;
    for (Zone& z : zones_) {
      if ((z.centre_m - centre).norm() < kZoneMergeDistanceM) zone = &z;
    }
    if (zone == nullptr) {
      if (zones_.size() == kMaxZones) {
        zones_.erase(std::min_element(
            zones_.begin(), zones_.end(),
            [](const Zone& a, const Zone& b) { return a.last_seen_s < b.last_seen_s; }));
      }
      zone = &zones_.emplace_back();
    }
    zone->centre_m = centre;
    zone->direction = v.normalized();
    zone->radius_m = track.radius_m;
    zone->last_seen_s = time_s_;
  }
  result.zones = zones_.size();

  double cap = kInf;
  double stop_arc = std::numeric_limits<double>::quiet_NaN();
  const double body_lo = s0 - back_m_;
  const double body_hi = s0 + front_m_;
  const auto capBefore = [&](double strip_start_m) {
    // Front stop_margin_m before the last free sample; unless braking cannot stop short of the
    // strip (then it goes on: never stop inside).
    const double free_m = strip_start_m - p.step_m - body_hi;
    if (v0 * v0 > 2.0 * brake_mps2_ * std::max(0.0, free_m)) {
      result.inside = true;
      return;
    }
    const double target = strip_start_m - p.step_m - p.stop_margin_m - front_m_;
    const double v = std::sqrt(2.0 * p.decel_mps2 * std::max(0.0, target - s0));
    if (v < cap) {
      cap = v;
      stop_arc = target;
    }
  };

  // Where the robot heads while it crosses: the path's point past the strip (the path's
  // direction at the robot may point sideways, back to the centre line).
  double through_arc = -kInf;
  const auto through = [&](double strip_end_m) {
    through_arc = std::max(through_arc, strip_end_m + back_m_ + p.step_m);
  };
  // The first conflict ahead: stop before its strip, or go on when the body is already in it.
  for (std::size_t k = 0; k < count; ++k) {
    if (!samples_[k].conflict || samples_[k].arc_m < body_lo) continue;
    std::size_t a = k;
    while (a > 0 && samples_[a - 1].occupied)
      --a;
    std::size_t b = k;
    while (b + 1 < count && samples_[b + 1].occupied)
      ++b;
    if (samples_[a].arc_m - p.step_m <= body_hi) {
      result.inside = true;
      through(samples_[b].arc_m);
    } else {
      capBefore(samples_[a].arc_m);
    }
    break;
  }

  // Crossing zones: their strip on this path; the departure of the crossers through it.
  bool crossing = false;
  for (Zone& z : zones_) {
    const double r = z.radius_m + p.margin_m;
    double za = kInf;
    double zb = -kInf;
    for (std::size_t k = 0; k < count; ++k) {
      const Sample& s = samples_[k];
      const Interval on_line =
          sectionInterval(z.centre_m, z.direction, s.point_m, s.tangent, half_width, r);
      if (on_line.empty() || on_line.hi < -kZoneLineHalfLengthM ||
          on_line.lo > kZoneLineHalfLengthM) {
        continue;
      }
      za = std::min(za, s.arc_m);
      zb = std::max(zb, s.arc_m);
    }
    if (za > zb) continue;  // not on the path ahead
    // The latest estimate replaces the earlier ones: a new track's speed is often short (the
    // person at 0.7 m/s instead of 1), which put the departure late.
    double departure = -kInf;
    for (const Obstacle& track : tracks) {
      Interval occ;
      for (std::size_t k = 0; k < count; ++k) {
        const Sample& s = samples_[k];
        if (s.arc_m < za || s.arc_m > zb || !crosses(track, s)) continue;
        occ.unite(interval(track, s));
      }
      if (!occ.empty() && occ.lo <= 0.0 && std::isfinite(occ.hi)) {
        departure = std::max(departure, time_s_ + occ.hi);
      }
    }
    if (std::isfinite(departure)) z.last_departure_s = departure;
    if (za - p.step_m <= body_hi && zb + p.step_m >= body_lo) {  // in it: go on
      crossing = true;
      through(zb);
      continue;
    }
    if (za < body_lo) continue;  // behind
    const double arrive = time_s_ + goTime(za - p.step_m - body_hi, v0);
    if (arrive > z.last_departure_s + p.entry_window_s) {
      capBefore(za);
      result.crosser_heading = z.direction;
    } else {
      crossing = true;
      through(zb);
    }
  }

  result.speed_cap_mps = cap;
  result.stop_arc_m = stop_arc;
  result.yielding = cap < max_speed_mps_;
  result.tangent = tangent0;
  if (std::isfinite(through_arc) && count > 0) {
    const auto k = static_cast<std::size_t>(std::clamp(std::round((through_arc - first) / p.step_m),
                                                       0.0, static_cast<double>(count - 1)));
    const Eigen::Vector2d chord = samples_[k].point_m - robot_m;
    if (!straight && chord.norm() > 0.05) result.tangent = chord.normalized();
  }
  if (result.yielding) {
    result.drive_speed_mps = cap;
  } else if (result.inside || crossing) {
    result.drive_speed_mps = max_speed_mps_;
  }
  return result;
}

}  // namespace amr::control
