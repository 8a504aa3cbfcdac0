#include "amr/control/collision_monitor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace amr::control {
namespace {

constexpr int kMaxSteps = 400;

}  // namespace

std::string_view toString(MonitorState state) {
  switch (state) {
    case MonitorState::kPass:
      return "pass";
    case MonitorState::kSlow:
      return "slow";
    case MonitorState::kStop:
      return "stop";
  }
  return "unknown";
}

std::string_view toString(MonitorReason reason) {
  switch (reason) {
    case MonitorReason::kNone:
      return "none";
    case MonitorReason::kCollisionAhead:
      return "collision_ahead";
    case MonitorReason::kSlowZone:
      return "slow_zone";
    case MonitorReason::kStaleData:
      return "stale_data";
    case MonitorReason::kInvalidCommand:
      return "invalid_command";
  }
  return "unknown";
}

std::vector<std::string> CollisionMonitorParams::validate() const {
  std::vector<std::string> errors;
  const auto positive = [&errors](double value, const char* name) {
    if (!std::isfinite(value) || value <= 0.0) {
      errors.push_back(std::string(name) + " must be finite and > 0 (got " + std::to_string(value) +
                       ")");
    }
  };
  positive(horizon_s, "horizon_s");
  positive(time_step_s, "time_step_s");
  if (std::isfinite(horizon_s) && std::isfinite(time_step_s) && time_step_s > 0.0 &&
      horizon_s / time_step_s > kMaxSteps) {
    errors.emplace_back("horizon_s / time_step_s must be <= 400");
  }
  if (!std::isfinite(stop_margin_m) || stop_margin_m < 0.0) {
    errors.emplace_back("stop_margin_m must be finite and >= 0");
  }
  if (!std::isfinite(slow_margin_m) || slow_margin_m < stop_margin_m) {
    errors.emplace_back("slow_margin_m must be finite and >= stop_margin_m");
  }
  if (!(slow_factor > 0.0 && slow_factor <= 1.0)) {
    errors.emplace_back("slow_factor must be in (0, 1]");
  }
  positive(max_age_s, "max_age_s");
  if (!std::isfinite(track_margin_m) || track_margin_m < 0.0) {
    errors.emplace_back("track_margin_m must be finite and >= 0");
  }
  if (!std::isfinite(min_track_speed_mps) || min_track_speed_mps < 0.0) {
    errors.emplace_back("min_track_speed_mps must be finite and >= 0");
  }
  for (const auto& e : validatePolygon(footprint))
    errors.push_back(e);
  return errors;
}

CollisionMonitor::CollisionMonitor(CollisionMonitorParams params)
    : params_(std::move(params)), footprint_(params_.footprint) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument("collision monitor: " + errors.front());
}

void movingDiscsInBody(std::span<const perception::Track> tracks_odom,
                       const geometry::Pose2& odom_to_base, std::vector<MovingDisc>& out) {
  out.clear();
  const geometry::Pose2 inv = odom_to_base.inverse();
  const Eigen::Matrix2d r = inv.rotation();
  for (const perception::Track& track : tracks_odom) {
    if (!track.moving) continue;
    out.push_back(
        {r * track.position_m + inv.translation(), r * track.velocity_mps, track.radius_m});
  }
}

MonitorResult CollisionMonitor::check(const geometry::Twist2& command,
                                      std::span<const Eigen::Vector2d> points_body,
                                      double points_age_s) const {
  return check(command, points_body, points_age_s, {});
}

MonitorResult CollisionMonitor::check(const geometry::Twist2& command,
                                      std::span<const Eigen::Vector2d> points_body,
                                      double points_age_s,
                                      std::span<const MovingDisc> tracks_body) const {
  MonitorResult result;
  if (!command.isFinite()) {
    result.state = MonitorState::kStop;
    result.reason = MonitorReason::kInvalidCommand;
    return result;
  }
  if (!(points_age_s <= params_.max_age_s)) {  // NaN and +inf included
    result.state = MonitorState::kStop;
    result.reason = MonitorReason::kStaleData;
    return result;
  }
  const int steps = std::clamp(
      static_cast<int>(std::ceil(params_.horizon_s / params_.time_step_s - 1e-9)), 1, kMaxSteps);
  // The inverse of each predicted pose maps a point (body frame now) into the body frame then.
  // Kept as rotation and translation so the per-point loop does no trigonometry.
  struct Future {
    Eigen::Matrix2d rotation;
    Eigen::Vector2d translation;
  };
  std::array<Future, kMaxSteps> future{};
  for (int k = 0; k < steps; ++k) {
    const double t = std::min(params_.horizon_s, (k + 1) * params_.time_step_s);
    const geometry::Pose2 inverse = geometry::expSE2(command, t).inverse();
    future[static_cast<std::size_t>(k)] = {inverse.rotation(), inverse.translation()};
  }
  // A point farther than this from the origin can meet no zone within the horizon (rotation
  // keeps the footprint inside its circumscribed circle).
  const double speed = std::hypot(command.vx, command.vy);
  const double reach =
      footprint_.circumscribedRadius() + params_.slow_margin_m + speed * params_.horizon_s;
  bool slow = false;
  const double min_speed2 = params_.min_track_speed_mps * params_.min_track_speed_mps;
  for (const Eigen::Vector2d& point : points_body) {
    if (!point.allFinite()) continue;
    const double now = footprint_.query(point).distance_m;
    result.min_distance_m = std::min(result.min_distance_m, now);
    // The velocity of the track this point belongs to (zero: a static point).
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
    if (params_.track_points) {
      for (const MovingDisc& track : tracks_body) {
        const double r = track.radius_m + params_.track_margin_m;
        if (track.velocity_mps.squaredNorm() >= min_speed2 &&
            (point - track.position_m).squaredNorm() <= r * r) {
          velocity = track.velocity_mps;
          break;
        }
      }
    }
    const bool still = velocity.isZero();
    const bool moving = speed > 0.0 || command.wz != 0.0 || !still;
    const double point_reach = reach + velocity.norm() * params_.horizon_s;
    if (!moving || point.squaredNorm() > point_reach * point_reach) continue;
    for (int k = 0; k < steps; ++k) {
      const double t = std::min(params_.horizon_s, (k + 1) * params_.time_step_s);
      if (t >= result.time_to_collision_s) break;
      const Future& then = future[static_cast<std::size_t>(k)];
      const Eigen::Vector2d at = still ? point : Eigen::Vector2d(point + t * velocity);
      const double d = footprint_.query(then.rotation * at + then.translation).distance_m;
      // Not closing in on this point (yet), or not more than standing still would (a track
      // walking into the robot is no reason to stop it where it stands).
      const double standing = still ? now : footprint_.query(at).distance_m;
      if (d >= standing - 1e-9) continue;
      if (d < params_.stop_margin_m) {
        result.time_to_collision_s = t;
        break;
      }
      if (d < params_.slow_margin_m) slow = true;
    }
  }
  if (result.time_to_collision_s <= params_.horizon_s) {
    result.state = MonitorState::kStop;
    result.reason = MonitorReason::kCollisionAhead;
    return result;
  }
  result.twist = command;
  if (slow) {
    result.twist = command * params_.slow_factor;
    result.state = MonitorState::kSlow;
    result.reason = MonitorReason::kSlowZone;
  }
  return result;
}

}  // namespace amr::control
