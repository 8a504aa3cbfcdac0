#include "amr/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "amr/geometry/angles.hpp"
#include "validation.hpp"

namespace amr::control {
using detail::append;
using detail::checked;
using detail::nonNegative;
using detail::positive;

std::string_view toString(ControlStatus status) {
  switch (status) {
    case ControlStatus::kNoPath:
      return "no_path";
    case ControlStatus::kNoState:
      return "no_state";
    case ControlStatus::kInvalidInput:
      return "invalid_input";
    case ControlStatus::kFollowing:
      return "following";
    case ControlStatus::kEscaping:
      return "escaping";
    case ControlStatus::kStuck:
      return "stuck";
    case ControlStatus::kGoalReached:
      return "goal_reached";
    case ControlStatus::kYielding:
      return "yielding";
  }
  return "unknown";
}

std::string_view toString(TrapReason reason) {
  switch (reason) {
    case TrapReason::kNone:
      return "none";
    case TrapReason::kNoProgress:
      return "no_progress";
    case TrapReason::kOscillation:
      return "oscillation";
  }
  return "unknown";
}

std::string_view toString(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kDapf:
      return "dapf";
    case Algorithm::kApf:
      return "apf";
    case Algorithm::kDwa:
      return "dwa";
  }
  return "unknown";
}

std::vector<std::string> ProgressParams::validate() const {
  std::vector<std::string> errors;
  positive(errors, window_s, "progress.window_s");
  positive(errors, min_progress_m, "progress.min_progress_m");
  positive(errors, oscillation_travel_m, "progress.oscillation_travel_m");
  nonNegative(errors, escape_duration_s, "progress.escape_duration_s");
  if (max_escapes < 0) errors.emplace_back("progress.max_escapes must be >= 0");
  nonNegative(errors, goal_exempt_distance_m, "progress.goal_exempt_distance_m");
  nonNegative(errors, track_hold_distance_m, "progress.track_hold_distance_m");
  return errors;
}

std::vector<std::string> ControllerParams::validate() const {
  std::vector<std::string> errors;
  positive(errors, local_goal_distance_m, "local_goal_distance_m");
  positive(errors, xy_goal_tolerance_m, "xy_goal_tolerance_m");
  positive(errors, yaw_goal_tolerance_rad, "yaw_goal_tolerance_rad");
  positive(errors, heading_gain_per_s, "heading_gain_per_s");
  positive(errors, max_speed_mps, "max_speed_mps");
  positive(errors, slow_distance_m, "slow_distance_m");
  nonNegative(errors, stop_distance_m, "stop_distance_m");
  if (stop_distance_m >= slow_distance_m) {
    errors.emplace_back("stop_distance_m must be < slow_distance_m");
  }
  if (!(min_speed_factor > 0.0 && min_speed_factor <= 1.0)) {
    errors.emplace_back("min_speed_factor must be in (0, 1]");
  }
  positive(errors, goal_slow_distance_m, "goal_slow_distance_m");
  nonNegative(errors, min_goal_speed_mps, "min_goal_speed_mps");
  nonNegative(errors, approach_time_s, "approach_time_s");
  nonNegative(errors, min_track_speed_mps, "min_track_speed_mps");
  nonNegative(errors, approach_margin_m, "approach_margin_m");
  append(errors, velocity_limits.validate(), "velocity_limits.");
  append(errors, jerk_limits.validate(), "jerk_limits.");
  append(errors, geometry.validate(), "geometry.");
  append(errors, validatePolygon(footprint), "");
  append(errors, progress.validate(), "");
  append(errors, refuge.validate(), "");
  append(errors, crossing.validate(), "");
  return errors;
}

Controller::Controller(ControllerParams params)
    : params_(checked(std::move(params), "controller parameters")),
      kinematics_(params_.geometry),
      footprint_(params_.footprint),
      gate_(params_.crossing, params_.footprint, params_.max_speed_mps,
            params_.velocity_limits.max_accel_x_mps2),
      refuge_(params_.refuge, params_.footprint) {}

void Controller::setState(const Pose2& odom_to_base, const Twist2& body_twist) {
  pose_ = odom_to_base;
  body_twist_ = body_twist;
  have_state_ = true;
}

void Controller::setPath(std::span<const Pose2> path) {
  local_goal_.setPath(path);
  refuge_.setPath(local_goal_.points());  // an active refuge stays
  have_path_ = !local_goal_.empty();
  xy_reached_ = false;
  hold_yaw_rad_ = pose_.yaw;
  sample_count_ = 0;
  escape_left_s_ = 0.0;
  escapes_ = 0;
  trap_count_ = 0;
  trap_next_ = 0;
  trap_reason_ = TrapReason::kNone;
}

void Controller::transformPath(const Pose2& correction) {
  local_goal_.transform(correction);
  refuge_.setPath(local_goal_.points());
}

void Controller::setObstacles(std::span<const Eigen::Vector2d> points_odom) {
  if (points_.size() < points_odom.size()) points_.resize(points_odom.size());
  std::copy(points_odom.begin(), points_odom.end(), points_.begin());
  point_count_ = points_odom.size();
}

void Controller::setTracks(std::span<const perception::Track> tracks) {
  tracks_.clear();
  for (const perception::Track& track : tracks) {
    if (params_.moving_tracks_only && !track.moving) continue;
    if (track.velocity_mps.norm() < params_.min_track_speed_mps) continue;
    tracks_.push_back({track.position_m, track.velocity_mps, track.radius_m});
  }
}

void Controller::setTracks(std::span<const Obstacle> obstacles) {
  tracks_.assign(obstacles.begin(), obstacles.end());
}

void Controller::reset() {
  local_goal_.setPath({});
  have_path_ = false;
  have_state_ = false;
  xy_reached_ = false;
  last_command_ = {};
  last_acceleration_ = {};
  sample_count_ = 0;
  time_s_ = 0.0;
  odometer_m_ = 0.0;
  have_last_position_ = false;
  escape_left_s_ = 0.0;
  escapes_ = 0;
  trap_count_ = 0;
  trap_next_ = 0;
  trap_reason_ = TrapReason::kNone;
  gate_.reset();
  refuge_.reset();
}

ControlOutput Controller::stop(ControlStatus status) {
  last_command_ = {};
  last_acceleration_ = {};
  ControlOutput out;
  out.status = status;
  out.min_clearance_m = std::numeric_limits<double>::infinity();
  return out;
}

double Controller::clearanceFactor(double min_clearance_m) const {
  if (min_clearance_m >= params_.slow_distance_m) return 1.0;
  if (min_clearance_m <= params_.stop_distance_m) return params_.min_speed_factor;
  const double ratio = (min_clearance_m - params_.stop_distance_m) /
                       (params_.slow_distance_m - params_.stop_distance_m);
  return params_.min_speed_factor + (1.0 - params_.min_speed_factor) * ratio;
}

double Controller::headingRate(const ControlContext& context) const {
  const double error = geometry::angleDifference(context.target_yaw_rad, context.pose.yaw);
  const double limit = params_.velocity_limits.max_wz_radps;
  return std::clamp(params_.heading_gain_per_s * error, -limit, limit);
}

Twist2 Controller::forceToTwist(const Eigen::Vector2d& force_odom, const ControlContext& context,
                                double min_clearance_m, const Eigen::Vector2d& nearest_e_ir) const {
  Twist2 twist;
  twist.wz = headingRate(context);
  const double magnitude = force_odom.norm();
  if (!(magnitude > 1e-12) || !std::isfinite(magnitude)) return twist;
  // Body frame: R^T F (the Mecanum base can drive in any direction, so no turning first).
  const Eigen::Vector2d body = context.pose.rotation().transpose() * force_odom;
  const bool leaving = force_odom.dot(nearest_e_ir) > 0.5 * magnitude;  // cos > 0.5
  const double speed = params_.max_speed_mps * (leaving ? 1.0 : clearanceFactor(min_clearance_m));
  twist.vx = body.x() / magnitude * speed;
  twist.vy = body.y() / magnitude * speed;
  return twist;
}

ControlOutput Controller::update(double dt_s) {
  if (!have_path_) return stop(ControlStatus::kNoPath);
  if (!have_state_) return stop(ControlStatus::kNoState);
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || !pose_.isFinite() || !body_twist_.isFinite()) {
    return stop(ControlStatus::kInvalidInput);
  }
  time_s_ += dt_s;

  ControlContext context;
  context.pose = pose_;
  context.body_twist = body_twist_;
  context.velocity_mps = pose_.rotation() * Eigen::Vector2d(body_twist_.vx, body_twist_.vy);
  context.goal_m = local_goal_.finalPose().translation();
  context.goal_yaw_rad = local_goal_.finalPose().yaw;
  context.dt_s = dt_s;
  const Eigen::Vector2d robot = pose_.translation();
  const double goal_distance = (context.goal_m - robot).norm();
  context.local_goal = local_goal_.update(robot, params_.local_goal_distance_m);

  // Goal check: xy latched (then turn in place), then yaw.
  if (goal_distance <= params_.xy_goal_tolerance_m) xy_reached_ = true;
  const bool near_goal =
      context.local_goal.at_goal || goal_distance < params_.local_goal_distance_m;
  if (near_goal || xy_reached_) {
    context.target_yaw_rad = context.goal_yaw_rad;
  } else {
    context.target_yaw_rad = params_.heading_mode == HeadingMode::kHold
                                 ? hold_yaw_rad_
                                 : context.local_goal.path_yaw_rad;
  }
  if (xy_reached_ && std::abs(geometry::angleDifference(context.goal_yaw_rad, pose_.yaw)) <=
                         params_.yaw_goal_tolerance_rad) {
    ControlOutput out = stop(ControlStatus::kGoalReached);
    out.local_goal_m = context.local_goal.position_m;
    out.local_goal_arc_m = context.local_goal.arc_m;
    out.goal_distance_m = goal_distance;
    return out;
  }
  context.escaping = escape_left_s_ > 0.0;
  context.escape_side = escape_side_;
  // Refuge (refuge.hpp): while one is active, the field drives to it (local and final goal),
  // at its heading, without the tracks (the refuge has taken them into account).
  bool refuge_yielding = false;
  if (yieldsToTracks() && !xy_reached_) {
    refuge_tracks_.clear();
    for (const Obstacle& t : tracks_)
      refuge_tracks_.push_back({t.position_m, t.velocity_mps, t.radius_m});
    const RefugeOutput& refuge = refuge_.update(pose_, obstacles(), refuge_tracks_, dt_s);
    if (refuge.active()) {
      refuge_yielding = true;
      context.local_goal.position_m = refuge.target_m;
      context.goal_m = refuge.target_m;
      context.target_yaw_rad = refuge.yaw_rad;
      context.escaping = false;
    }
  } else {
    refuge_.reset();
  }

  ControlOutput out;
  out.local_goal_m = context.local_goal.position_m;
  out.local_goal_arc_m = context.local_goal.arc_m;
  out.goal_distance_m = goal_distance;
  out.distance_remaining_m = (context.local_goal.position_m - robot).norm() +
                             (local_goal_.length() - context.local_goal.arc_m);
  Twist2 desired;
  bool yielding = false;
  if (xy_reached_) {
    desired.wz = headingRate(context);
    out.min_clearance_m = std::numeric_limits<double>::infinity();
  } else {
    const Proposal proposal = propose(context);
    desired = proposal.twist;
    out.forces = proposal.forces;
    out.min_clearance_m = proposal.min_clearance_m;
    // Goal slow-down: |v| <= max(min_goal_speed, max_speed * d / goal_slow_distance).
    const double speed = std::hypot(desired.vx, desired.vy);
    const double cap = std::max(
        params_.min_goal_speed_mps,
        params_.max_speed_mps * std::min(1.0, goal_distance / params_.goal_slow_distance_m));
    if (speed > cap) {
      desired.vx *= cap / speed;
      desired.vy *= cap / speed;
    }
    // Crossing gate: stop before a moving track's strip, never in it (track_gate.hpp).
    const GateResult gate = gate_.update(dt_s, local_goal_.points(), context.local_goal.segment,
                                         robot, context.velocity_mps, tracks());
    if (std::isfinite(gate.drive_speed_mps)) {
      // The gate drives along the path: no sideways part, which the limits would have to take
      // back (0.5 s at 1 m/s^2) when the window to cross opens.
      // While it holds, the field's push towards where the crossers go is kept (a longer window
      // behind them).
      const Eigen::Matrix2d rotation = pose_.rotation();
      const Eigen::Vector2d field = rotation * Eigen::Vector2d(desired.vx, desired.vy);
      Eigen::Vector2d side = field - field.dot(gate.tangent) * gate.tangent;
      const double room = std::sqrt(std::max(0.0, params_.max_speed_mps * params_.max_speed_mps -
                                                      gate.drive_speed_mps * gate.drive_speed_mps));
      if (!gate.yielding || side.dot(gate.crosser_heading) <= 0.0) side.setZero();
      if (side.norm() > room) side *= room / side.norm();
      const Eigen::Vector2d body =
          rotation.transpose() * (gate.drive_speed_mps * gate.tangent + side);
      desired.vx = body.x();
      desired.vy = body.y();
    }
    yielding = gate.yielding;
    const double limit_speed = std::hypot(desired.vx, desired.vy);
    out.speed_scale = std::min(1.0, limit_speed / params_.max_speed_mps);
  }

  // Limits through libs/kinematics: velocity (one factor: vx:vy:wz kept), then acceleration and
  // jerk (the change scaled by one factor).
  const kinematics::LimitResult velocity =
      kinematics::limitTwist(desired, params_.velocity_limits, kinematics_);
  const kinematics::JerkLimitResult smooth =
      kinematics::limitJerk(last_command_, last_acceleration_, velocity.twist,
                            params_.velocity_limits, params_.jerk_limits, dt_s);
  last_command_ = smooth.twist;
  last_acceleration_ = smooth.acceleration;
  out.twist = smooth.twist;
  out.limited = velocity.limited || smooth.limited;

  // Yield hooks (a moving obstacle: wait before its path, or step aside) set this.
  out.status = yielding || refuge_yielding ? ControlStatus::kYielding : ControlStatus::kFollowing;
  out.refuge = refuge_.output().state;
  out.refuge_m = refuge_.output().refuge_m;
  monitorProgress(context, out);
  return out;
}

void Controller::monitorProgress(const ControlContext& context, ControlOutput& out) {
  const ProgressParams& p = params_.progress;
  const Eigen::Vector2d robot = context.pose.translation();
  if (escape_left_s_ > 0.0) escape_left_s_ = std::max(0.0, escape_left_s_ - context.dt_s);
  if (have_last_position_) odometer_m_ += (robot - last_position_m_).norm();
  last_position_m_ = robot;
  have_last_position_ = true;

  // Real progress along the path clears the escape count.
  if (escapes_ > 0 && context.local_goal.arc_m > trap_arc_m_ + params_.local_goal_distance_m) {
    escapes_ = 0;
  }
  bool track_closing = false;
  for (const Obstacle& track : tracks_) {
    const Eigen::Vector2d to_robot = robot - track.position_m;
    if (to_robot.norm() - track.radius_m < p.track_hold_distance_m &&
        track.velocity_mps.dot(to_robot) > 0.0) {
      track_closing = true;
    }
  }
  const bool yielding = out.status == ControlStatus::kYielding;
  if (out.goal_distance_m < p.goal_exempt_distance_m || xy_reached_ || track_closing || yielding) {
    sample_count_ = 0;
  } else {
    const double interval = p.window_s / 64.0;
    const Sample* newest =
        sample_count_ > 0 ? &samples_[(sample_head_ + kSamples - 1) % kSamples] : nullptr;
    if (newest == nullptr || time_s_ - newest->t_s >= interval) {
      samples_[sample_head_] = {time_s_, robot, odometer_m_};
      sample_head_ = (sample_head_ + 1) % kSamples;
      sample_count_ = std::min(sample_count_ + 1, kSamples);
    }
    const Sample& oldest = samples_[(sample_head_ + kSamples - sample_count_) % kSamples];
    if (escape_left_s_ <= 0.0 && time_s_ - oldest.t_s >= p.window_s) {
      // The sample closest to window_s ago.
      const Sample* start = &oldest;
      for (std::size_t i = 0; i < sample_count_; ++i) {
        const Sample& s = samples_[(sample_head_ + kSamples - sample_count_ + i) % kSamples];
        if (time_s_ - s.t_s < p.window_s) break;
        start = &s;
      }
      const double net = (robot - start->position_m).norm();
      const double travel = odometer_m_ - start->odometer_m;
      if (net < p.min_progress_m) {
        trap_reason_ =
            travel > p.oscillation_travel_m ? TrapReason::kOscillation : TrapReason::kNoProgress;
        ++escapes_;
        escape_left_s_ = p.escape_duration_s;
        trap_arc_m_ = context.local_goal.arc_m;
        traps_[trap_next_] = robot;
        trap_next_ = (trap_next_ + 1) % kMaxTraps;
        trap_count_ = std::min(trap_count_ + 1, kMaxTraps);
        sample_count_ = 0;
        // Tangential side: the one that turns the repulsion towards the local goal; alternate
        // when that is undecided (a symmetric trap).
        const Eigen::Vector2d rep = out.forces.repulsion;
        const Eigen::Vector2d to_goal = context.local_goal.position_m - robot;
        const double cross = rep.x() * to_goal.y() - rep.y() * to_goal.x();
        if (std::abs(cross) > 1e-6 * (rep.norm() * to_goal.norm() + 1e-12)) {
          escape_side_ = cross > 0.0 ? 1 : -1;
        } else {
          escape_side_ = -escape_side_;
        }
      }
    }
  }
  out.trap = trap_reason_;
  out.escapes = escapes_;
  if (yielding) {
    // Waiting on purpose is no trap; the status says why the robot stands.
  } else if (escapes_ > p.max_escapes) {
    out.status = ControlStatus::kStuck;
  } else if (escape_left_s_ > 0.0) {
    out.status = ControlStatus::kEscaping;
  }
}

}  // namespace amr::control
