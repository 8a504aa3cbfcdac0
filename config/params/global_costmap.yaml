# amr_costmap, global instance (docs/perception.md, The amr_costmap node): frame map, the static
# layer from /map (amr_mapping), the obstacle layer from scan fusion's /scan_points, inflation from
# the URDF footprint. Publishes /global_costmap/costmap (latched) and
# /global_costmap/costmap_updates (the box of the changed cells). Defaults are Nav2's
# (nav2_params.yaml); units are in the names; every key: docs/parameters.md.
global_costmap:
  ros__parameters:
    instance: global
    global_frame: map
    robot_base_frame: base_footprint
    rolling_window: false
    resolution_m: 0.05  # the map's own resolution replaces it
    track_unknown_space: true
    static_layer:
      enabled: true
      map_topic: map
      lethal_threshold: 100
      track_unknown_space: true
      trinary_costmap: true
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
    footprint: []  # [x0, y0, x1, y1, ...] overrides the URDF
    filter_timeout_s: 0.3
