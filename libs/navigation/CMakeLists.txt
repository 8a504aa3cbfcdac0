# amr_navigation: the navigator's goal state machine and its bounded recovery behaviours
# (docs/navigation.md). No DDS, no clock: amr_navigator and the harness feed it.
amr_add_library(amr_navigation
  SOURCES
    src/recovery.cpp
    src/navigator.cpp
  PUBLIC_DEPS
    amr::amr_geometry
    Eigen3::Eigen
)
