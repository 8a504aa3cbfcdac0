# Sensor fusion (no DDS, no clock): scan fusion (lidars + depth cameras into one scan) and
# odometry fusion (orientation filter, EKF).
amr_add_library(amr_fusion
  SOURCES
    src/scan_merger.cpp
    src/orientation_filter.cpp
    src/odometry_ekf.cpp
    src/odom_fusion.cpp
  PUBLIC_DEPS
    amr::amr_geometry
    amr::amr_tf
)
