# amr_obstacle_tracker (docs/perception.md, The amr_obstacle_tracker node): moving obstacles from
# /scan_points over the node's own 12 m x 12 m rolling window in odom (the latest cloud only,
# marking = clearing range 6 m, unknown tracked), published on /tracked_obstacles in odom.
# The tracker's parameters are amr::perception's (docs/perception.md, Moving obstacles,
# Parameters). Units are in the names; every key: docs/parameters.md.
obstacle_tracker:
  ros__parameters:
    global_frame: odom
    robot_base_frame: base_footprint
    points_topic: scan_points
    scan_time_s: 0.143
    window:
      resolution_m: 0.05
      width_m: 12.0  # moving_headon: the box is flagged moving ~5 m away (6 m: 2.7 m, too late)
      height_m: 12.0
      latest_cloud_only: true
      obstacle_max_range_m: 6.0
      raytrace_max_range_m: 6.0
      min_obstacle_height_m: 0.0
      max_obstacle_height_m: 2.0
    background:
      occupied_min_cost: 254
      fast_time_constant_s: 0.05
      slow_time_constant_s: 4.0
      min_fast_occupancy: 0.5
      max_slow_occupancy: 0.4
      unknown_starts_as_background: true
      background_radius_cells: 1
      morph_close_cells: 1
      border_cells: 0
      max_frame_gap_s: 1.0
    blobs:
      dilate_cells: 1
      filter_by_area: true
      min_area_m2: 0.02
      max_area_m2: 1.5
      filter_by_circularity: false
      filter_by_convexity: false
      filter_by_inertia: false
      min_distance_between_blobs_m: 0.1
      max_radius_m: 1.0
      max_depth_ratio: 1.0
    tracks:
      filter:
        acceleration_std_mps2: 0.5
        measurement_std_m: 0.04
        initial_velocity_std_mps: 1.5
      gate_chi2: 9.21
      max_association_distance_m: 0.8
      min_gate_radius_m: 0.25
      use_track_radius: true
      viewpoint_offset_m: 0.41
      confirm_hits: 3
      max_misses: 8
      moving_speed_mps: 0.2
      moving_chi2: 9.21
      min_moving_displacement_m: 0.25
      radius_smoothing: 0.3
    filter_queue_size: 10
    filter_timeout_s: 0.3
