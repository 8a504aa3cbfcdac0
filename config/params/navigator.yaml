# amr_navigator (docs/navigation.md, The amr_navigator node): goals from navigate/goal, the
# planner through planner/goal and planner/status, the controller through controller/enable,
# the recoveries. Units are in the names; every key: docs/parameters.md.
navigator:
  ros__parameters:
    global_frame: map
    odom_frame: odom
    robot_base_frame: base_footprint
    default_xy_tolerance_m: 0.10
    default_yaw_tolerance_rad: 0.15
    default_timeout_s: 600.0
    planner_answer_timeout_s: 2.0  # a goal the planner does not answer is REJECTED
    planning_timeout_s: 5.0  # no path this long: a recovery
    progress_timeout_s: 10.0  # less than min_progress_m in this long: a recovery
    min_progress_m: 0.2
    max_yield_s: 60.0  # controller YIELDING (a moving obstacle) pauses the watchdog this long
    max_recoveries: 4
    recoveries: [clear_costmap, rotate, back_off, wait]
    history_size: 32
    rotate:
      angle_rad: 1.57
      speed_radps: 0.6
      min_speed_radps: 0.15
      tolerance_rad: 0.02
      max_duration_s: 10.0
    back_off:
      distance_m: 0.3
      speed_mps: 0.1
      min_speed_mps: 0.03
      tolerance_m: 0.005
      rear_extent_m: 0.31  # the Scout mini's footprint
      half_width_m: 0.29
      clearance_m: 0.05
      max_duration_s: 10.0
    wait:
      radius_m: 1.5
      min_speed_mps: 0.05
      max_wait_s: 10.0
    rate_hz: 10.0
    status_rate_hz: 2.0
