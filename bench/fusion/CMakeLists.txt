# Cost of one odometry EKF update and one IMU sample through the orientation filter (issue 11).
amr_add_bench(amr_bench_odom_fusion SOURCES bench_odom_fusion.cpp
  DEPS amr::amr_fusion benchmark::benchmark benchmark::benchmark_main)
