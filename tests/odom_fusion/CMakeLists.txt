# amr_odom_fusion as a process with amr_simulator (DDS, own domain per test process).
amr_add_test(test_odom_fusion_node
  SOURCES test_odom_fusion_node.cpp
  DEPS amr::amr_runtime Eigen3::Eigen
  TIMEOUT 120)
target_include_directories(test_odom_fusion_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_odom_fusion_node amr_simulator amr_odom_fusion)
