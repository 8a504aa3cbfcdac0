# amr_fusion: the orientation filter and the odometry EKF on synthetic data; the odometry
# acceptance run through the closed-loop harness.
amr_add_test(test_odom_fusion
  SOURCES test_orientation_filter.cpp test_odometry_ekf.cpp test_odom_fusion_acceptance.cpp
  DEPS amr::amr_fusion amr::amr_harness)

# Scan fusion: ScanMerger on synthetic data, then on the simulated world through the harness.
amr_add_test(test_scan_fusion
  SOURCES test_scan_merger.cpp test_scan_fusion_sim.cpp
  DEPS amr::amr_fusion amr::amr_harness amr::amr_robot_model)
