# amr_control: the local controllers (docs/control.md): one step interface, the DAPF of thesis
# 4.2 with the classic APF and a holonomic DWA as baselines, and the independent collision
# monitor. No DDS, no clock: amr_controller and the harness feed it.
amr_add_library(amr_control
  SOURCES
    src/footprint_distance.cpp
    src/local_goal.cpp
    src/controller.cpp
    src/potential_field.cpp
    src/dwa.cpp
    src/factory.cpp
    src/collision_monitor.cpp
    src/refuge.cpp
    src/track_gate.cpp
  PUBLIC_DEPS
    amr::amr_geometry
    amr::amr_kinematics
    amr::amr_perception
    Eigen3::Eigen
)
