amr_add_test(test_robot_model
  SOURCES
    test_robot_model.cpp
    test_mecanum.cpp
  DEPS
    amr::amr_robot_model
    amr::amr_files
)
