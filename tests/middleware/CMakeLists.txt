amr_add_executable(amr_test_peer SOURCES test_peer.cpp DEPS amr::amr_runtime)
target_include_directories(amr_test_peer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

amr_add_test(test_messages
  SOURCES test_type_names.cpp test_reflection.cpp
  DEPS amr::amr_msgs_reflection amr::amr_runtime)

amr_add_test(test_runtime
  SOURCES test_names.cpp test_config_path.cpp test_pubsub.cpp test_processes.cpp test_cli.cpp
          test_qos_matching.cpp
  DEPS amr::amr_runtime amr::amr_msgs_reflection
  TIMEOUT 120)
target_include_directories(test_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_runtime amr_test_peer amr)

# The CLI used carelessly (issue 10): exit codes and messages.
amr_add_test(test_cli_hardening SOURCES test_cli_hardening.cpp TIMEOUT 120)
target_include_directories(test_cli_hardening PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_cli_hardening amr)
# `amr map save` against a latched /map (issue 12).
amr_add_test(test_cli_map_save SOURCES test_cli_map_save.cpp DEPS amr::amr_runtime amr::amr_maps
  TIMEOUT 120)
target_include_directories(test_cli_map_save PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_cli_map_save amr)
# `amr plan` on cim_lab and hand-made maps (issue 14).
amr_add_test(test_cli_plan SOURCES test_cli_plan.cpp DEPS yaml-cpp TIMEOUT 120)
target_include_directories(test_cli_plan PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_cli_plan amr)
amr_add_test(test_node_hardening SOURCES test_node_hardening.cpp TIMEOUT 120)
target_include_directories(test_node_hardening PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_node_hardening amr_simulator amr_scan_monitor amr_mecanum_base amr_rplidar)

# Stamp conversion and the diagnostics helper (amr/runtime/time.hpp, diagnostics.hpp).
amr_add_test(test_runtime_helpers
  SOURCES test_time.cpp test_diagnostics.cpp
  DEPS amr::amr_runtime)
target_include_directories(test_runtime_helpers PRIVATE ${AMR_SOURCE_DIR}/tests/common)
