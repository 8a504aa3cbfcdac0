# amr_obstacle_tracker (nodes/obstacle_tracker): its conversions (TrackedObstacleArray bytes on
# the wire), and the node fed over DDS by the test (/clock, /tf, synthetic /scan_points; own
# domain).
amr_add_test(test_obstacle_tracker_conversions
  SOURCES test_obstacle_tracker_conversions.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_perception)
target_include_directories(test_obstacle_tracker_conversions PRIVATE
  ${AMR_SOURCE_DIR}/tests/common ${AMR_SOURCE_DIR}/nodes/obstacle_tracker)

amr_add_test(test_obstacle_tracker_node
  SOURCES test_obstacle_tracker_node.cpp
  DEPS amr::amr_runtime
  TIMEOUT 120)
target_include_directories(test_obstacle_tracker_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_obstacle_tracker_node amr_obstacle_tracker)
