# amr_run_report beside the simulator (a scripted drive, no navigation): the JSON and the picture.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
amr_add_test(test_run_report_node
  SOURCES test_run_report_node.cpp
  DEPS amr::amr_robot_model opencv_core opencv_imgcodecs
  TIMEOUT 90)
target_include_directories(test_run_report_node PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_run_report_node amr_run_report amr_simulator amr_mapping amr)
