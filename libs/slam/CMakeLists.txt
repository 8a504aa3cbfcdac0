# amr_slam: online 2D SLAM (no DDS, no clock): correlative scan-to-map matching fused with the
# odometry by both covariances, log-odds occupancy with ray tracing (docs/mapping.md, SLAM).
amr_add_library(amr_slam
  SOURCES
    src/log_odds_map.cpp
    src/scan_matcher.cpp
    src/slam.cpp
  PUBLIC_DEPS
    amr::amr_geometry
    amr::amr_grid
    amr::amr_maps
)
