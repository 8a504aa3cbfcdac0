# amr_camera_io: D435i depth frames (V4L2 Z16, file playback, decimation), IMU through Linux IIO
# sysfs, and camera_info YAML. Linux only; no DDS, no clocks (times are passed in).
amr_add_library(amr_camera_io
  SOURCES
    src/camera_info.cpp
    src/decimation.cpp
    src/file_depth_source.cpp
    src/iio_buffered_imu.cpp
    src/iio_imu.cpp
    src/iio_scan.cpp
    src/v4l2_depth_source.cpp
  PUBLIC_DEPS amr::amr_io
  PRIVATE_DEPS amr::amr_files yaml-cpp
)
