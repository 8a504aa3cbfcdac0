# amr_slam: the map, the matcher and the fusion on synthetic data; the corridor acceptance run
# (cim_lab down and back) through the closed-loop harness.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
amr_add_test(test_slam
  SOURCES test_slam_unit.cpp test_slam_corridor.cpp
  DEPS amr::amr_slam amr::amr_fusion amr::amr_harness amr::amr_robot_model opencv_core
       opencv_imgcodecs
  TIMEOUT 300)
