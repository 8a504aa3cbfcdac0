#include "amr/control/potential_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "validation.hpp"

namespace amr::control {
using detail::checked;
using detail::nonNegative;
using detail::positive;

namespace {

// The robot's pose with its rotation computed once per cycle (not once per point).
struct Pose2Frame {
  explicit Pose2Frame(const geometry::Pose2& pose)
      : robot(pose.translation()), rotation(pose.rotation()) {}
  Eigen::Vector2d toBody(const Eigen::Vector2d& odom) const {
    return rotation.transpose() * (odom - robot);
  }
  Eigen::Vector2d toOdom(const Eigen::Vector2d& body) const { return rotation * body; }

  Eigen::Vector2d robot;
  Eigen::Matrix2d rotation;
};

/// The field distance of one obstacle point (a disc of radius inflate_m): footprint distance
/// and e_iR, in odom; the nearest point (distance, e_iR) is kept for points within
/// clearance_reach_m. Returns false
/// when the point is beyond reach_m (a quick circumscribed-radius reject first) or sits at the
/// robot's centre (no direction).
struct Nearest {
  double distance_m = std::numeric_limits<double>::infinity();
  Eigen::Vector2d e_ir = Eigen::Vector2d::Zero();
  // The nearest point in each of 8 directions around the robot (body frame): its distance and
  // the unit vector from the footprint towards it, for the approach-speed limit.
  static constexpr int kSectors = 8;
  std::array<double, kSectors> sector_m = filled(std::numeric_limits<double>::infinity());
  std::array<Eigen::Vector2d, kSectors> sector_toward{};

  static std::array<double, kSectors> filled(double v) {
    std::array<double, kSectors> a{};
    a.fill(v);
    return a;
  }
  void sector(const Eigen::Vector2d& toward_body, double point_m) {
    const double angle = std::atan2(toward_body.y(), toward_body.x());  // (-pi, pi]
    const int i = std::clamp(static_cast<int>(std::floor((angle + M_PI) / (2.0 * M_PI) * kSectors)),
                             0, kSectors - 1);
    const auto k = static_cast<std::size_t>(i);
    if (point_m < sector_m[k]) {
      sector_m[k] = point_m;
      sector_toward[k] = toward_body;
    }
  }
};

bool fieldPoint(const FootprintDistance& footprint, const Pose2Frame& frame,
                const Eigen::Vector2d& point_odom, double inflate_m, double reach_m,
                double clearance_reach_m, double min_distance_m, FieldPoint& out,
                Nearest& nearest) {
  const Eigen::Vector2d body = frame.toBody(point_odom);
  const double quick =
      footprint.circumscribedRadius() + inflate_m + std::max(reach_m, clearance_reach_m);
  if (body.squaredNorm() > quick * quick) return false;
  const FootprintHit hit = footprint.query(body);
  const double distance = std::max(0.0, hit.distance_m - inflate_m);
  const bool closer = distance < nearest.distance_m;
  if (closer) nearest.distance_m = distance;
  if (distance > reach_m && !closer) return false;
  Eigen::Vector2d e_body;
  if (!hit.inside && hit.distance_m > 1e-9) {
    e_body = (hit.closest_m - body) / hit.distance_m;
  } else {
    // On or inside the footprint: push from the point towards the robot's centre.
    const double n = body.norm();
    if (n < 1e-9) return false;
    e_body = -body / n;
  }
  out.e_ir = frame.toOdom(e_body);
  out.rho_m = std::max(distance, min_distance_m);
  if (closer) nearest.e_ir = out.e_ir;
  if (distance <= clearance_reach_m) nearest.sector(-e_body, distance);
  return distance <= reach_m;
}

/// Trap points (4.7-shaped, from the robot's centre) and, while escaping, the tangential field.
Eigen::Vector2d escapeForce(const EscapeParams& params, const ControlContext& context,
                            std::span<const Eigen::Vector2d> traps,
                            const Eigen::Vector2d& repulsion, const Eigen::Vector2d& attraction) {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  const Eigen::Vector2d robot = context.pose.translation();
  for (const Eigen::Vector2d& trap : traps) {
    const Eigen::Vector2d d = robot - trap;
    const double n = d.norm();
    if (n >= params.trap_radius_m) continue;
    Eigen::Vector2d e;
    if (n > 1e-6) {
      e = d / n;
    } else if (attraction.norm() > 1e-12) {
      e = -attraction.normalized();
    } else {
      continue;
    }
    // rho at least 0.3 m: the robot sits on its trap, whose direction is odometry noise, and
    // 0.1 m gave ~440 per trap (H3: it pushed the robot into a box).
    force += field::classicRepulsion({e, std::max(n, 0.3)}, params.trap_gain, params.trap_radius_m);
  }
  if (context.escaping) {
    const Eigen::Vector2d perpendicular(-repulsion.y(), repulsion.x());
    force += params.tangential_gain * static_cast<double>(context.escape_side) * perpendicular;
  }
  return force;
}

/// Speed = min(1, |F| / full_speed_force) of the twist's (off when full_speed_force is 0).
void scaleByForce(Twist2& twist, const Eigen::Vector2d& total, double full_speed_force) {
  if (full_speed_force <= 0.0) return;
  const double scale = std::min(1.0, total.norm() / full_speed_force);
  twist.vx *= scale;
  twist.vy *= scale;
}

/// The approach-speed limit (docs/control.md): towards the nearest point of each sector, at
/// most (clearance - margin) / time, so the robot brakes to a stop margin_m short of it within
/// time_s instead of driving on until the monitor stops it.
void limitApproach(Twist2& twist, const Nearest& nearest, double time_s, double margin_m) {
  if (time_s <= 0.0) return;
  Eigen::Vector2d v(twist.vx, twist.vy);
  for (std::size_t k = 0; k < Nearest::kSectors; ++k) {
    if (!std::isfinite(nearest.sector_m[k])) continue;
    const Eigen::Vector2d& toward = nearest.sector_toward[k];
    const double approach = v.dot(toward);
    const double cap = std::max(0.0, nearest.sector_m[k] - margin_m) / time_s;
    if (approach > cap) v -= (approach - cap) * toward;
  }
  twist.vx = v.x();
  twist.vy = v.y();
}

}  // namespace

std::string_view toString(DynamicForm form) {
  return form == DynamicForm::kDerived ? "derived" : "printed";
}

namespace field {

Eigen::Vector2d classicAttraction(const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                                  double k) {
  return k * (goal - robot);  // (4.5)
}

Eigen::Vector2d classicRepulsion(const FieldPoint& point, double eta, double rho0_m) {
  if (point.rho_m > rho0_m) return Eigen::Vector2d::Zero();
  // (4.7): eta (1/rho - 1/rho0) e_iR / rho^2.
  return eta * (1.0 / point.rho_m - 1.0 / rho0_m) / (point.rho_m * point.rho_m) * point.e_ir;
}

Attraction attraction(const Eigen::Vector2d& robot, const Eigen::Vector2d& local_goal,
                      const Eigen::Vector2d& goal, double p, double g) {
  // (4.12): -grad of (4.11) U = p rho^2(X_R, X_PG) + g rho^2(X_R, X_G).
  return {-2.0 * p * (robot - local_goal), -2.0 * g * (robot - goal)};
}

Repulsion repulsion(const FieldPoint& point, const Eigen::Vector2d& robot,
                    const Eigen::Vector2d& local_goal, const Eigen::Vector2d& goal, double p,
                    double g, double eta_x, double rho0_m) {
  if (point.rho_m > rho0_m) return {};
  const double wp = p / (p + g);
  const double wg = g / (p + g);
  // (4.14)'s bracket: the goal distances weighted as the attraction weighs them.
  const double weighted =
      wp * (robot - local_goal).squaredNorm() + wg * (robot - goal).squaredNorm();
  const double k = 1.0 / point.rho_m - 1.0 / rho0_m;
  Repulsion r;
  // (4.15), first term: along e_iR, from the obstacle to the robot.
  r.away = eta_x * k * weighted / (point.rho_m * point.rho_m) * point.e_ir;
  // (4.15), second term, with (X_G, X_R) read as X_G - X_R: towards the weighted goals.
  r.toward_goals = eta_x * k * k * (wp * (local_goal - robot) + wg * (goal - robot));
  return r;
}

Dynamic dynamic(const FieldPoint& point, const Eigen::Vector2d& robot_velocity,
                const Eigen::Vector2d& obstacle_velocity, double eta_v, double rho0_m,
                DynamicForm form) {
  Dynamic d;
  if (point.rho_m > rho0_m) return d;
  const Eigen::Vector2d relative = robot_velocity - obstacle_velocity;  // V_R - V_i
  const Eigen::Vector2d e_ri = -point.e_ir;                             // robot -> obstacle
  d.v_ri_mps = relative.dot(e_ri);                                      // (4.16) V_Ri
  if (form == DynamicForm::kDerived && d.v_ri_mps <= 0.0) return d;     // (4.16): V_Ri > 0 only
  const Eigen::Vector2d perpendicular = relative - d.v_ri_mps * e_ri;   // V_Ri_perp e_Ri_perp
  d.perpendicular = eta_v * perpendicular / point.rho_m;                // -grad_X (eta_V V_Ri)
  d.along = eta_v * point.e_ir;                                         // -grad_V (eta_V V_Ri)
  return d;
}

}  // namespace field

std::vector<std::string> EscapeParams::validate() const {
  std::vector<std::string> errors;
  nonNegative(errors, trap_gain, "escape.trap_gain");
  positive(errors, trap_radius_m, "escape.trap_radius_m");
  nonNegative(errors, tangential_gain, "escape.tangential_gain");
  return errors;
}

std::vector<std::string> DapfParams::validate() const {
  std::vector<std::string> errors;
  nonNegative(errors, p, "p");
  nonNegative(errors, g, "g");
  if (!(p + g > 0.0)) errors.emplace_back("p + g must be > 0");
  nonNegative(errors, eta_x, "eta_x");
  positive(errors, rho0_m, "rho0_m");
  nonNegative(errors, eta_v, "eta_v");
  positive(errors, rho0_dynamic_m, "rho0_dynamic_m");
  positive(errors, min_distance_m, "min_distance_m");
  if (min_distance_m >= rho0_m) errors.emplace_back("min_distance_m must be < rho0_m");
  nonNegative(errors, full_speed_force, "full_speed_force");
  nonNegative(errors, goal_factor_cap_m, "goal_factor_cap_m");
  nonNegative(errors, dynamic_min_sin, "dynamic_min_sin");
  if (!(sidestep_yield > 0.0 && sidestep_yield <= 1.0)) {
    errors.emplace_back("sidestep_yield must be in (0, 1]");
  }
  for (const auto& e : escape.validate())
    errors.push_back(e);
  return errors;
}

std::vector<std::string> ApfParams::validate() const {
  std::vector<std::string> errors;
  positive(errors, k, "k");
  nonNegative(errors, eta, "eta");
  positive(errors, rho0_m, "rho0_m");
  positive(errors, min_distance_m, "min_distance_m");
  if (min_distance_m >= rho0_m) errors.emplace_back("min_distance_m must be < rho0_m");
  nonNegative(errors, full_speed_force, "full_speed_force");
  for (const auto& e : escape.validate())
    errors.push_back(e);
  return errors;
}

DapfController::DapfController(ControllerParams params, DapfParams dapf)
    : Controller(checked(std::move(params), dapf, "dapf parameters")), dapf_(dapf) {}

Eigen::Vector2d DapfController::sidestep(const Obstacle& track, const Eigen::Vector2d& robot,
                                         const Eigen::Matrix2d& rotation,
                                         const Eigen::Vector2d& relative, double rho_m,
                                         const Eigen::Vector2d& repulsion) {
  // Head-on, V_perp of (4.17) vanishes and its sign follows the measurement noise, so the
  // robot would stall on the obstacle's line or swap sides. Instead it steps aside, across the
  // line the obstacle comes along (its velocity, or V_R - V_i when it barely moves), to one
  // side chosen per encounter: the side the robot already is on when it is clearly off the
  // line, else the side the static repulsion pushes to (the freer one), else the right. The
  // push is eta_V v dynamic_min_sin / max(rho, 0.1 m), v the larger of |V_R - V_i| and |V_i|,
  // and it fades out as the robot gets clear (docs/control.md).
  const double obstacle_speed = track.velocity_mps.norm();
  const Eigen::Vector2d along = obstacle_speed > 0.1
                                    ? Eigen::Vector2d(-track.velocity_mps / obstacle_speed)
                                    : Eigen::Vector2d(relative.normalized());
  const Eigen::Vector2d left(-along.y(), along.x());
  const double offset = (robot - track.position_m).dot(left);
  if (dynamic_side_ == 0) {
    const double free_side = repulsion.dot(left);
    if (std::abs(offset) > 0.1) {
      dynamic_side_ = offset > 0.0 ? 1 : -1;
    } else if (std::abs(free_side) > 0.2 * repulsion.norm() && std::abs(free_side) > 1e-3) {
      dynamic_side_ = free_side > 0.0 ? 1 : -1;
    } else {
      dynamic_side_ = -1;  // keep right
    }
  }
  const double side = static_cast<double>(dynamic_side_);
  double half_width = 0.0;
  for (const Eigen::Vector2d& v : footprint().polygon())
    half_width = std::max(half_width, std::abs((rotation * v).dot(left)));
  // 0.15 m beyond the disc: the tracker's radius of a box seen from one side is short of its
  // half-diagonal.
  const double deficit = half_width + track.radius_m + 0.15 - side * offset;
  if (deficit <= 0.0) return Eigen::Vector2d::Zero();  // clear of its line
  const double speed = std::max(relative.norm(), obstacle_speed);
  return dapf_.eta_v * speed * dapf_.dynamic_min_sin / std::max(rho_m, 0.1) *
         std::min(1.0, deficit / 0.1) * side * left;
}

Proposal DapfController::propose(const ControlContext& context) {
  Proposal proposal;
  ForceTerms& f = proposal.forces;
  const Pose2Frame frame(context.pose);
  const Eigen::Vector2d& robot = frame.robot;
  const Eigen::Vector2d& local_goal = context.local_goal.position_m;
  const Eigen::Vector2d& goal = context.goal_m;

  const field::Attraction att = field::attraction(robot, local_goal, goal, dapf_.p, dapf_.g);
  f.attraction_local = att.local;
  f.attraction_goal = att.goal;

  // The goal as the goal factor of (4.14) sees it: at most goal_factor_cap_m away.
  Eigen::Vector2d factor_goal = goal;
  const double goal_distance = (goal - robot).norm();
  if (dapf_.goal_factor_cap_m > 0.0 && goal_distance > dapf_.goal_factor_cap_m) {
    factor_goal = robot + (goal - robot) * (dapf_.goal_factor_cap_m / goal_distance);
  }
  // The band the footprint sweeps towards the local goal: direction u, normal n, half-width.
  const Eigen::Vector2d to_local = local_goal - robot;
  const bool band = dapf_.beside_margin_m >= 0.0 && to_local.norm() > 1e-6;
  Eigen::Vector2d u = Eigen::Vector2d::UnitX();
  Eigen::Vector2d n = Eigen::Vector2d::UnitY();
  double half_width = 0.0;
  if (band) {
    u = to_local.normalized();
    n = {-u.y(), u.x()};
    for (const Eigen::Vector2d& v : footprint().polygon())
      half_width = std::max(half_width, std::abs(frame.toOdom(v).dot(n)));
    half_width += dapf_.beside_margin_m;
  }
  Nearest nearest;
  FieldPoint point;
  // One pass over the points, no allocation: the footprint distance and (4.15) per point.
  for (const Eigen::Vector2d& p : obstacles()) {
    if (!fieldPoint(footprint(), frame, p, 0.0, dapf_.rho0_m, params().slow_distance_m,
                    dapf_.min_distance_m, point, nearest)) {
      continue;
    }
    field::Repulsion r = field::repulsion(point, robot, local_goal, factor_goal, dapf_.p, dapf_.g,
                                          dapf_.eta_x, dapf_.rho0_m);
    if (band && std::abs((p - robot).dot(n)) > half_width) {
      const double back = r.away.dot(u);
      if (back < 0.0) r.away -= back * u;  // passed beside: no push back along the way
    }
    if ((p - robot).dot(sidestep_dir_) > 0.0) {
      // On the side the robot steps to for a moving obstacle: it yields closer to it.
      r.away *= dapf_.sidestep_yield;
      r.toward_goals *= dapf_.sidestep_yield;
    }
    f.repulsion += r.away;
    f.repulsion_goal += r.toward_goals;
  }
  // The velocity term (4.16-4.17) from the tracks, each as a disc of its radius.
  bool any_approaching = false;
  if (dapf_.eta_v > 0.0) {
    Nearest unused;
    for (const Obstacle& track : tracks()) {
      if (!fieldPoint(footprint(), frame, track.position_m, track.radius_m, dapf_.rho0_dynamic_m,
                      0.0, dapf_.min_distance_m, point, unused)) {
        continue;
      }
      // rho from the footprint, but the line of V_Ri joins the centres (the thesis's X_R): a
      // flat front edge would otherwise align e_Ri with a head-on V_R - V_i and remove the
      // perpendicular term that steers around.
      const Eigen::Vector2d centres = robot - track.position_m;
      if (centres.norm() > 1e-9) point.e_ir = centres.normalized();
      // The obstacle itself closing in keeps the term on while the robot backs off faster than
      // it comes (V_Ri <= 0 by the robot's own retreat would switch it off and on each cycle).
      const bool obstacle_closing =
          dapf_.gate_on_obstacle_speed && track.velocity_mps.dot(point.e_ir) > 0.0;
      const DynamicForm form = obstacle_closing ? DynamicForm::kPrinted : dapf_.dynamic_form;
      field::Dynamic d = field::dynamic(point, context.velocity_mps, track.velocity_mps,
                                        dapf_.eta_v, dapf_.rho0_dynamic_m, form);
      const Eigen::Vector2d relative = context.velocity_mps - track.velocity_mps;
      const double speed = relative.norm();
      if (d.along.squaredNorm() > 0.0 && (d.v_ri_mps > 0.0 || obstacle_closing)) {
        any_approaching = true;
        if (dapf_.dynamic_min_sin > 0.0 && std::max(speed, track.velocity_mps.norm()) > 1e-6) {
          d.perpendicular =
              sidestep(track, robot, frame.rotation, relative, point.rho_m, f.repulsion);
        }
      }
      f.dynamic_perpendicular += d.perpendicular;
      f.dynamic_along += d.along;
    }
  }
  if (!any_approaching) dynamic_side_ = 0;
  sidestep_dir_ = f.dynamic_perpendicular.norm() > 1e-9 && dynamic_side_ != 0
                      ? Eigen::Vector2d(f.dynamic_perpendicular.normalized())
                      : Eigen::Vector2d::Zero();
  // While stepping aside, the local goal does not pull back across (a path replanned around
  // the moving obstacle swings from one side to the other).
  const double against = f.attraction_local.dot(sidestep_dir_);
  if (against < 0.0) f.attraction_local -= against * sidestep_dir_;
  f.escape = escapeForce(dapf_.escape, context, traps(), f.repulsion,
                         f.attraction_local + f.attraction_goal);
  f.total = f.attraction_local + f.attraction_goal + f.repulsion + f.repulsion_goal +
            f.dynamic_perpendicular + f.dynamic_along + f.escape;
  proposal.min_clearance_m = nearest.distance_m;
  proposal.twist = forceToTwist(f.total, context, nearest.distance_m, nearest.e_ir);
  scaleByForce(proposal.twist, f.total, dapf_.full_speed_force);
  limitApproach(proposal.twist, nearest, params().approach_time_s, params().approach_margin_m);
  return proposal;
}

ApfController::ApfController(ControllerParams params, ApfParams apf)
    : Controller(checked(std::move(params), apf, "apf parameters")), apf_(apf) {}

Proposal ApfController::propose(const ControlContext& context) {
  Proposal proposal;
  ForceTerms& f = proposal.forces;
  const Pose2Frame frame(context.pose);
  const Eigen::Vector2d target =
      apf_.attract_local_goal ? context.local_goal.position_m : context.goal_m;
  f.attraction_goal = field::classicAttraction(frame.robot, target, apf_.k);  // (4.5)
  Nearest nearest;
  FieldPoint point;
  for (const Eigen::Vector2d& p : obstacles()) {
    if (!fieldPoint(footprint(), frame, p, 0.0, apf_.rho0_m, params().slow_distance_m,
                    apf_.min_distance_m, point, nearest)) {
      continue;
    }
    f.repulsion += field::classicRepulsion(point, apf_.eta, apf_.rho0_m);  // (4.7)
  }
  f.escape = escapeForce(apf_.escape, context, traps(), f.repulsion, f.attraction_goal);
  f.total = f.attraction_goal + f.repulsion + f.escape;  // (4.8)
  proposal.min_clearance_m = nearest.distance_m;
  proposal.twist = forceToTwist(f.total, context, nearest.distance_m, nearest.e_ir);
  scaleByForce(proposal.twist, f.total, apf_.full_speed_force);
  limitApproach(proposal.twist, nearest, params().approach_time_s, params().approach_margin_m);
  return proposal;
}

}  // namespace amr::control
