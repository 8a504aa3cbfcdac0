#include "amr/navigation/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "amr/geometry/angles.hpp"

namespace amr::navigation {

namespace {

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
bool nonNegative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

std::string fmt(const char* format, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

RecoveryStep finish(RecoveryStatus status, std::string reason) {
  RecoveryStep s;
  s.status = status;
  s.reason = std::move(reason);
  return s;
}

}  // namespace

std::string_view toString(RecoveryKind kind) {
  switch (kind) {
    case RecoveryKind::kClearCostmap:
      return "clear_costmap";
    case RecoveryKind::kRotate:
      return "rotate";
    case RecoveryKind::kBackOff:
      return "back_off";
    case RecoveryKind::kWait:
      return "wait";
  }
  return "unknown";
}

std::string_view toString(RecoveryStatus status) {
  switch (status) {
    case RecoveryStatus::kRunning:
      return "running";
    case RecoveryStatus::kSucceeded:
      return "succeeded";
    case RecoveryStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

std::vector<std::string> RotateParams::validate() const {
  std::vector<std::string> p;
  if (!positive(angle_rad)) p.emplace_back("rotate.angle_rad must be > 0");
  if (!positive(speed_radps)) p.emplace_back("rotate.speed_radps must be > 0");
  if (!positive(min_speed_radps) || min_speed_radps > speed_radps)
    p.emplace_back("rotate.min_speed_radps must be in (0, speed_radps]");
  if (!positive(tolerance_rad)) p.emplace_back("rotate.tolerance_rad must be > 0");
  if (!positive(max_duration_s)) p.emplace_back("rotate.max_duration_s must be > 0");
  return p;
}

std::vector<std::string> BackOffParams::validate() const {
  std::vector<std::string> p;
  if (!positive(distance_m)) p.emplace_back("back_off.distance_m must be > 0");
  if (!positive(speed_mps)) p.emplace_back("back_off.speed_mps must be > 0");
  if (!positive(min_speed_mps) || min_speed_mps > speed_mps)
    p.emplace_back("back_off.min_speed_mps must be in (0, speed_mps]");
  if (!positive(tolerance_m)) p.emplace_back("back_off.tolerance_m must be > 0");
  if (!nonNegative(rear_extent_m)) p.emplace_back("back_off.rear_extent_m must be >= 0");
  if (!positive(half_width_m)) p.emplace_back("back_off.half_width_m must be > 0");
  if (!nonNegative(clearance_m)) p.emplace_back("back_off.clearance_m must be >= 0");
  if (!positive(max_duration_s)) p.emplace_back("back_off.max_duration_s must be > 0");
  return p;
}

std::vector<std::string> WaitParams::validate() const {
  std::vector<std::string> p;
  if (!positive(radius_m)) p.emplace_back("wait.radius_m must be > 0");
  if (!nonNegative(min_speed_mps)) p.emplace_back("wait.min_speed_mps must be >= 0");
  if (!positive(max_wait_s)) p.emplace_back("wait.max_wait_s must be > 0");
  return p;
}

// ---- clear costmap ----

void ClearCostmapRecovery::start(const RecoveryInput& /*input*/) {
  done_ = false;
}

RecoveryStep ClearCostmapRecovery::step(const RecoveryInput& /*input*/) {
  RecoveryStep s = finish(RecoveryStatus::kSucceeded, "local costmap cleared");
  s.clear_local_costmap = !done_;  // the request goes out once per run
  done_ = true;
  return s;
}

// ---- rotate ----

RotateRecovery::RotateRecovery(const RotateParams& params) : params_(params) {}

void RotateRecovery::start(const RecoveryInput& input) {
  start_s_ = input.now_s;
  last_yaw_ = input.odom_pose.yaw;
  turned_rad_ = 0.0;
  finished_ = false;
}

RecoveryStep RotateRecovery::step(const RecoveryInput& input) {
  if (finished_) return done_;
  turned_rad_ += geometry::angleDifference(input.odom_pose.yaw, last_yaw_);
  last_yaw_ = input.odom_pose.yaw;
  const double remaining = params_.angle_rad - turned_rad_;
  if (remaining <= params_.tolerance_rad) {
    finished_ = true;
    done_ = finish(RecoveryStatus::kSucceeded, fmt("turned %.2f rad", turned_rad_));
    return done_;
  }
  if (input.now_s - start_s_ >= params_.max_duration_s) {
    finished_ = true;
    done_ = finish(RecoveryStatus::kFailed,
                   fmt("turned only %.2f rad in %.1f s", turned_rad_, params_.max_duration_s));
    return done_;
  }
  RecoveryStep s;
  // Slow down over the last part so a 20 Hz loop does not overshoot by much.
  s.twist.wz = std::clamp(2.0 * remaining, params_.min_speed_radps, params_.speed_radps);
  return s;
}

// ---- back off ----

BackOffRecovery::BackOffRecovery(const BackOffParams& params) : params_(params) {}

void BackOffRecovery::start(const RecoveryInput& input) {
  start_s_ = input.now_s;
  start_pose_ = input.odom_pose;
  travelled_m_ = 0.0;
  finished_ = false;
}

double BackOffRecovery::rearFreeDistance(std::span<const Eigen::Vector2d> points_body) const {
  double free_m = std::numeric_limits<double>::infinity();
  const double side_m = params_.half_width_m + params_.clearance_m;
  for (const Eigen::Vector2d& p : points_body) {
    if (!p.allFinite() || p.x() >= 0.0 || std::abs(p.y()) > side_m) continue;
    free_m = std::min(free_m, -p.x() - params_.rear_extent_m - params_.clearance_m);
  }
  return free_m;
}

RecoveryStep BackOffRecovery::step(const RecoveryInput& input) {
  if (finished_) return done_;
  // Distance along the start heading's backward axis (sideways slip does not count).
  const Eigen::Vector2d moved = input.odom_pose.translation() - start_pose_.translation();
  const Eigen::Vector2d back(-std::cos(start_pose_.yaw), -std::sin(start_pose_.yaw));
  travelled_m_ = std::max(0.0, moved.dot(back));
  const double remaining = params_.distance_m - travelled_m_;
  if (remaining <= params_.tolerance_m) {
    finished_ = true;
    done_ = finish(RecoveryStatus::kSucceeded, fmt("backed off %.2f m", travelled_m_));
    return done_;
  }
  const double free_m = rearFreeDistance(input.points_body);
  if (free_m <= params_.tolerance_m) {
    finished_ = true;
    done_ = finish(RecoveryStatus::kFailed,
                   fmt("stopped after %.2f m: an obstacle %.2f m behind the robot", travelled_m_,
                       std::max(0.0, free_m + params_.clearance_m)));
    return done_;
  }
  if (input.now_s - start_s_ >= params_.max_duration_s) {
    finished_ = true;
    done_ = finish(RecoveryStatus::kFailed,
                   fmt("backed off only %.2f m in %.1f s", travelled_m_, params_.max_duration_s));
    return done_;
  }
  RecoveryStep s;
  const double to_go = std::min(remaining, free_m);
  s.twist.vx = -std::clamp(2.0 * to_go, params_.min_speed_mps, params_.speed_mps);
  return s;
}

// ---- wait ----

WaitRecovery::WaitRecovery(const WaitParams& params) : params_(params) {}

void WaitRecovery::start(const RecoveryInput& input) {
  start_s_ = input.now_s;
  finished_ = false;
}

RecoveryStep WaitRecovery::step(const RecoveryInput& input) {
  if (finished_) return done_;
  double nearest_m = std::numeric_limits<double>::infinity();
  for (const MovingObstacle& o : input.obstacles_body) {
    if (!o.moving || !o.position_m.allFinite() || o.velocity_mps.norm() < params_.min_speed_mps)
      continue;
    nearest_m = std::min(nearest_m, o.position_m.norm());
  }
  const double waited_s = input.now_s - start_s_;
  if (nearest_m > params_.radius_m) {
    finished_ = true;
    done_ = finish(RecoveryStatus::kSucceeded, fmt("no moving obstacle within %.2f m after %.1f s",
                                                   params_.radius_m, waited_s));
    return done_;
  }
  if (waited_s >= params_.max_wait_s) {
    finished_ = true;
    done_ = finish(RecoveryStatus::kFailed, fmt("a moving obstacle still %.2f m away after %.1f s",
                                                nearest_m, params_.max_wait_s));
    return done_;
  }
  return RecoveryStep{};  // stand still
}

}  // namespace amr::navigation
