# amr_navigator (nodes/navigator) as a process over DDS on loopback, with a fake planner and a
# fake controller in the test process (docs/navigation.md, The amr_navigator node), and
# `amr goal --wait` against it (issue 16).
amr_add_test(test_navigator_node SOURCES test_navigator_node.cpp DEPS amr::amr_runtime
  TIMEOUT 180)
target_include_directories(test_navigator_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_navigator_node amr_navigator amr)
