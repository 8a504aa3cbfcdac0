# Cost of one global costmap update (obstacle layer + inflation on the cim_lab map, a 360-beam
# scan) and of one local 6 m rolling-window update.
amr_add_bench(amr_bench_costmap SOURCES bench_costmap.cpp
  DEPS amr::amr_costmap amr::amr_maps amr::amr_robot_model benchmark::benchmark
       benchmark::benchmark_main)
