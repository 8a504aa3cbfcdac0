# Cost of one amr_obstacle_tracker cycle: the local 6 m window from one cloud (libs/costmap) plus
# one tracking update (libs/perception) with moving boxes in view.
amr_add_bench(amr_bench_perception SOURCES bench_perception.cpp
  DEPS amr::amr_costmap amr::amr_perception benchmark::benchmark benchmark::benchmark_main)
