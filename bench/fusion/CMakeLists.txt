# Cost of one scan-fusion merge (two 360-beam scans + two 160x120 depth images) on simulated data.
amr_add_bench(amr_bench_fusion SOURCES bench_scan_fusion.cpp
  DEPS amr::amr_fusion amr::amr_harness amr::amr_robot_model benchmark::benchmark
       benchmark::benchmark_main)
