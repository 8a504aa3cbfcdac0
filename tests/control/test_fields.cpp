// Each field term against values worked out by hand from the thesis's equations (4.5), (4.7),
// (4.12), (4.15), (4.17), and the derived terms against a numerical gradient of the potentials
// (4.14) and (4.16). Then the same terms as a controller sums them, with the footprint distance.

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/potential_field.hpp"

namespace amr::control {
namespace {

constexpr double kTol = 1e-9;

void expectVector(const Eigen::Vector2d& actual, double x, double y, double tol = kTol) {
  EXPECT_NEAR(actual.x(), x, tol);
  EXPECT_NEAR(actual.y(), y, tol);
}

TEST(FieldTerms, ClassicAttraction) {
  // (4.5) k (X_G - X_R) = 0.5 * ((4, 6) - (1, 2)) = (1.5, 2).
  expectVector(field::classicAttraction({1, 2}, {4, 6}, 0.5), 1.5, 2.0);
}

TEST(FieldTerms, ClassicRepulsion) {
  // (4.7) eta (1/rho - 1/rho0) e / rho^2 = 0.1 * (4 - 2) / 0.0625 = 3.2 along e = (1, 0).
  expectVector(field::classicRepulsion({{1, 0}, 0.25}, 0.1, 0.5), 3.2, 0.0);
  // Beyond rho0 nothing.
  expectVector(field::classicRepulsion({{1, 0}, 0.51}, 0.1, 0.5), 0.0, 0.0);
}

TEST(FieldTerms, ImprovedAttraction) {
  // (4.12) robot (1, 1), local goal (2, 1), goal (5, 5), p = 1, g = 0.5:
  //   -2 * 1 * ((1, 1) - (2, 1)) = (2, 0);  -2 * 0.5 * ((1, 1) - (5, 5)) = (4, 4).
  const field::Attraction a = field::attraction({1, 1}, {2, 1}, {5, 5}, 1.0, 0.5);
  expectVector(a.local, 2.0, 0.0);
  expectVector(a.goal, 4.0, 4.0);
}

TEST(FieldTerms, GoalWeightedRepulsion) {
  // (4.15) robot (0, 0), local goal (1, 0), goal (3, 4), p = g = 1 (p' = g' = 0.5),
  // obstacle below the robot: e_iR = (0, 1), rho = 0.5, rho0 = 1, eta_x = 0.2.
  //   D = 0.5 * 1^2 + 0.5 * 5^2 = 13;  k = 1/0.5 - 1/1 = 1
  //   away = 0.2 * 1 * 13 / 0.25 * (0, 1) = (0, 10.4)
  //   toward = 0.2 * 1^2 * (0.5 * (1, 0) + 0.5 * (3, 4)) = (0.4, 0.4)
  const field::Repulsion r =
      field::repulsion({{0, 1}, 0.5}, {0, 0}, {1, 0}, {3, 4}, 1.0, 1.0, 0.2, 1.0);
  expectVector(r.away, 0.0, 10.4);
  expectVector(r.toward_goals, 0.4, 0.4);
  const field::Repulsion outside =
      field::repulsion({{0, 1}, 1.01}, {0, 0}, {1, 0}, {3, 4}, 1.0, 1.0, 0.2, 1.0);
  expectVector(outside.away + outside.toward_goals, 0.0, 0.0);
}

TEST(FieldTerms, GoalWeightedRepulsionIsMinusTheGradientOf414) {
  // A point obstacle (rho = |X_R - X_i|): (4.15) must equal -grad of (4.14) numerically.
  const Eigen::Vector2d obstacle(0.3, -0.2);
  const Eigen::Vector2d local_goal(1.5, 0.4);
  const Eigen::Vector2d goal(4.0, 3.0);
  const double p = 1.0;
  const double g = 0.3;
  const double eta = 0.05;
  const double rho0 = 0.8;
  const auto potential = [&](const Eigen::Vector2d& x) {
    const double rho = (x - obstacle).norm();
    const double k = 1.0 / rho - 1.0 / rho0;
    return 0.5 * eta * k * k *
           (p / (p + g) * (x - local_goal).squaredNorm() + g / (p + g) * (x - goal).squaredNorm());
  };
  const Eigen::Vector2d robot(0.1, 0.15);
  const double h = 1e-6;
  const Eigen::Vector2d numeric(
      -(potential(robot + Eigen::Vector2d(h, 0)) - potential(robot - Eigen::Vector2d(h, 0))) /
          (2 * h),
      -(potential(robot + Eigen::Vector2d(0, h)) - potential(robot - Eigen::Vector2d(0, h))) /
          (2 * h));
  const double rho = (robot - obstacle).norm();
  const field::Repulsion r =
      field::repulsion({(robot - obstacle) / rho, rho}, robot, local_goal, goal, p, g, eta, rho0);
  expectVector(r.away + r.toward_goals, numeric.x(), numeric.y(), 1e-5 * numeric.norm());
}

TEST(FieldTerms, DynamicTermApproaching) {
  // Obstacle on +x of the robot: e_iR = (-1, 0), e_Ri = (1, 0), rho = 0.5, rho0 = 1, eta_V = 2.
  // V_R = (1, 0), V_i = (-0.5, 0.5): V_R - V_i = (1.5, -0.5), V_Ri = 1.5 > 0,
  //   V_perp = (1.5, -0.5) - 1.5 (1, 0) = (0, -0.5)
  //   eta_V V_perp / rho = 2 * (0, -0.5) / 0.5 = (0, -2)      (away from the obstacle's side)
  //   eta_V e_iR = (-2, 0)                                     (back off)
  for (const DynamicForm form : {DynamicForm::kDerived, DynamicForm::kPrinted}) {
    const field::Dynamic d = field::dynamic({{-1, 0}, 0.5}, {1, 0}, {-0.5, 0.5}, 2.0, 1.0, form);
    EXPECT_NEAR(d.v_ri_mps, 1.5, kTol);
    expectVector(d.perpendicular, 0.0, -2.0);
    expectVector(d.along, -2.0, 0.0);
  }
}

TEST(FieldTerms, DynamicTermRecedingDependsOnTheForm) {
  // V_i = (2, 0): V_R - V_i = (-1, 0), V_Ri = -1 <= 0: (4.16) has no velocity term, so the
  // derived gradient is zero; (4.17) as printed still pushes back with eta_V e_iR = (-2, 0)
  // (V_perp = (-1, 0) - (-1)(1, 0) = 0).
  const field::Dynamic derived =
      field::dynamic({{-1, 0}, 0.5}, {1, 0}, {2, 0}, 2.0, 1.0, DynamicForm::kDerived);
  EXPECT_NEAR(derived.v_ri_mps, -1.0, kTol);
  expectVector(derived.perpendicular + derived.along, 0.0, 0.0);
  const field::Dynamic printed =
      field::dynamic({{-1, 0}, 0.5}, {1, 0}, {2, 0}, 2.0, 1.0, DynamicForm::kPrinted);
  expectVector(printed.perpendicular, 0.0, 0.0);
  expectVector(printed.along, -2.0, 0.0);
  // Beyond rho0: nothing in either form.
  const field::Dynamic far =
      field::dynamic({{-1, 0}, 1.2}, {1, 0}, {-1, 0}, 2.0, 1.0, DynamicForm::kPrinted);
  expectVector(far.perpendicular + far.along, 0.0, 0.0);
}

TEST(FieldTerms, DynamicPerpendicularTermIsMinusTheGradientOfVRi) {
  // -grad_X of eta_V V_Ri, V_Ri = (V_R - V_i)^T (X_i - X_R) / |X_i - X_R|, numerically.
  const Eigen::Vector2d obstacle(0.6, 0.25);
  const Eigen::Vector2d relative(0.7, -0.3);
  const double eta_v = 1.3;
  const auto potential = [&](const Eigen::Vector2d& x) {
    return eta_v * relative.dot((obstacle - x).normalized());
  };
  const Eigen::Vector2d robot(0.05, -0.1);
  const double h = 1e-6;
  const Eigen::Vector2d numeric(
      -(potential(robot + Eigen::Vector2d(h, 0)) - potential(robot - Eigen::Vector2d(h, 0))) /
          (2 * h),
      -(potential(robot + Eigen::Vector2d(0, h)) - potential(robot - Eigen::Vector2d(0, h))) /
          (2 * h));
  const double rho = (robot - obstacle).norm();
  const field::Dynamic d = field::dynamic({(robot - obstacle) / rho, rho}, relative, {0, 0}, eta_v,
                                          1.0, DynamicForm::kDerived);
  ASSERT_GT(d.v_ri_mps, 0.0);
  expectVector(d.perpendicular, numeric.x(), numeric.y(), 1e-6);
  // -grad_V of eta_V V_Ri is -eta_V e_Ri = eta_V e_iR.
  expectVector(d.along, eta_v * (robot - obstacle).x() / rho, eta_v * (robot - obstacle).y() / rho);
}

// The controller's sums, with distances from the footprint polygon (0.742 x 0.570 m).
class DapfForces : public ::testing::Test {
 protected:
  static DapfParams dapf() {
    DapfParams d;
    d.p = 1.0;
    d.g = 1.0;
    d.eta_x = 0.01;
    d.rho0_m = 0.6;
    d.eta_v = 1.5;
    d.goal_factor_cap_m = 0.0;  // the goal factor as printed (4.14), not capped
    d.dynamic_min_sin = 0.0;    // and V_perp of (4.17) alone
    d.gate_on_obstacle_speed = false;
    return d;
  }
  static std::vector<Pose2> straightPath(double yaw) {
    std::vector<Pose2> path;
    for (int i = 0; i <= 50; ++i) {
      path.push_back({0.1 * i * std::cos(yaw), 0.1 * i * std::sin(yaw), yaw});
    }
    return path;
  }
};

TEST_F(DapfForces, OnePointInFrontOfTheFootprint) {
  // Robot at the origin, yaw 0; path along +x to (5, 0); local goal (1.5, 0) (radius 1.5).
  // The point (0.671, 0) is 0.3 m ahead of the front edge (x = 0.371): rho = 0.3, e_iR = (-1, 0).
  //   p' = g' = 0.5;  D = 0.5 * 1.5^2 + 0.5 * 5^2 = 13.625;  k = 1/0.3 - 1/0.6 = 5/3
  //   away = 0.01 * 5/3 * 13.625 / 0.09 = 2.523148 along (-1, 0)
  //   toward = 0.01 * 25/9 * (0.5 * (1.5, 0) + 0.5 * (5, 0)) = (0.090278, 0)
  //   attraction (4.12): -2 (X_R - X_PG) = (3, 0), -2 (X_R - X_G) = (10, 0)
  DapfController controller({}, dapf());
  const auto path = straightPath(0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {});
  const std::vector<Eigen::Vector2d> points{{0.671, 0.0}};
  controller.setObstacles(points);
  const ControlOutput out = controller.update(0.05);
  expectVector(out.local_goal_m, 1.5, 0.0, 1e-9);
  expectVector(out.forces.attraction_local, 3.0, 0.0, 1e-9);
  expectVector(out.forces.attraction_goal, 10.0, 0.0, 1e-9);
  expectVector(out.forces.repulsion, -0.01 * (5.0 / 3.0) * 13.625 / 0.09, 0.0, 1e-9);
  EXPECT_NEAR(out.forces.repulsion.x(), -2.523148, 1e-6);
  expectVector(out.forces.repulsion_goal, 0.01 * 25.0 / 9.0 * 3.25, 0.0, 1e-9);
  EXPECT_NEAR(out.forces.repulsion_goal.x(), 0.090278, 1e-6);
  EXPECT_NEAR(out.min_clearance_m, 0.3, 1e-9);
  expectVector(out.forces.total, 3.0 + 10.0 - 2.523148148148148 + 0.09027777777777778, 0.0, 1e-9);
}

TEST_F(DapfForces, RotatedRobotMeasuresInItsBodyFrame) {
  // The same scene turned by 90 degrees: the point 0.3 m ahead of the front edge lies at
  // (0, 0.671) in odom, so e_iR = (0, -1) and every force turns with it.
  DapfController controller({}, dapf());
  const double yaw = std::numbers::pi / 2;
  const auto path = straightPath(yaw);
  controller.setPath(path);
  controller.setState({0, 0, yaw}, {});
  const std::vector<Eigen::Vector2d> points{{0.0, 0.671}};
  controller.setObstacles(points);
  const ControlOutput out = controller.update(0.05);
  expectVector(out.forces.repulsion, 0.0, -2.523148148148148, 1e-9);
  expectVector(out.forces.repulsion_goal, 0.0, 0.09027777777777778, 1e-9);
  // Body frame command: forward (+x body), the force's direction.
  EXPECT_GT(out.twist.vx, 0.0);
  EXPECT_NEAR(out.twist.vy, 0.0, 1e-12);
}

TEST_F(DapfForces, TrackGivesTheVelocityTerm) {
  // A track of radius 0.3 centred at (1.171, 0): footprint distance 0.8 - 0.3 = 0.5 <= rho0.
  // Robot body twist (0.5, 0), yaw 0; track velocity (-0.5, 0.1):
  //   V_R - V_i = (1.0, -0.1), e_Ri = (1, 0), V_Ri = 1.0, V_perp = (0, -0.1)
  //   eta_V V_perp / rho = 1.5 * (0, -0.1) / 0.5 = (0, -0.3);  eta_V e_iR = (-1.5, 0)
  DapfController controller({}, dapf());
  const auto path = straightPath(0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {0.5, 0, 0});
  const std::vector<Obstacle> tracks{{{1.171, 0.0}, {-0.5, 0.1}, 0.3}};
  controller.setTracks(tracks);
  const ControlOutput out = controller.update(0.05);
  expectVector(out.forces.dynamic_perpendicular, 0.0, -0.3, 1e-9);
  expectVector(out.forces.dynamic_along, -1.5, 0.0, 1e-9);

  // eta_V = 0 is the static DAPF: no velocity term at all.
  DapfParams static_dapf = dapf();
  static_dapf.eta_v = 0.0;
  DapfController still({}, static_dapf);
  still.setPath(path);
  still.setState({0, 0, 0}, {0.5, 0, 0});
  still.setTracks(tracks);
  const ControlOutput none = still.update(0.05);
  expectVector(none.forces.dynamic_perpendicular + none.forces.dynamic_along, 0.0, 0.0, 0.0);
}

TEST_F(DapfForces, OnlyMovingTracksCountByDefault) {
  DapfController controller({}, dapf());
  const auto path = straightPath(0.0);
  controller.setPath(path);
  controller.setState({0, 0, 0}, {0.5, 0, 0});
  perception::Track track;
  track.position_m = {1.171, 0.0};
  track.velocity_mps = {-0.5, 0.1};
  track.radius_m = 0.3;
  track.moving = false;
  std::vector<perception::Track> tracks{track};
  controller.setTracks(std::span<const perception::Track>(tracks));
  EXPECT_EQ(controller.update(0.05).forces.dynamic_along, Eigen::Vector2d::Zero());
  tracks[0].moving = true;
  controller.setTracks(std::span<const perception::Track>(tracks));
  expectVector(controller.update(0.05).forces.dynamic_along, -1.5, 0.0, 1e-9);
}

TEST(DapfSidestep, HeadOnTrackOnTheLineStepsRight) {
  // Defaults: eta_V = 5, dynamic_min_sin = 2. The robot stands at the origin (yaw 0); a track of
  // radius 0.3 at (1.671, 0) comes at -0.5 m/s along x: rho = 1.671 - 0.371 - 0.3 = 1.0.
  // V_perp of (4.17) is zero on the line. The obstacle's line runs along (1, 0), its left is
  // (0, 1); the robot is on the line and no point says which side is freer: the right, -1.
  // Deficit 0.285 + 0.3 + 0.15 - 0 = 0.735 m (>= 0.1: full strength); v = max(0.5, 0.5):
  //   sidestep = 5 * 0.5 * 2 / max(1.0, 0.1) * (-1) * (0, 1) = (0, -5);  along = 5 e_iR = (-5, 0).
  DapfController controller({}, {});
  std::vector<Pose2> path;
  for (int i = 0; i <= 50; ++i)
    path.push_back({0.1 * i, 0.0, 0.0});
  controller.setPath(path);
  controller.setState({0, 0, 0}, {});
  const std::vector<Obstacle> tracks{{{1.671, 0.0}, {-0.5, 0.0}, 0.3}};
  controller.setTracks(tracks);
  ControlOutput out = controller.update(0.05);
  expectVector(out.forces.dynamic_perpendicular, 0.0, -5.0, 1e-9);
  expectVector(out.forces.dynamic_along, -5.0, 0.0, 1e-9);
  // The side is kept for the encounter: the robot 0.2 m to the left of the line now (the
  // noise of a track could put it there) is still pushed right, with the deficit 0.735 + 0.2.
  controller.setState({0, 0.2, 0}, {});
  out = controller.update(0.05);
  EXPECT_LT(out.forces.dynamic_perpendicular.y(), -4.0);
  // Clear of the line by the deficit (0.285 + 0.3 + 0.15 = 0.735 m to the right): no push.
  controller.setState({0, -0.74, 0}, {});
  out = controller.update(0.05);
  EXPECT_NEAR(out.forces.dynamic_perpendicular.norm(), 0.0, 1e-12);
}

TEST(ApfForces, ClassicFieldWithTheFootprint) {
  // APF attracted by the final goal (5, 0) with k = 1: (5, 0); the point 0.3 m ahead of the
  // front edge: (4.7) 0.01 * (1/0.3 - 1/0.6) / 0.09 = 0.185185 along (-1, 0).
  ApfParams apf;
  apf.k = 1.0;
  apf.eta = 0.01;
  apf.rho0_m = 0.6;
  ApfController controller({}, apf);
  std::vector<Pose2> path;
  for (int i = 0; i <= 50; ++i)
    path.push_back({0.1 * i, 0.0, 0.0});
  controller.setPath(path);
  controller.setState({0, 0, 0}, {});
  const std::vector<Eigen::Vector2d> points{{0.671, 0.0}};
  controller.setObstacles(points);
  const ControlOutput out = controller.update(0.05);
  expectVector(out.forces.attraction_goal, 5.0, 0.0, 1e-9);
  expectVector(out.forces.repulsion, -0.01 * (5.0 / 3.0) / 0.09, 0.0, 1e-9);
  EXPECT_NEAR(out.forces.repulsion.x(), -0.185185, 1e-6);
  expectVector(out.forces.attraction_local, 0.0, 0.0, 0.0);
}

TEST(FootprintDistance, InsideOutsideAndClosestPoint) {
  const FootprintDistance footprint(defaultFootprint());
  const FootprintHit ahead = footprint.query({0.671, 0.1});
  EXPECT_NEAR(ahead.distance_m, 0.3, 1e-12);
  expectVector(ahead.closest_m, 0.371, 0.1, 1e-12);
  const FootprintHit corner = footprint.query({0.671, 0.685});  // 0.3, 0.4 off the corner
  EXPECT_NEAR(corner.distance_m, 0.5, 1e-12);
  const FootprintHit inside = footprint.query({0.1, -0.1});
  EXPECT_TRUE(inside.inside);
  EXPECT_EQ(inside.distance_m, 0.0);
  EXPECT_NEAR(footprint.circumscribedRadius(), std::hypot(0.371, 0.285), 1e-12);
  EXPECT_THROW(FootprintDistance({{0, 0}, {1, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace amr::control
