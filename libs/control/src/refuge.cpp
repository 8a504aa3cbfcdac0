#include "amr/control/refuge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "amr/geometry/angles.hpp"
#include "validation.hpp"

namespace amr::control {
using detail::nonNegative;
using detail::positive;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector2d perpendicular(const Eigen::Vector2d& v) {
  return {-v.y(), v.x()};
}

// Distance from p to the segment a-b, and where along it (0..1).
double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       double& t) {
  const Eigen::Vector2d d = b - a;
  const double n2 = d.squaredNorm();
  t = n2 > 1e-18 ? std::clamp((p - a).dot(d) / n2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

}  // namespace

std::string_view toString(RefugeState state) {
  switch (state) {
    case RefugeState::kIdle:
      return "idle";
    case RefugeState::kApproach:
      return "approach";
    case RefugeState::kHold:
      return "hold";
    case RefugeState::kLeave:
      return "leave";
    case RefugeState::kNone:
      return "none";
  }
  return "unknown";
}

std::vector<std::string> RefugeParams::validate() const {
  std::vector<std::string> errors;
  positive(errors, trigger_distance_m, "refuge.trigger_distance_m");
  if (!(head_on_cos > 0.0 && head_on_cos <= 1.0)) {
    errors.emplace_back("refuge.head_on_cos must be in (0, 1]");
  }
  nonNegative(errors, lane_margin_m, "refuge.lane_margin_m");
  nonNegative(errors, static_margin_m, "refuge.static_margin_m");
  nonNegative(errors, search_ahead_m, "refuge.search_ahead_m");
  nonNegative(errors, search_behind_m, "refuge.search_behind_m");
  positive(errors, max_lateral_m, "refuge.max_lateral_m");
  positive(errors, along_step_m, "refuge.along_step_m");
  positive(errors, lateral_step_m, "refuge.lateral_step_m");
  if (along_step_m > 0.0 && (search_ahead_m + search_behind_m) / along_step_m > 1000.0) {
    errors.emplace_back("refuge: at most 1000 steps along the path");
  }
  if (lateral_step_m > 0.0 && max_lateral_m / lateral_step_m > 200.0) {
    errors.emplace_back("refuge: at most 200 lateral steps each side");
  }
  positive(errors, planning_speed_mps, "refuge.planning_speed_mps");
  nonNegative(errors, time_margin_s, "refuge.time_margin_s");
  nonNegative(errors, sweep_margin_m, "refuge.sweep_margin_m");
  nonNegative(errors, robust_cap_m, "refuge.robust_cap_m");
  nonNegative(errors, lane_preference_m, "refuge.lane_preference_m");
  nonNegative(errors, pass_margin_m, "refuge.pass_margin_m");
  positive(errors, lost_timeout_s, "refuge.lost_timeout_s");
  nonNegative(errors, lane_clear_distance_m, "refuge.lane_clear_distance_m");
  positive(errors, max_hold_s, "refuge.max_hold_s");
  nonNegative(errors, track_points_radius_m, "refuge.track_points_radius_m");
  return errors;
}

RefugePlanner::RefugePlanner(RefugeParams params, const std::vector<Eigen::Vector2d>& footprint)
    : params_(detail::checked(params, "refuge parameters")), footprint_(footprint) {}

void RefugePlanner::setPath(std::span<const Eigen::Vector2d> path) {
  path_.assign(path.begin(), path.end());
  arc_.resize(path_.size());
  double s = 0.0;
  for (std::size_t i = 0; i < path_.size(); ++i) {
    if (i > 0) s += (path_[i] - path_[i - 1]).norm();
    arc_[i] = s;
  }
}

void RefugePlanner::reset() {
  out_ = RefugeOutput{};
  lost_s_ = 0.0;
}

RefugePlanner::Projection RefugePlanner::project(const Eigen::Vector2d& point) const {
  Projection best;
  double best_d = kInf;
  for (std::size_t i = 0; i + 1 < path_.size(); ++i) {
    double t = 0.0;
    const double d = segmentDistance(point, path_[i], path_[i + 1], t);
    if (d < best_d) {
      best_d = d;
      best.arc_m = arc_[i] + t * (arc_[i + 1] - arc_[i]);
      best.point_m = path_[i] + t * (path_[i + 1] - path_[i]);
    }
  }
  best.tangent = at(best.arc_m).tangent;
  return best;
}

RefugePlanner::Projection RefugePlanner::at(double arc_m) const {
  const auto point = [this](double s) -> Eigen::Vector2d {
    s = std::clamp(s, 0.0, arc_.back());
    const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
    const auto i = static_cast<std::size_t>(
        std::clamp<std::ptrdiff_t>(it - arc_.begin() - 1, 0, std::ssize(arc_) - 2));
    const double len = arc_[i + 1] - arc_[i];
    const double t = len > 1e-12 ? (s - arc_[i]) / len : 0.0;
    return path_[i] + t * (path_[i + 1] - path_[i]);
  };
  Projection p;
  p.arc_m = std::clamp(arc_m, 0.0, arc_.back());
  p.point_m = point(p.arc_m);
  // The chord over +-0.5 m: a smoothed direction (the planner's path has corners).
  const Eigen::Vector2d chord = point(p.arc_m + 0.5) - point(p.arc_m - 0.5);
  p.tangent = chord.norm() > 1e-9 ? Eigen::Vector2d(chord.normalized()) : Eigen::Vector2d::UnitX();
  return p;
}

bool RefugePlanner::findThreat(const geometry::Pose2& pose, std::span<const RefugeTrack> tracks,
                               Threat& threat) const {
  const Eigen::Vector2d robot = pose.translation();
  const Projection pr = project(robot);
  const Eigen::Matrix2d rotation = pose.rotation();
  double nearest = kInf;
  for (const RefugeTrack& track : tracks) {
    const double speed = track.velocity_mps.norm();
    if (!(speed > 1e-3)) continue;
    const Projection pt = project(track.position_m);
    const double ahead = pt.arc_m - pr.arc_m;
    if (ahead <= 0.0 || ahead > params_.trigger_distance_m || ahead >= nearest) continue;
    // The way it comes: the path's chord from the robot towards it (its velocity's direction
    // wanders by degrees, a quarter metre 5 m ahead; the corridor it comes along does not), and
    // short of it by 2.5 m, where the planner's path bends round it (a 7 degree tilt otherwise).
    const double end = std::max(pr.arc_m + 1.0, pt.arc_m - 2.5);
    const Eigen::Vector2d chord = at(std::min(end, pt.arc_m)).point_m - pr.point_m;
    const Eigen::Vector2d along =
        chord.norm() > 0.5 ? Eigen::Vector2d(chord.normalized()) : pt.tangent;
    if (-track.velocity_mps.dot(along) < params_.head_on_cos * speed) continue;
    // Its lane meets the footprint's (as the robot follows the path).
    const Eigen::Vector2d normal = perpendicular(along);
    double half_width = 0.0;
    for (const Eigen::Vector2d& v : footprint_.polygon())
      half_width = std::max(half_width, std::abs((rotation * v).dot(normal)));
    const double lateral = std::abs((track.position_m - pt.point_m).dot(normal));
    if (lateral > half_width + track.radius_m + params_.lane_margin_m) continue;
    nearest = ahead;
    threat.position_m = track.position_m;
    threat.velocity_mps = track.velocity_mps;
    threat.radius_m = track.radius_m;
    threat.along = along;
  }
  return std::isfinite(nearest);
}

void RefugePlanner::collectStatic(std::span<const Eigen::Vector2d> points,
                                  std::span<const RefugeTrack> tracks) {
  static_.clear();
  for (const Eigen::Vector2d& p : points) {
    bool moving = false;
    for (const RefugeTrack& t : tracks) {
      const double r = t.radius_m + params_.track_points_radius_m;
      if ((p - t.position_m).squaredNorm() < r * r) moving = true;
    }
    if (out_.active()) {
      const double r = threat_.radius_m + params_.track_points_radius_m;
      if ((p - threat_.position_m).squaredNorm() < r * r) moving = true;
    }
    if (!moving) static_.push_back(p);
  }
}

bool RefugePlanner::passable(const geometry::Pose2& pose, const Threat& threat) const {
  const Eigen::Vector2d robot = pose.translation();
  const Eigen::Matrix2d rotation = pose.rotation();
  const Eigen::Vector2d normal = perpendicular(threat.along);
  double half_width = 0.0;
  for (const Eigen::Vector2d& v : footprint_.polygon())
    half_width = std::max(half_width, std::abs((rotation * v).dot(normal)));
  const double reach = (threat.position_m - robot).dot(threat.along);
  const double cap = params_.max_lateral_m + 1.0;
  double free_left = cap;
  double free_right = cap;
  for (const Eigen::Vector2d& p : static_) {
    const double a = (p - robot).dot(threat.along);
    if (a < -footprint_.circumscribedRadius() || a > reach) continue;
    const double l = (p - threat.position_m).dot(normal);
    if (l > threat.left_m) free_left = std::min(free_left, l - threat.left_m);
    if (-l > threat.right_m) free_right = std::min(free_right, -l - threat.right_m);
  }
  const double needed = 2.0 * half_width + params_.lane_margin_m + params_.static_margin_m;
  return std::max(free_left, free_right) >= needed;
}

double RefugePlanner::staticClearance(const Eigen::Vector2d& centre,
                                      const Eigen::Matrix2d& rotation, double enough_m) const {
  const double reach = footprint_.circumscribedRadius() + enough_m;
  double best = enough_m;
  for (const Eigen::Vector2d& p : static_) {
    const Eigen::Vector2d d = p - centre;
    if (d.squaredNorm() > reach * reach) continue;
    best = std::min(best, footprint_.query(rotation.transpose() * d).distance_m);
    if (best <= 0.0) break;
  }
  return best;
}

double RefugePlanner::laneClearance(const Eigen::Vector2d& centre, const Eigen::Matrix2d& rotation,
                                    const Threat& threat) const {
  // Beyond the track (it moves away from there): no lane.
  if ((centre - threat.position_m).dot(threat.along) >
      footprint_.circumscribedRadius() + threat.radius_m) {
    return kInf;
  }
  const Eigen::Vector2d normal = perpendicular(threat.along);
  double lo = kInf;
  double hi = -kInf;
  for (const Eigen::Vector2d& v : footprint_.polygon()) {
    const double l = (centre + rotation * v - threat.position_m).dot(normal);
    lo = std::min(lo, l);
    hi = std::max(hi, l);
  }
  if (lo > 0.0) return lo - threat.left_m;
  if (hi < 0.0) return -hi - threat.right_m;
  return -threat.radius_m;  // across the lane's axis
}

bool RefugePlanner::sweepFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                              const Eigen::Matrix2d& rotation) const {
  const double length = (to - from).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / 0.05)));
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector2d c = from + (to - from) * (static_cast<double>(k) / steps);
    if (staticClearance(c, rotation, params_.sweep_margin_m) < params_.sweep_margin_m) {
      return false;
    }
  }
  return true;
}

bool RefugePlanner::discFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const {
  const double r = footprint_.circumscribedRadius() + params_.sweep_margin_m;
  for (const Eigen::Vector2d& p : static_) {
    double t = 0.0;
    if (segmentDistance(p, from, to, t) < r) return false;
  }
  return true;
}

bool RefugePlanner::seen(const Eigen::Vector2d& robot, const Eigen::Vector2d& centre,
                         const Eigen::Matrix2d& rotation) const {
  // Rays to the centre and to the footprint shrunk by half: a wall between them blocks one;
  // the jambs beside a door the refuge reaches into do not.
  const auto clear = [&](const Eigen::Vector2d& end) {
    for (const Eigen::Vector2d& p : static_) {
      double t = 0.0;
      if (segmentDistance(p, robot, end, t) < params_.sweep_margin_m && t > 0.0 && t < 1.0) {
        return false;
      }
    }
    return true;
  };
  if (!clear(centre)) return false;
  for (const Eigen::Vector2d& v : footprint_.polygon()) {
    if (!clear(centre + rotation * (0.5 * v))) return false;
  }
  return true;
}

bool RefugePlanner::search(const geometry::Pose2& pose, const Threat& threat) {
  const Eigen::Vector2d robot = pose.translation();
  const Projection pr = project(robot);
  const Eigen::Vector2d across = perpendicular(threat.along);
  const double speed = std::max(threat.velocity_mps.norm(), 1e-3);
  // The footprint along the way, at any heading.
  const double half_length = footprint_.circumscribedRadius();
  const double circumscribed = footprint_.circumscribedRadius();
  const double enough = params_.static_margin_m + params_.robust_cap_m;

  candidates_.clear();
  const auto along_steps = static_cast<int>(
      std::floor((params_.search_ahead_m + params_.search_behind_m) / params_.along_step_m));
  const auto lateral_steps =
      static_cast<int>(std::floor(params_.max_lateral_m / params_.lateral_step_m));
  for (int i = 0; i <= along_steps; ++i) {
    const double s = pr.arc_m - params_.search_behind_m + i * params_.along_step_m;
    if (s < 0.0 || s > arc_.back()) continue;
    const Projection ps = at(s);
    const Eigen::Vector2d normal = perpendicular(ps.tangent);
    for (int j = -lateral_steps; j <= lateral_steps; ++j) {
      for (const double turn : {0.0, 0.5 * M_PI, -0.5 * M_PI}) {
        const Eigen::Matrix2d rotation = geometry::Pose2{0.0, 0.0, pose.yaw + turn}.rotation();
        const Eigen::Vector2d c = ps.point_m + (j * params_.lateral_step_m) * normal;
        // On the robot's side of the track only.
        if ((c - threat.position_m).dot(threat.along) > -(circumscribed + threat.radius_m))
          continue;
        const double lane = laneClearance(c, rotation, threat);
        if (lane < params_.lane_margin_m) continue;
        // Reachable: the L-shaped way at the planning speed, time_margin_s before the track's
        // disc gets level with the refuge's footprint.
        const Eigen::Vector2d d = c - robot;
        const double travel = std::abs(d.dot(threat.along)) + std::abs(d.dot(across));
        const double gap =
            (threat.position_m - c).dot(threat.along) - half_length - threat.radius_m;
        const double time_s = travel / params_.planning_speed_mps +
                              std::abs(turn) / params_.planning_turn_rate_radps +
                              params_.time_margin_s;
        if (time_s > gap / speed) continue;
        const double clearance = staticClearance(c, rotation, enough);
        if (clearance < params_.static_margin_m) continue;
        Candidate k;
        k.centre_m = c;
        k.corner_m = robot + threat.along * d.dot(threat.along);
        k.static_m = clearance;
        k.lane_m = lane;
        k.travel_m = travel;
        k.ahead = d.dot(threat.along) >= 0.0;
        k.yaw_rad = pose.yaw + turn;
        // Clearance beyond the margins up to robust_cap_m, then more room from the lane (up to
        // lane_preference_m: the tracker's disc of a box is its silhouette's, a few cm short).
        k.score = std::min({clearance - params_.static_margin_m, lane - params_.lane_margin_m,
                            params_.robust_cap_m}) +
                  std::min(lane - params_.lane_margin_m, params_.lane_preference_m);
        candidates_.push_back(k);
      }
    }
  }
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
    if (a.ahead != b.ahead) return a.ahead;
    if (std::abs(a.score - b.score) > 1e-6) return a.score > b.score;
    return a.travel_m < b.travel_m;
  });
  // The way there and the view: the expensive checks, on the best few.
  constexpr std::size_t kMaxChecked = 64;
  for (std::size_t i = 0; i < candidates_.size() && i < kMaxChecked; ++i) {
    const Candidate& k = candidates_[i];
    const Eigen::Matrix2d rotation = geometry::Pose2{0.0, 0.0, k.yaw_rad}.rotation();
    // The along leg at any heading (the robot turns on the way), the across leg at the refuge's.
    const bool turns = std::abs(k.yaw_rad - pose.yaw) > 1e-6;
    const bool along_free =
        turns ? discFree(robot, k.corner_m) : sweepFree(robot, k.corner_m, pose.rotation());
    if (!along_free || !sweepFree(k.corner_m, k.centre_m, rotation) ||
        !seen(robot, k.centre_m, rotation)) {
      continue;
    }
    if (!out_.active()) {
      home_m_ = robot;
      home_yaw_rad_ = pose.yaw;
    }
    out_.state = RefugeState::kApproach;
    out_.refuge_m = k.centre_m;
    out_.target_m = k.corner_m;
    out_.yaw_rad = k.yaw_rad;
    out_.static_clearance_m = k.static_m;
    out_.lane_clearance_m = k.lane_m;
    corner_m_ = k.corner_m;
    lane_origin_m_ = threat.position_m;
    lane_radius_m_ = threat.radius_m;
    across_leg_ = (k.corner_m - k.centre_m).norm() < 0.15;
    return true;
  }
  return false;
}

void RefugePlanner::measureLane(Threat& threat, std::span<const Eigen::Vector2d> points) const {
  // The tracker's disc is its silhouette's and its centre errs towards the robot's side by a
  // few cm as the box comes closer: the points that move with it say where its faces are.
  const Eigen::Vector2d normal = perpendicular(threat.along);
  const double r = threat.radius_m + params_.track_points_radius_m;
  threat.left_m = threat.radius_m;
  threat.right_m = threat.radius_m;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d d = p - threat.position_m;
    if (d.squaredNorm() > r * r) continue;
    const double l = d.dot(normal);
    threat.left_m = std::max(threat.left_m, l);
    threat.right_m = std::max(threat.right_m, -l);
  }
}

void RefugePlanner::follow(std::span<const RefugeTrack> tracks, double dt_s) {
  const Eigen::Vector2d predicted = threat_.position_m + threat_.velocity_mps * dt_s;
  double best = 1.0 + threat_.velocity_mps.norm() * lost_s_;
  const RefugeTrack* match = nullptr;
  for (const RefugeTrack& t : tracks) {
    const double speed = t.velocity_mps.norm();
    if (-t.velocity_mps.dot(threat_.along) < 0.5 * speed) continue;  // not coming our way
    const double d = (t.position_m - predicted).norm();
    if (d < best) {
      best = d;
      match = &t;
    }
  }
  if (match != nullptr) {
    threat_.position_m = match->position_m;
    threat_.velocity_mps = match->velocity_mps;
    threat_.radius_m = match->radius_m;
    lost_s_ = 0.0;
  } else {
    threat_.position_m = predicted;
    lost_s_ += dt_s;
  }
}

bool RefugePlanner::laneClear(std::span<const Eigen::Vector2d> points) const {
  const Eigen::Vector2d normal = perpendicular(threat_.along);
  const double half = lane_radius_m_ + 0.1;
  const double behind = footprint_.circumscribedRadius() + lane_radius_m_;
  for (const Eigen::Vector2d& p : points) {
    const double a = (p - out_.refuge_m).dot(threat_.along);
    if (a < -behind || a > params_.lane_clear_distance_m) continue;
    if (std::abs((p - lane_origin_m_).dot(normal)) < half) return false;
  }
  return true;
}

Eigen::Vector2d RefugePlanner::leavePoint() const {
  // Beside the refuge on the line the robot came along (turning inside a door niche would
  // sweep the jambs, and the lidars see the way again only once it has turned back).
  return home_m_ + threat_.along * (out_.refuge_m - home_m_).dot(threat_.along);
}

bool RefugePlanner::passed() const {
  return (threat_.position_m - out_.refuge_m).dot(threat_.along) <
         -(footprint_.circumscribedRadius() + threat_.radius_m + params_.pass_margin_m);
}

const RefugeOutput& RefugePlanner::update(const geometry::Pose2& pose,
                                          std::span<const Eigen::Vector2d> points,
                                          std::span<const RefugeTrack> tracks, double dt_s) {
  if (!params_.enabled || path_.size() < 2 || !(dt_s > 0.0)) {
    out_.state = RefugeState::kIdle;
    return out_;
  }
  collectStatic(points, tracks);
  const Eigen::Vector2d robot = pose.translation();
  const Eigen::Matrix2d rotation = geometry::Pose2{0.0, 0.0, out_.yaw_rad}.rotation();
  if (out_.state == RefugeState::kLeave) {
    // Out of the refuge the way the robot came in, then turned back to its heading there
    // (its lidars see along the way again, so the global costmap clears the track's marks before
    // the path is followed), then the path again.
    if ((robot - out_.target_m).norm() < 0.1) out_.yaw_rad = home_yaw_rad_;
    if ((robot - out_.target_m).norm() < 0.15 &&
        std::abs(geometry::angleDifference(pose.yaw, home_yaw_rad_)) < 0.15) {
      out_.state = RefugeState::kIdle;
    }
    return out_;
  }
  if (out_.active()) {
    follow(tracks, dt_s);
    if (lost_s_ == 0.0) measureLane(threat_, points);
    held_s_ += dt_s;
    if (((passed() || lost_s_ > params_.lost_timeout_s) && laneClear(points)) ||
        held_s_ > params_.max_hold_s) {
      out_.target_m = leavePoint();
      out_.state = RefugeState::kLeave;
      return out_;
    }
    // Still good? New points at the refuge, or the lane nearer than thought: choose again.
    const bool blocked = staticClearance(out_.refuge_m, rotation, params_.static_margin_m) <
                         params_.static_margin_m - 0.03;
    const bool in_lane =
        laneClearance(out_.refuge_m, rotation, threat_) < params_.lane_margin_m - 0.05;
    if ((blocked || in_lane) && revalidate_s_ <= 0.0) {
      // A better one from here; none: the refuge stays (leaving it now, with the track close,
      // is the worst choice).
      const RefugeOutput kept = out_;
      const Eigen::Vector2d kept_corner = corner_m_;
      const bool kept_leg = across_leg_;
      if (!search(geometry::Pose2{robot.x(), robot.y(), out_.yaw_rad}, threat_)) {
        out_ = kept;
        corner_m_ = kept_corner;
        across_leg_ = kept_leg;
        revalidate_s_ = 0.5;
      }
    }
    revalidate_s_ -= dt_s;
    if (!across_leg_ && std::abs((robot - corner_m_).dot(threat_.along)) < 0.15) {
      across_leg_ = true;
    }
    out_.target_m = across_leg_ ? out_.refuge_m : corner_m_;
    if ((robot - out_.refuge_m).norm() < 0.1) out_.state = RefugeState::kHold;
    return out_;
  }

  Threat threat;
  if (!findThreat(pose, tracks, threat)) {
    out_.state = RefugeState::kIdle;
    return out_;
  }
  measureLane(threat, points);
  if (passable(pose, threat)) {
    out_.state = RefugeState::kIdle;
    return out_;
  }
  if (out_.state == RefugeState::kNone) {
    retry_s_ -= dt_s;
    if (retry_s_ > 0.0) return out_;
  }
  threat_ = threat;
  lost_s_ = 0.0;
  held_s_ = 0.0;
  if (!search(pose, threat)) {
    out_.state = RefugeState::kNone;
    retry_s_ = 0.5;
  }
  return out_;
}

}  // namespace amr::control
