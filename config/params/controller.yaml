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
      track_points: true  # points near a moving track move with it in the prediction
      track_margin_m: 0.15
      min_track_speed_mps: 0.3
    crossing:  # the crossing gate (docs/control.md): wait before a moving track's path
      enabled: false  # on, every crossing run crossed and was clipped at the end (0.14 s window)
      horizon_s: 4.0
      lookahead_m: 4.0
      step_m: 0.05
      straighten_m: 2.5
      min_speed_mps: 0.3
      min_crossing_angle_rad: 0.7
      track_latency_s: 0.15
      margin_m: 0.05
      time_margin_s: 0.1
      stop_margin_m: 0.2
      go_accel_mps2: 0.6
      decel_mps2: 0.8
      zone_memory_s: 8.0
      entry_window_s: 0.3
