# Issue 15's closed-loop comparison: the whole stack in process (libs/harness NavigationStack) on
# corridor_static, narrow_passage, moving_headon at 0.3 and 0.5 m/s and crossing, 20 seeds each,
# for DAPF, DAPF with eta_v = 0, APF and DWA. Prints one row per (scenario, algorithm).
amr_add_bench(amr_bench_navigation SOURCES bench_navigation.cpp DEPS amr::amr_harness)
