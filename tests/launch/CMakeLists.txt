add_executable(launch_test_child launch_test_child.cpp)
set_target_properties(launch_test_child PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
amr_set_warnings(launch_test_child)

amr_add_test(test_launch
  SOURCES test_launch_description.cpp test_launcher.cpp
  DEPS amr::amr_launch amr::amr_files
  TIMEOUT 60)
add_dependencies(test_launch launch_test_child)
target_compile_definitions(test_launch PRIVATE
  LAUNCH_TEST_CHILD_DIR="$<TARGET_FILE_DIR:launch_test_child>")

# config/launch/*.yaml: executables built, parameters files present and accepted by each node.
amr_add_test(test_launch_files
  SOURCES test_shipped_launch_files.cpp
  DEPS amr::amr_launch
  TIMEOUT 120)
target_include_directories(test_launch_files PRIVATE ${AMR_SOURCE_DIR}/tests/common)
foreach(exe amr_simulator amr_robot_state_publisher amr_odom_fusion amr_scan_fusion amr_mapping
            amr_costmap amr_obstacle_tracker amr_planner amr_controller amr_navigator amr_rplidar
            amr_camera amr_mecanum_base)
  if(TARGET ${exe})
    add_dependencies(test_launch_files ${exe})
  endif()
endforeach()
