#pragma once

// A holonomic Dynamic Window Approach, the thesis's comparison (5.7.1): samples (vx, vy, wz)
// within what the acceleration limits reach in window_time_s, rolls each out for sim_time_s and
// scores the end pose's distance to the local goal and to the path, the heading error, the
// clearance along the rollout and the speed. Same interface as the fields (docs/control.md).

#include <string>
#include <string_view>
#include <vector>

#include "amr/control/controller.hpp"

namespace amr::control {

struct DwaParams {
  int vx_samples = 5;
  int vy_samples = 5;
  int wz_samples = 5;
  double sim_time_s = 1.5;
  double sim_step_s = 0.15;
  double window_time_s = 0.3;  // velocities reachable from the measured one at the accel limits
  // The cost (lower is better) of a rollout ending at E with clearance c and speed v:
  // goal |E - X_PG| + path d(E, path) + heading |yaw error| - clearance min(c, cap) - velocity v.
  double goal_weight = 1.0;
  double path_weight = 0.6;
  double heading_weight = 0.1;
  double clearance_weight = 0.5;
  double clearance_cap_m = 0.4;
  double velocity_weight = 0.3;
  double collision_margin_m = 0.03;  // rollouts closer than this to a point are rejected

  std::vector<std::string> validate() const;
};

class DwaController final : public Controller {
 public:
  DwaController(ControllerParams params, DwaParams dwa);
  std::string_view name() const override { return "dwa"; }

 protected:
  Proposal propose(const ControlContext& context) override;

 private:
  double pathDistance(const Eigen::Vector2d& point, std::size_t segment) const;
  DwaParams dwa_;
  std::vector<Eigen::Vector2d> nearby_;  // scratch: points that a rollout can reach (body frame)
};

}  // namespace amr::control
