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
  for (const auto& e : validatePolygon(footprint))
    errors.push_back(e);
  return errors;
}

CollisionMonitor::CollisionMonitor(CollisionMonitorParams params)
    : params_(std::move(params)), footprint_(params_.footprint) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument("collision monitor: " + errors.front());
}

MonitorResult CollisionMonitor::check(const geometry::Twist2& command,
                                      std::span<const Eigen::Vector2d> points_body,
                                      double points_age_s) const {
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
  const bool moving = speed > 0.0 || command.wz != 0.0;
  bool slow = false;
  for (const Eigen::Vector2d& point : points_body) {
    if (!point.allFinite()) continue;
    const double now = footprint_.query(point).distance_m;
    result.min_distance_m = std::min(result.min_distance_m, now);
    if (!moving || point.squaredNorm() > reach * reach) continue;
    for (int k = 0; k < steps; ++k) {
      const double t = std::min(params_.horizon_s, (k + 1) * params_.time_step_s);
      if (t >= result.time_to_collision_s) break;
      const Future& then = future[static_cast<std::size_t>(k)];
      const double d = footprint_.query(then.rotation * point + then.translation).distance_m;
      if (d >= now - 1e-9) continue;  // not closing in on this point (yet)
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
