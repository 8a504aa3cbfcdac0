amr_add_test(test_files SOURCES test_read_file.cpp DEPS amr::amr_files)

# The executables given a bad file: exit 2, one message, promptly (issue 10, case 3).
if(TARGET amr AND TARGET amr_scan_monitor AND TARGET amr_simulator
   AND TARGET amr_robot_state_publisher)
  amr_add_test(test_file_limits_nodes SOURCES test_file_limits_nodes.cpp DEPS amr::amr_files
               TIMEOUT 120)
  target_include_directories(test_file_limits_nodes PRIVATE ${AMR_SOURCE_DIR}/tests/common)
  add_dependencies(test_file_limits_nodes amr amr_scan_monitor amr_simulator
                   amr_robot_state_publisher)
endif()
