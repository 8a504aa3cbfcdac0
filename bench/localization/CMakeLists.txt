# Cost of one localization update (500 particles, a 360-beam merged scan) on cim_lab.
amr_add_bench(amr_bench_localization SOURCES bench_localization.cpp
  DEPS amr::amr_localization amr::amr_harness benchmark::benchmark benchmark::benchmark_main)
