# Real-time factor of the closed-loop harness with the sensors alone.
amr_add_bench(amr_bench_harness SOURCES bench_harness.cpp
  DEPS amr::amr_harness benchmark::benchmark benchmark::benchmark_main)
