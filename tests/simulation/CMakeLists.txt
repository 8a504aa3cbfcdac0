amr_add_test(test_simulation
  SOURCES test_scenario.cpp test_robot_config.cpp test_world_body.cpp test_world_sensors.cpp
  DEPS amr::amr_simulation amr::amr_files)
