# Parameters of the simulated graph (config/launch/sim.yaml; ./amr.sh demo): the simulator with odom
# -> base_footprint left to amr_odom_fusion, and robot_state_publisher; scan_monitor (not launched
# there) for a run beside it.
simulator:
  ros__parameters:
    scenario_file: config/scenarios/corridor_static.yaml
    robot_description_file: config/robot/scout_mini.urdf
    step_hz: 100.0
    rate: 1.0
    publish_odom_tf: false  # amr_odom_fusion owns odom -> base_footprint
    lidar:
      rate_hz: 7.0
    body:
      max_linear_decel_mps2: 2.0  # a base brakes harder than it accelerates (1 m/s^2)
robot_state_publisher:
  ros__parameters:
    use_sim_time: true
    robot_description_file: config/robot/scout_mini.urdf
scan_monitor:
  ros__parameters:
    use_sim_time: true
    scan_topic: scan_front
    stale_after_s: 0.5
