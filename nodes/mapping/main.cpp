// amr_mapping: see mapping_node.hpp and docs/mapping.md (The amr_mapping node).
#include "amr/runtime/run_node.hpp"
#include "mapping_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::mapping::Mapping>(
      argc, argv, "mapping",
      "SLAM (mode slam) or Monte Carlo localization in a Nav2 map (mode localization): /map, "
      "map -> odom on /tf, /amcl_pose");
}
