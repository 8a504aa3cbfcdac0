# amr_harness: the closed-loop harness (World + navigation libraries on simulated time; no DDS).
amr_add_library(amr_harness
  SOURCES src/harness.cpp src/odom_fusion_stage.cpp src/navigation_stack.cpp
  PUBLIC_DEPS amr::amr_simulation amr::amr_tf amr::amr_robot_model amr::amr_geometry amr::amr_fusion
              amr::amr_localization amr::amr_costmap amr::amr_planning amr::amr_perception
              amr::amr_control
  PRIVATE_DEPS amr::amr_maps)
target_compile_definitions(amr_harness PRIVATE AMR_HARNESS_SOURCE_DIR="${AMR_SOURCE_DIR}")
