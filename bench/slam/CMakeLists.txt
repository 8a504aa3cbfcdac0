# Cost of one SLAM update (match + fusion, and with the map update) on the simulated corridor.
amr_add_bench(amr_bench_slam SOURCES bench_slam.cpp
  DEPS amr::amr_slam amr::amr_fusion amr::amr_harness amr::amr_robot_model benchmark::benchmark
       benchmark::benchmark_main)
