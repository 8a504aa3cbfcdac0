# amr_simulation: embedded world, simulated sensors and base (no DDS, no clock).
amr_add_library(amr_simulation
  SOURCES
    src/scenario.cpp
    src/robot_config.cpp
    src/params.cpp
    src/raycast.cpp
    src/noise.cpp
    src/world.cpp
  PUBLIC_DEPS amr::amr_geometry amr::amr_kinematics amr::amr_maps amr::amr_robot_model
              Eigen3::Eigen
  PRIVATE_DEPS amr::amr_files amr::amr_grid yaml-cpp)
