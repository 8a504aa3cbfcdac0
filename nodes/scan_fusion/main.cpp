// amr_scan_fusion: see scan_fusion_node.hpp and docs/fusion.md.
#include "amr/runtime/run_node.hpp"
#include "scan_fusion_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::scan_fusion::ScanFusion>(
      argc, argv, "scan_fusion",
      "merges the lidars and depth cameras into one 360-degree /scan and /scan_points");
}
