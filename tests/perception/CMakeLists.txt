# amr_perception: background subtraction (sub-cell motion compensation), blob filters, the
# Kalman filter with uneven dt, association / confirmation / drop on synthetic windows; the
# acceptance runs (accuracy, false "moving" tracks, identities) through the closed-loop harness.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
amr_add_test(test_perception
  SOURCES test_perception_unit.cpp
  DEPS amr::amr_perception opencv_core opencv_imgproc)
amr_add_test(test_perception_sim
  SOURCES test_perception_sim.cpp perception_harness.cpp
  DEPS amr::amr_perception amr::amr_fusion amr::amr_harness amr::amr_robot_model opencv_core
       opencv_imgcodecs opencv_imgproc
  TIMEOUT 300)
