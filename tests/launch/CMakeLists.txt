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
