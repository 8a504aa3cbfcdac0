# amr_costmap (nodes/costmap): its conversions (bytes on the wire), the node fed over DDS by the
# test, and the global instance beside the simulator, scan fusion and mapping (own domain).
amr_add_test(test_costmap_conversions
  SOURCES test_costmap_conversions.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_costmap)
target_include_directories(test_costmap_conversions PRIVATE
  ${AMR_SOURCE_DIR}/tests/common ${AMR_SOURCE_DIR}/nodes/costmap)

amr_add_test(test_costmap_node
  SOURCES test_costmap_node.cpp
  DEPS amr::amr_runtime
  TIMEOUT 120)
target_include_directories(test_costmap_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_costmap_node amr_costmap_node)

amr_add_test(test_costmap_sim
  SOURCES test_costmap_sim.cpp
  DEPS amr::amr_runtime
  TIMEOUT 180)
target_include_directories(test_costmap_sim PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_costmap_sim amr_costmap_node amr_mapping amr_simulator
  amr_robot_state_publisher amr_scan_fusion)
