# amr_scan_fusion: both lidars and both depth cameras into one 360-degree /scan and /scan_points
# in base_footprint (docs/fusion.md, Scan fusion). The defaults fit the shipped Scout mini; the
# blocked sectors come from the URDF chassis. Units are in the names (docs/parameters.md).
scan_fusion:
  ros__parameters:
    scan_topics: [scan_front, scan_rear]
    lidar_frames: [lidar_front, lidar_rear]
    depth_topics: [camera_front/depth/image_rect_raw, camera_rear/depth/image_rect_raw]
    camera_info_topics: [camera_front/depth/camera_info, camera_rear/depth/camera_info]
    camera_frames: [camera_front_depth_optical_frame, camera_rear_depth_optical_frame]
    robot_description_file: config/robot/scout_mini.urdf
    base_frame: base_footprint
    odom_frame: odom
    bin_size_rad: 0.017453292519943295  # 1 degree
    range_max_m: 12.0
    max_age_s: 0.5
    deskew: true
    max_extrapolation_s: 0.03  # a scan up to 30 ms past the newest odometry goes at once
    filter_timeout_s: 0.3
    merge_without_odometry: true
    depth_decimation: 2
    depth_min_height_m: 0.03  # above the floor: a 0.12 m box under the lidar plane shows up
    depth_max_height_m: 1.0
