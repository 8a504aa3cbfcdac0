# odom_fusion: wheel odometry + IMU into /odometry/filtered and odom -> base_footprint (amr_fusion).
amr_add_executable(amr_odom_fusion
  SOURCES main.cpp odom_fusion_node.cpp
  DEPS amr::amr_runtime amr::amr_fusion amr::amr_tf_ros)
