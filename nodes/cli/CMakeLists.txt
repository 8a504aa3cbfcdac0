amr_add_executable(amr
  SOURCES main.cpp cli_commands.cpp emulate_scout.cpp emulate_rplidar.cpp map_save.cpp
  DEPS amr::amr_runtime amr::amr_msgs_reflection amr::amr_launch amr::amr_protocols amr::amr_io
       amr::amr_kinematics amr::amr_maps CLI11::CLI11)
