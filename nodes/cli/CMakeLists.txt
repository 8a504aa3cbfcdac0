amr_add_executable(amr
  SOURCES main.cpp cli_commands.cpp emulate_scout.cpp emulate_rplidar.cpp map_save.cpp plan.cpp
          goal.cpp
  DEPS amr::amr_runtime amr::amr_msgs_reflection amr::amr_launch amr::amr_protocols amr::amr_io
       amr::amr_kinematics amr::amr_maps amr::amr_costmap amr::amr_planning amr::amr_robot_model
       CLI11::CLI11)
# `amr plan` finds the shipped robot description relative to the repository.
target_compile_definitions(amr PRIVATE AMR_SOURCE_DIR="${AMR_SOURCE_DIR}")
