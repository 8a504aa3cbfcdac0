# amr_mapping (docs/mapping.md, The amr_mapping node): SLAM or Monte Carlo localization. The
# defaults fit the shipped Scout mini with amr_scan_fusion's /scan and /scan_points; nothing here
# needs tuning.
# Units are in the names; every key and range: docs/parameters.md or amr_mapping --help.
# Localization on a saved map:
#   amr_mapping --params-file config/params/mapping.yaml --param mode:=localization \
#     --param map_yaml:=maps/floor2.yaml
mapping:
  ros__parameters:
    mode: slam  # slam | localization
    map_yaml: ""  # localization: a Nav2 map YAML (config/maps/cim_lab.yaml, `amr map save` output)
    map_frame: map
    odom_frame: odom
    base_frame: base_footprint
    scan_topic: scan
    odometry_topic: odometry/filtered  # slam: its covariance weighs the odometry
    scan_points_topic: scan_points  # slam: every return of the merge (what /scan's 1-degree bins drop)
    slam_points_min_z_m: 0.15  # slam: the lidars' plane (0.200 m above the floor) +- 5 cm;
    slam_points_max_z_m: 0.25  # depth returns off it stay out of the map the localizer matches
    transform_tolerance_s: 0.5  # map -> odom post-dated, as AMCL's transform_tolerance
    map_rate_hz: 0.5
    initial_pose:
      mode: none  # none: wait for /initialpose (RViz "2D Pose Estimate"); pose; uniform
      x_m: 0.0
      y_m: 0.0
      yaw_rad: 0.0
      std_xy_m: 0.25
      std_yaw_rad: 0.26
