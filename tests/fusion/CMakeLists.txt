# Scan fusion: ScanMerger on synthetic data, then on the simulated world through the harness.
amr_add_test(test_scan_fusion
  SOURCES test_scan_merger.cpp test_scan_fusion_sim.cpp
  DEPS amr::amr_fusion amr::amr_harness amr::amr_robot_model)
