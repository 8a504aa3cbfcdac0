# The robot's graph (issue 16): config/launch/sim.yaml with the real drivers in place of the
# simulator: the two RPLIDAR A1 (/scan_front, /scan_rear), the two D435i (depth and the front
# camera's /imu) and the Scout mini base (/cmd_vel -> CAN; /odom, /joint_states). odom_fusion
# owns odom -> base_footprint, so the base's publish_tf is off. System time (no /clock).
# Devices: docs/drivers.md (udev names /dev/rplidar_front, ..., CAN can0; the drivers retry a
# missing device themselves). The localization waits for /initialpose (RViz's 2D Pose Estimate,
# mapping.yaml's initial_pose.mode: none).
nodes:
  - executable: amr_rplidar
    name: rplidar_front
    params_file: ../params/rplidar_front.yaml
  - executable: amr_rplidar
    name: rplidar_rear
    params_file: ../params/rplidar_rear.yaml
  - executable: amr_camera
    name: camera_front
    params_file: ../params/camera_front.yaml
  - executable: amr_camera
    name: camera_rear
    params_file: ../params/camera_rear.yaml
  - executable: amr_mecanum_base
    name: mecanum_base
    params_file: ../params/mecanum_base.yaml
    parameters:
      publish_tf: false  # odom_fusion owns odom -> base_footprint
    required: true
  - executable: amr_robot_state_publisher
    name: robot_state_publisher
    parameters:
      robot_description_file: config/robot/scout_mini.urdf
  - executable: amr_odom_fusion
    name: odom_fusion
    params_file: ../params/odom_fusion.yaml
  - executable: amr_scan_fusion
    name: scan_fusion
    params_file: ../params/scan_fusion.yaml
  - executable: amr_mapping
    name: mapping
    params_file: ../params/mapping.yaml
    parameters:
      mode: localization
      map_yaml: config/maps/cim_lab.yaml
  - executable: amr_costmap
    name: global_costmap
    params_file: ../params/global_costmap.yaml
  - executable: amr_costmap
    name: local_costmap
    params_file: ../params/local_costmap.yaml
  - executable: amr_obstacle_tracker
    name: obstacle_tracker
    params_file: ../params/obstacle_tracker.yaml
  - executable: amr_planner
    name: planner
    params_file: ../params/planner.yaml
  - executable: amr_controller
    name: controller
    params_file: ../params/controller.yaml
  - executable: amr_navigator
    name: navigator
    params_file: ../params/navigator.yaml
grace_period_s: 3.0
