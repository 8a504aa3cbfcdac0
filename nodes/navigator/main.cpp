// amr_navigator: see navigator_node.hpp and docs/navigation.md (The amr_navigator node).
#include "amr/runtime/run_node.hpp"
#include "navigator_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::navigator_node::NavigatorNode>(
      argc, argv, "navigator",
      "navigation goals (navigate/goal, navigate/cancel -> navigate/status): drives the planner "
      "(planner/goal) and the controller (controller/enable), runs the recoveries");
}
