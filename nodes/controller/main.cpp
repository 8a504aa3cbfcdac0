// amr_controller: see controller_node.hpp and docs/control.md (The amr_controller node).
#include "amr/runtime/run_node.hpp"
#include "controller_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::controller_node::ControllerNode>(
      argc, argv, "controller",
      "local controller (DAPF, APF or DWA) with a collision monitor: /plan, /scan_points (or "
      "/local_costmap/costmap), /tracked_obstacles, /odometry/filtered -> /cmd_vel and "
      "controller/status");
}
