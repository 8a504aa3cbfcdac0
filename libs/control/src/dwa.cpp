#include "amr/control/dwa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "amr/geometry/angles.hpp"
#include "validation.hpp"

namespace amr::control {
namespace {

double sampleAt(double low, double high, int count, int index) {
  if (count <= 1 || high <= low) return 0.5 * (low + high);
  return low + (high - low) * static_cast<double>(index) / static_cast<double>(count - 1);
}

}  // namespace

std::vector<std::string> DwaParams::validate() const {
  std::vector<std::string> errors;
  if (vx_samples < 1 || vy_samples < 1 || wz_samples < 1) {
    errors.emplace_back("vx_samples, vy_samples and wz_samples must be >= 1");
  }
  const auto positive = [&errors](double value, const char* name) {
    if (!std::isfinite(value) || value <= 0.0) {
      errors.push_back(std::string(name) + " must be finite and > 0 (got " + std::to_string(value) +
                       ")");
    }
  };
  const auto nonNegative = [&errors](double value, const char* name) {
    if (!std::isfinite(value) || value < 0.0) {
      errors.push_back(std::string(name) + " must be finite and >= 0 (got " +
                       std::to_string(value) + ")");
    }
  };
  positive(sim_time_s, "sim_time_s");
  positive(sim_step_s, "sim_step_s");
  positive(window_time_s, "window_time_s");
  nonNegative(goal_weight, "goal_weight");
  nonNegative(path_weight, "path_weight");
  nonNegative(heading_weight, "heading_weight");
  nonNegative(clearance_weight, "clearance_weight");
  positive(clearance_cap_m, "clearance_cap_m");
  nonNegative(velocity_weight, "velocity_weight");
  nonNegative(collision_margin_m, "collision_margin_m");
  return errors;
}

DwaController::DwaController(ControllerParams params, DwaParams dwa)
    : Controller(detail::checked(std::move(params), dwa, "dwa parameters")), dwa_(dwa) {}

double DwaController::pathDistance(const Eigen::Vector2d& point, std::size_t segment) const {
  const auto path = localGoal().points();
  if (path.size() < 2) return path.empty() ? 0.0 : (point - path.front()).norm();
  const std::size_t first = segment > 30 ? segment - 30 : 0;
  const std::size_t last = std::min(path.size() - 2, segment + 1);
  double best2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = first; i <= last; ++i) {
    const Eigen::Vector2d d = path[i + 1] - path[i];
    const double t = std::clamp((point - path[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best2 = std::min(best2, (path[i] + t * d - point).squaredNorm());
  }
  return std::sqrt(best2);
}

Proposal DwaController::propose(const ControlContext& context) {
  const ControllerParams& p = params();
  const kinematics::VelocityLimits& l = p.velocity_limits;
  const Twist2& v = context.body_twist;
  const double w = dwa_.window_time_s;
  const double vx_lo = std::max(-l.max_vx_mps, v.vx - l.max_accel_x_mps2 * w);
  const double vx_hi = std::min(l.max_vx_mps, v.vx + l.max_accel_x_mps2 * w);
  const double vy_lo = std::max(-l.max_vy_mps, v.vy - l.max_accel_y_mps2 * w);
  const double vy_hi = std::min(l.max_vy_mps, v.vy + l.max_accel_y_mps2 * w);
  const double wz_lo = std::max(-l.max_wz_radps, v.wz - l.max_accel_wz_radps2 * w);
  const double wz_hi = std::min(l.max_wz_radps, v.wz + l.max_accel_wz_radps2 * w);

  // The points a rollout can reach, in the body frame now (the scratch buffer only grows).
  const double reach =
      footprint().circumscribedRadius() + dwa_.clearance_cap_m + p.max_speed_mps * dwa_.sim_time_s;
  // Rotations are taken once per pose, not once per point (Pose2::transformPoint's trig).
  const Pose2 inverse = context.pose.inverse();
  const Eigen::Matrix2d inverse_rotation = inverse.rotation();
  const Eigen::Vector2d inverse_translation = inverse.translation();
  nearby_.clear();
  for (const Eigen::Vector2d& point : obstacles()) {
    const Eigen::Vector2d body = inverse_rotation * point + inverse_translation;
    if (body.squaredNorm() <= reach * reach) nearby_.push_back(body);
  }
  double clearance_now = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& body : nearby_) {
    clearance_now = std::min(clearance_now, footprint().query(body).distance_m);
  }

  const double query_reach = footprint().circumscribedRadius() + dwa_.clearance_cap_m;
  const double query_reach2 = query_reach * query_reach;
  const int steps = std::max(1, static_cast<int>(std::ceil(dwa_.sim_time_s / dwa_.sim_step_s)));
  double best_cost = std::numeric_limits<double>::infinity();
  Twist2 best;
  for (int ix = 0; ix < dwa_.vx_samples; ++ix) {
    for (int iy = 0; iy < dwa_.vy_samples; ++iy) {
      const double vx = sampleAt(vx_lo, vx_hi, dwa_.vx_samples, ix);
      const double vy = sampleAt(vy_lo, vy_hi, dwa_.vy_samples, iy);
      const double speed = std::hypot(vx, vy);
      if (speed > p.max_speed_mps + 1e-9) continue;
      for (int iw = 0; iw < dwa_.wz_samples; ++iw) {
        const Twist2 sample{vx, vy, sampleAt(wz_lo, wz_hi, dwa_.wz_samples, iw)};
        double clearance = std::numeric_limits<double>::infinity();
        Pose2 end;
        for (int k = 1; k <= steps; ++k) {
          const double t = std::min(dwa_.sim_time_s, k * dwa_.sim_step_s);
          const Pose2 relative = geometry::expSE2(sample, t);  // in the body frame now
          const Pose2 relative_inverse = relative.inverse();
          const Eigen::Matrix2d then_rotation = relative_inverse.rotation();
          const Eigen::Vector2d then_translation = relative_inverse.translation();
          for (const Eigen::Vector2d& body : nearby_) {
            const Eigen::Vector2d then = then_rotation * body + then_translation;
            // Beyond this a point cannot lower min(clearance, cap): skip the polygon query.
            if (then.squaredNorm() > query_reach2) continue;
            clearance = std::min(clearance, footprint().query(then).distance_m);
          }
          const Pose2 world = context.pose * relative;
          const Pose2 world_inverse = world.inverse();
          for (const Obstacle& track : tracks()) {
            const Eigen::Vector2d at = track.position_m + t * track.velocity_mps;
            const double d =
                footprint().query(world_inverse.transformPoint(at)).distance_m - track.radius_m;
            clearance = std::min(clearance, std::max(0.0, d));
          }
          end = world;
        }
        // Reject rollouts that come too close, unless they open the gap (leaving a tight spot).
        if (clearance < dwa_.collision_margin_m && clearance <= clearance_now) continue;
        const double goal_cost = (end.translation() - context.local_goal.position_m).norm();
        const double path_cost = pathDistance(end.translation(), context.local_goal.segment);
        const double heading_cost =
            std::abs(geometry::angleDifference(context.target_yaw_rad, end.yaw));
        const double cost = dwa_.goal_weight * goal_cost + dwa_.path_weight * path_cost +
                            dwa_.heading_weight * heading_cost -
                            dwa_.clearance_weight * std::min(clearance, dwa_.clearance_cap_m) -
                            dwa_.velocity_weight * speed;
        if (cost < best_cost) {
          best_cost = cost;
          best = sample;
        }
      }
    }
  }
  Proposal proposal;
  proposal.twist = best;  // zero when nothing is admissible
  proposal.min_clearance_m = clearance_now;
  return proposal;
}

}  // namespace amr::control
