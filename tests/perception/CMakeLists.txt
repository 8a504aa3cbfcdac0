# amr_perception: background subtraction (sub-cell motion compensation), blob filters, the
# Kalman filter with uneven dt, association / confirmation / drop on synthetic windows; the
# acceptance runs (accuracy, false "moving" tracks, identities) through the closed-loop harness.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
amr_add_test(test_perception
  SOURCES test_perception_unit.cpp
  DEPS amr::amr_perception opencv_core opencv_imgproc)
