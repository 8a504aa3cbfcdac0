# The demo graph: the simulated robot in the corridor_static scenario (thesis 5.4.1), its
# transforms, the odometry fusion (it owns odom -> base_footprint: the simulator's is off in
# ../params/demo.yaml), the scan fusion (both lidars and depth cameras into /scan), and a monitor
# that reports the front lidar on /diagnostics. All on sim time.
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
  - executable: amr_scan_monitor
    name: scan_monitor
    params_file: ../params/demo.yaml
    required: true
grace_period_s: 3.0
