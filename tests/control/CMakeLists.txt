# amr_control: each field term against hand computations, the local goal, the limits, the
# collision monitor, and one suite that runs every controller on small closed loops.
amr_add_test(test_control
  SOURCES test_fields.cpp test_local_goal.cpp test_controller.cpp test_collision_monitor.cpp
          test_closed_loop.cpp test_moving_obstacle.cpp test_allocations.cpp
          test_track_gate.cpp test_refuge.cpp
  DEPS amr::amr_control)
# DAPF closed loop in the harness's simulated World (lidar points, tracks from truth with a
# tracker's errors): moving_headon, crossing, corridor_static, narrow_passage.
amr_add_test(test_moving_sim SOURCES test_moving_sim.cpp
  DEPS amr::amr_control amr::amr_simulation amr::amr_maps amr::amr_robot_model TIMEOUT 600)
