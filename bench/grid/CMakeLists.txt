# Cost of the shared grid ray caster.
amr_add_bench(amr_bench_grid SOURCES bench_raycast.cpp
  DEPS amr::amr_grid benchmark::benchmark benchmark::benchmark_main)
