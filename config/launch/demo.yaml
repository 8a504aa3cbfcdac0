# The demo graph: the simulated robot in the corridor_static scenario (thesis 5.4.1), its
# transforms, the odometry fusion (it owns odom -> base_footprint: the simulator's is off in
# ../params/demo.yaml), the scan fusion (both lidars and depth cameras into /scan), the
# localization in the cim_lab map (amr_mapping: /map, /amcl_pose, map -> odom), the global and
# local costmaps (amr_costmap), the moving-obstacle tracker (amr_obstacle_tracker), the global
# planner (amr_planner: /goal_pose -> /plan), and a monitor that reports the front lidar on
# /diagnostics. All on sim time.
nodes:
  - executable: amr_simulator
    name: simulator
    params_file: ../params/demo.yaml
    required: true
  - executable: amr_robot_state_publisher
    name: robot_state_publisher
    params_file: ../params/demo.yaml
  - executable: amr_odom_fusion
    name: odom_fusion
    params_file: ../params/odom_fusion.yaml
    parameters:
      use_sim_time: true
  - executable: amr_scan_fusion
    name: scan_fusion
    params_file: ../params/scan_fusion.yaml
    parameters:
      use_sim_time: true
  - executable: amr_mapping
    name: mapping
    params_file: ../params/mapping.yaml
    parameters:
      use_sim_time: true
      mode: localization
      map_yaml: config/maps/cim_lab.yaml
      initial_pose: {mode: pose, x_m: 1.0, y_m: 0.0, yaw_rad: 0.0}  # corridor_static's start
  - executable: amr_costmap
    name: global_costmap
    params_file: ../params/global_costmap.yaml
    parameters:
      use_sim_time: true
  - executable: amr_costmap
    name: local_costmap
    params_file: ../params/local_costmap.yaml
    parameters:
      use_sim_time: true
  - executable: amr_obstacle_tracker
    name: obstacle_tracker
    params_file: ../params/obstacle_tracker.yaml
    parameters:
      use_sim_time: true
  - executable: amr_planner
    name: planner
    params_file: ../params/planner.yaml
    parameters:
      use_sim_time: true
  - executable: amr_scan_monitor
    name: scan_monitor
    params_file: ../params/demo.yaml
    required: true
grace_period_s: 3.0
