#pragma once

// The potential-field controllers of thesis 4.2 (docs/control.md): the classic APF (4.4-4.8)
// and the DAPF with local goal, goal-weighted repulsion and the relative-velocity term
// (4.11-4.17). DAPF with eta_v = 0 is the static DAPF. Forces are in odom; distances are from
// the footprint polygon (the gradient of the distance to the nearest footprint point under a
// translation of the robot is the unit vector e_iR from the obstacle to that point).

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/control/controller.hpp"

namespace amr::control {

/// Which gradient of (4.16) the velocity term uses (docs/control.md, "The dynamic term").
enum class DynamicForm : std::uint8_t {
  kDerived,  // -grad_X - grad_V of (4.16): only while V_Ri > 0 (approaching), as (4.16) says
  kPrinted,  // (4.17) as printed: both velocity terms whenever rho <= rho0, whatever V_Ri
};
std::string_view toString(DynamicForm form);

/// The field's inputs for one obstacle point, all in odom.
struct FieldPoint {
  Eigen::Vector2d e_ir = Eigen::Vector2d::Zero();  // unit vector from the obstacle to the robot
  double rho_m = 0.0;                              // footprint distance (clamped > 0)
};

namespace field {

/// (4.5) F_att = k (X_G - X_R).
Eigen::Vector2d classicAttraction(const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                                  double k);
/// (4.7) eta (1/rho - 1/rho0) e_iR / rho^2 within rho0, else 0.
Eigen::Vector2d classicRepulsion(const FieldPoint& point, double eta, double rho0_m);

struct Attraction {
  Eigen::Vector2d local = Eigen::Vector2d::Zero();  // -2p (X_R - X_PG)
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();   // -2g (X_R - X_G)
};
/// (4.12) F_att = -2p (X_R - X_PG) - 2g (X_R - X_G).
Attraction attraction(const Eigen::Vector2d& robot, const Eigen::Vector2d& local_goal,
                      const Eigen::Vector2d& goal, double p, double g);

struct Repulsion {
  Eigen::Vector2d away = Eigen::Vector2d::Zero();          // along e_iR
  Eigen::Vector2d toward_goals = Eigen::Vector2d::Zero();  // towards the weighted goals
};
/// (4.15) with (X_G, X_R) read as X_G - X_R, within rho0 (else zero):
///   eta (1/rho - 1/rho0) D / rho^2 e_iR + eta (1/rho - 1/rho0)^2 (p'(X_PG - X_R) + g'(X_G - X_R))
/// where D = p' rho^2(X_R, X_PG) + g' rho^2(X_R, X_G), p' = p/(p+g), g' = g/(p+g).
Repulsion repulsion(const FieldPoint& point, const Eigen::Vector2d& robot,
                    const Eigen::Vector2d& local_goal, const Eigen::Vector2d& goal, double p,
                    double g, double eta_x, double rho0_m);

struct Dynamic {
  Eigen::Vector2d perpendicular = Eigen::Vector2d::Zero();  // eta_V V_Ri_perp e_Ri_perp / rho
  Eigen::Vector2d along = Eigen::Vector2d::Zero();          // eta_V e_iR
  double v_ri_mps = 0.0;  // V_Ri = (V_R - V_i)^T e_Ri, > 0 when closing in
};
/// The velocity part of (4.17) for one obstacle within rho0: V_Ri = (V_R - V_i)^T e_Ri with
/// e_Ri = -e_iR; -grad_X(eta_V V_Ri) = eta_V V_perp / rho, -grad_V(eta_V V_Ri) = eta_V e_iR.
/// kDerived: zero unless V_Ri > 0; kPrinted: whenever rho <= rho0.
Dynamic dynamic(const FieldPoint& point, const Eigen::Vector2d& robot_velocity,
                const Eigen::Vector2d& obstacle_velocity, double eta_v, double rho0_m,
                DynamicForm form);

}  // namespace field

/// The escape terms shared by both field controllers while a trap is being escaped.
struct EscapeParams {
  // Each trap (where the robot was trapped) repels like a point obstacle of (4.7) within
  // trap_radius_m of the robot's centre.
  double trap_gain = 0.5;
  double trap_radius_m = 0.8;
  // Tangential field: the repulsion turned by 90 degrees (towards the local goal's side), times
  // this gain, while escaping.
  double tangential_gain = 1.0;

  std::vector<std::string> validate() const;
};

struct DapfParams {
  double p = 1.0;        // local-goal attraction gain (4.11)
  double g = 0.05;       // final-goal attraction gain (4.11)
  double eta_x = 0.002;  // repulsion gain per obstacle point (4.13-4.15)
  double rho0_m = 0.6;   // influence distance from the footprint
  double eta_v = 5.0;    // relative-velocity gain (4.16-4.17); 0: the static DAPF
  // Influence distance of the velocity term (from the footprint to the track's disc). (4.16)
  // uses rho0 for it too (set them equal for the printed field); closing at 1 m/s, rho0 = 0.6 m
  // leaves 0.6 s to react, and stepping 0.6 m aside in a corridor takes about 1.5 s, so it
  // reaches 3 m by default.
  double rho0_dynamic_m = 3.0;
  DynamicForm dynamic_form = DynamicForm::kDerived;
  double min_distance_m = 0.02;  // rho is clamped here (a point on or inside the footprint)
  // Speed = max speed * min(1, |F| / full_speed_force) (after the clearance and goal factors),
  // so the robot slows where the forces cancel; 0: always the full (scaled) speed.
  double full_speed_force = 0.5;
  // The goal factor D of (4.14) sees the final goal at most this far (the goal is moved onto
  // the circle of this radius around the robot for the repulsion only); 0: no cap. Uncapped, D
  // grows with the square of the goal distance, so the same wall repels 25 m from the goal
  // ten times as hard as 5 m from it (docs/control.md).
  double goal_factor_cap_m = 3.0;
  // A point beside the band the footprint sweeps towards the local goal (farther sideways than
  // the footprint's half-width across that direction plus this margin) is passed, not met: its
  // repulsion keeps only the sideways part and the part that pushes forward, so the faces
  // beside a gap the robot fits through do not hold it back (docs/control.md). Negative: off.
  double beside_margin_m = 0.0;
  // Head-on encounters (docs/control.md): while a track closes in, the perpendicular term is
  // replaced by a sidestep across the obstacle's line, to one side chosen per encounter, of
  // eta_V v dynamic_min_sin / max(rho, 0.1 m) until the robot is clear of that line; 0: (4.17)'s
  // V_perp.
  double dynamic_min_sin = 2.0;
  // The velocity term also while the track itself closes in (V_i towards the robot), whatever
  // V_Ri: the robot backing off faster than it comes would otherwise switch it on and off.
  bool gate_on_obstacle_speed = true;
  // While stepping aside, the repulsion of the points on that side is scaled by this, so the
  // robot makes room next to a wall (they still repel; the approach limit and the monitor
  // still apply). 1: off.
  double sidestep_yield = 0.1;
  EscapeParams escape;

  std::vector<std::string> validate() const;
};

struct ApfParams {
  double k = 1.0;      // attraction gain (4.4-4.5)
  double eta = 0.002;  // repulsion gain per point (4.6-4.7)
  double rho0_m = 0.6;
  // false: the thesis's classic APF, attracted by the final goal only; true: by the local goal
  // (the path-following variant, still without the goal factor of 4.9).
  bool attract_local_goal = false;
  double min_distance_m = 0.02;
  double full_speed_force = 0.5;
  EscapeParams escape;

  std::vector<std::string> validate() const;
};

class DapfController final : public Controller {
 public:
  /// Throws std::invalid_argument when either validate() reports errors.
  DapfController(ControllerParams params, DapfParams dapf);
  std::string_view name() const override { return "dapf"; }
  const DapfParams& dapfParams() const { return dapf_; }

 protected:
  Proposal propose(const ControlContext& context) override;
  // The refuge uses the tracks' velocities: not the static DAPF's (eta_v = 0).
  bool yieldsToTracks() const override { return dapf_.eta_v > 0.0; }

 private:
  Eigen::Vector2d sidestep(const Obstacle& track, const Eigen::Vector2d& robot,
                           const Eigen::Matrix2d& rotation, const Eigen::Vector2d& relative,
                           double rho_m, const Eigen::Vector2d& repulsion);

  DapfParams dapf_;
  int dynamic_side_ = 0;  // +1: left of the obstacle's line, -1: right, 0: no encounter
  Eigen::Vector2d sidestep_dir_ = Eigen::Vector2d::Zero();  // last cycle's, odom
};

class ApfController final : public Controller {
 public:
  ApfController(ControllerParams params, ApfParams apf);
  std::string_view name() const override { return "apf"; }

 protected:
  Proposal propose(const ControlContext& context) override;

 private:
  ApfParams apf_;
};

}  // namespace amr::control
