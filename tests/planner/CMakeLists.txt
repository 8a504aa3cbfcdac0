# amr_planner (nodes/planner): the node fed over DDS by the test (goal statuses, updates, a
# replan), and the issue's process test beside the simulator, fusion, mapping and the global
# costmap (own domain).
amr_add_test(test_planner_node
  SOURCES test_planner_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros
  TIMEOUT 120)
target_include_directories(test_planner_node PRIVATE
  ${AMR_SOURCE_DIR}/tests/common ${AMR_SOURCE_DIR}/tests/costmap_node)
add_dependencies(test_planner_node amr_planner)

amr_add_test(test_planner_sim
  SOURCES test_planner_sim.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros
  TIMEOUT 180)
target_include_directories(test_planner_sim PRIVATE
  ${AMR_SOURCE_DIR}/tests/common ${AMR_SOURCE_DIR}/tests/costmap_node)
add_dependencies(test_planner_sim amr_planner amr_costmap_node amr_mapping amr_simulator
  amr_robot_state_publisher amr_scan_fusion amr_odom_fusion)
