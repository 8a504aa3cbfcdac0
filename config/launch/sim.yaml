# The whole simulated graph (issue 16): the simulated Scout mini, its transforms, the sensor
# fusion (scan_fusion: both lidars and depth cameras into /scan and /scan_points; odom_fusion:
# wheels + IMU into /odometry/filtered, owner of odom -> base_footprint, so the simulator's is off
# in ../params/demo.yaml), the localization in the cim_lab map (amr_mapping), the global and local
# costmaps, the moving-obstacle tracker, the planner (D* Lite), the controller (DAPF) and the
# navigator (goals: `amr goal X Y YAW`). All on sim time. What `./amr.sh demo` runs.
# The scenario is the simulator's scenario_file (moving_headon here, the demo's); another one:
#   amr launch config/launch/sim.yaml --param simulator:scenario_file:=config/scenarios/corridor_static.yaml
# (every scenario of cim_lab starts at (1, 0, 0), mapping's initial_pose below).
nodes:
  - executable: amr_simulator
    name: simulator
    params_file: ../params/demo.yaml
    parameters:
      scenario_file: config/scenarios/moving_headon.yaml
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
      initial_pose: {mode: pose, x_m: 1.0, y_m: 0.0, yaw_rad: 0.0}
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
  - executable: amr_controller
    name: controller
    params_file: ../params/controller.yaml
    parameters:
      use_sim_time: true
  - executable: amr_navigator
    name: navigator
    params_file: ../params/navigator.yaml
    parameters:
      use_sim_time: true
grace_period_s: 3.0
