# One control cycle (setState, setObstacles, setTracks, update) with 1500 obstacle points and
# 10 tracks for DAPF, APF and DWA, and one collision-monitor check. Prints a table.
amr_add_bench(amr_bench_control SOURCES bench_control.cpp DEPS amr::amr_control)
# Scan to /cmd_vel through the real processes (amr_robot_state_publisher, amr_scan_fusion,
# amr_controller as children on their own DDS domain): median, p99, max per scan.
amr_add_bench(amr_bench_control_latency SOURCES bench_control_latency.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros)
target_include_directories(amr_bench_control_latency PRIVATE ${AMR_SOURCE_DIR}/tests/common)
target_compile_definitions(amr_bench_control_latency PRIVATE
  AMR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(amr_bench_control_latency amr_controller amr_scan_fusion
  amr_robot_state_publisher)
