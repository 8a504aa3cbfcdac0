# amr_scan_fusion as a process with amr_simulator and amr_robot_state_publisher (DDS, own domain).
amr_add_test(test_scan_fusion_node
  SOURCES test_scan_fusion_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros
  TIMEOUT 120)
target_include_directories(test_scan_fusion_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_scan_fusion_node amr_simulator amr_robot_state_publisher amr_scan_fusion)
