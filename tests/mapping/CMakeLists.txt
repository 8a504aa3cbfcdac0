# The node's conversions (bytes of /scan_points in, points out).
amr_add_test(test_mapping_conversions
  SOURCES test_mapping_conversions.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_maps)
target_include_directories(test_mapping_conversions PRIVATE ${AMR_SOURCE_DIR}/nodes/mapping)

# amr_mapping as a process: fed by the test (synthetic room, test-driven /clock), and beside
# amr_simulator and amr_scan_fusion on cim_lab (DDS, own domain per test process).
amr_add_test(test_mapping_node
  SOURCES test_mapping_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros
  TIMEOUT 180)
target_include_directories(test_mapping_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_mapping_node amr_mapping)

amr_add_test(test_mapping_sim
  SOURCES test_mapping_sim.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros
  TIMEOUT 180)
target_include_directories(test_mapping_sim PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_mapping_sim amr_mapping amr_simulator amr_robot_state_publisher
  amr_scan_fusion amr)
