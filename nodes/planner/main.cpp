// amr_planner: see planner_node.hpp and docs/planning.md (The amr_planner node).
#include "amr/runtime/run_node.hpp"
#include "planner_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::planner_node::PlannerNode>(
      argc, argv, "planner",
      "global planner (D* Lite or A*) on /global_costmap/costmap and its updates: goals from "
      "/goal_pose and planner/goal, /plan and planner/status");
}
