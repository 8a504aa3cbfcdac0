# One control cycle (setState, setObstacles, setTracks, update) with 1500 obstacle points and
# 10 tracks for DAPF, APF and DWA, and one collision-monitor check. Prints a table.
amr_add_bench(amr_bench_control SOURCES bench_control.cpp DEPS amr::amr_control)
