# amr_controller (nodes/controller) as a process fed over DDS by the test (own domain): /tf_static,
# /odometry/filtered integrated from /cmd_vel, /plan, /scan_points.
amr_add_test(test_controller_node
  SOURCES test_controller_node.cpp
  DEPS amr::amr_runtime
  TIMEOUT 240)
target_include_directories(test_controller_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_controller_node amr_controller)
