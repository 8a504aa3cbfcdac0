# Simulation graph (config/launch/sim_only.yaml): the simulator publishes /clock, so every other
# node runs with use_sim_time. Keys and ranges: docs/simulator_node.md (or amr_simulator --help).
simulator:
  ros__parameters:
    scenario_file: config/scenarios/corridor_static.yaml
    robot_description_file: config/robot/scout_mini.urdf
    step_hz: 100.0
    rate: 1.0
    publish_clock: true
    clock_start_s: 0.0
    seed: -1
    ground_truth_rate_hz: 50.0
    obstacles_rate_hz: 10.0
    publish_odom_tf: true
    lidar:
      rate_hz: 7.0
    body:
      max_linear_decel_mps2: 2.0  # a base brakes harder than it accelerates (1 m/s^2)
    camera:
      rate_hz: 15.0
robot_state_publisher:
  ros__parameters:
    use_sim_time: true
    robot_description_file: config/robot/scout_mini.urdf
    publish_frequency_hz: 20.0
