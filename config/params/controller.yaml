# amr_controller (docs/control.md, The amr_controller node): DAPF (or APF, DWA) on /plan,
# /scan_points, /tracked_obstacles and /odometry/filtered, the collision monitor, /cmd_vel and
# controller/status. Units are in the names; every key: docs/parameters.md.
controller:
  ros__parameters:
    odom_frame: odom
    robot_base_frame: base_footprint
    algorithm: dapf  # or apf, dwa (the baselines)
    rate_hz: 20.0  # the steady rate; fresh points add a cycle (cycle_on_points)
    max_extrapolation_s: 0.03  # a cloud this much past the newest odometry goes in at once
    cycle_on_points: true
    obstacle_source: points  # or costmap: the lethal cells of /local_costmap/costmap
    robot_description_file: config/robot/scout_mini.urdf  # the footprint (or footprint: [...])
    odom_timeout_s: 0.5
    local_goal_distance_m: 1.5
    max_speed_mps: 0.5
    xy_goal_tolerance_m: 0.10
    yaw_goal_tolerance_rad: 0.15
    refuge:  # head-on in a narrow corridor: step aside into a door (docs/control.md)
      enabled: true
      lane_margin_m: 0.25
      static_margin_m: 0.17
    dapf:
      eta_v: 5.0  # 0: the static DAPF
      dynamic_form: derived
    monitor:
      horizon_s: 0.5
      stop_margin_m: 0.05
      slow_margin_m: 0.15
      max_age_s: 0.5
