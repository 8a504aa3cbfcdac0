# amr_perception: moving obstacles from the local costmap (docs/perception.md, Moving obstacles):
# background subtraction with sub-cell motion compensation, blob detection, Kalman tracks in odom.
# No DDS, no clock: the caller gives the window, the robot's odometry pose and the time.
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d)
amr_add_library(amr_perception
  SOURCES
    src/background_subtractor.cpp
    src/blob_detector.cpp
    src/track_filter.cpp
    src/obstacle_tracker.cpp
  PUBLIC_DEPS
    amr::amr_costmap
    amr::amr_geometry
    Eigen3::Eigen
    opencv_core
  PRIVATE_DEPS
    opencv_imgproc
    opencv_features2d
)
