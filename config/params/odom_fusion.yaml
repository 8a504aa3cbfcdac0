# amr_odom_fusion: wheel odometry (/odom) + the front camera's IMU (/imu) into /odometry/filtered
# and odom -> base_footprint on /tf (docs/fusion.md, Odometry fusion). Where it runs, the base's
# publish_tf and the simulator's publish_odom_tf must be false (one owner of that transform).
# Every key is listed with its default; units are in the names (docs/parameters.md).
odom_fusion:
  ros__parameters:
    odom_frame: odom
    base_frame: base_footprint
    imu_frame: ""  # empty: the first frame seen, which must then not change
    publish_tf: true
    publish_rate_hz: 0.0  # 0: at every /odom
    input_timeout_s: 0.5
    max_future_s: 0.5
    reorder_window_s: 0.05
    use_reported_covariance: true
    diagnostics_period_s: 1.0
    imu:
      gain: 0.05
      gravity_mps2: 9.80665
      max_dt_s: 0.1
      still_window_s: 1.0
      still_max_speed_mps: 0.005
      still_max_rate_radps: 0.005
      still_max_accel_std_mps2: 0.05
      still_max_accel_error_mps2: 0.3
      still_max_gyro_radps: 0.1
      odom_timeout_s: 0.5
      bias_time_constant_s: 10.0
      max_gyro_bias_radps: 0.2
      max_sample_age_s: 0.0
    ekf:
      accel_noise_mps2: 1.0
      angular_accel_noise_radps2: 2.0
      gyro_bias_walk_radps_sqrt_s: 2.0e-5
      wheel_linear_std_mps: 0.01
      wheel_angular_std_radps: 0.03
      use_wheel_yaw_rate: false
      imu_yaw_rate_std_radps: 0.005
      wheel_gate_chi2: 16.27
      imu_gate_chi2: 10.83
      max_consecutive_rejections: 50
      max_measurement_age_s: 0.05
      max_predict_step_s: 0.02
      initial_pose_std_m: 0.001
      initial_yaw_std_rad: 0.001
      initial_velocity_std_mps: 0.1
      initial_yaw_rate_std_radps: 0.1
      initial_gyro_bias_std_radps: 0.005
