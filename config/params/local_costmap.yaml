# amr_costmap, local instance (docs/perception.md, The amr_costmap node): a 6 m x 6 m rolling
# window at 0.05 m centred on the robot, aligned with the odom axes, updated with every
# /scan_points (scan rate). Obstacle and inflation layers only. Publishes /local_costmap/costmap
# (latched; a whole window at every change, as Nav2's local costmap) and
# /local_costmap/costmap_updates. Units are in the names; every key: docs/parameters.md.
local_costmap:
  ros__parameters:
    instance: local
    global_frame: odom
    robot_base_frame: base_footprint
    rolling_window: true
    always_send_full_costmap: true  # as Nav2's local costmap: consumers read whole windows
    width_m: 6.0
    height_m: 6.0
    resolution_m: 0.05
    track_unknown_space: false
    static_layer:
      enabled: false
    obstacle_layer:
      enabled: true
      points_topic: scan_points
      obstacle_max_range_m: 2.5
      raytrace_max_range_m: 3.0
      min_obstacle_height_m: 0.0
      max_obstacle_height_m: 2.0
      combination_method: max
    inflation_layer:
      enabled: true
      inflation_radius_m: 0.55
      cost_scaling_factor: 3.0
    robot_description_file: config/robot/scout_mini.urdf
    footprint: []
    filter_timeout_s: 0.3
