// amr_costmap: see costmap_node.hpp and docs/perception.md (The amr_costmap node).
#include "amr/runtime/run_node.hpp"
#include "costmap_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::costmap_node::CostmapNode>(
      argc, argv, "costmap",
      "costmap_2d-style costmap (static, obstacle and inflation layers), global in map or a "
      "rolling window in odom: <instance>_costmap/costmap and costmap_updates");
}
