# amr_slam: the map, the matcher and the fusion on synthetic data; the acceptance runs (cim_lab
# down and back, a tour through the office) through the closed-loop harness.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
amr_add_test(test_slam
  SOURCES test_slam_unit.cpp test_slam_corridor.cpp test_slam_office.cpp slam_acceptance.cpp
  DEPS amr::amr_slam amr::amr_fusion amr::amr_harness amr::amr_robot_model opencv_core
       opencv_imgcodecs opencv_imgproc
  TIMEOUT 300)
