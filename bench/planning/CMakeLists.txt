# D* Lite against A* on 1000 x 1000 grids (random 10 % and 20 %, rooms, a maze): the initial
# plan, then 50 steps of the robot moving 3 cells and a 5 x 5 obstacle 40 cells ahead
# (incremental replan against A* from scratch), memory per cell. Prints a table.
amr_add_bench(amr_bench_planning SOURCES bench_planning.cpp DEPS amr::amr_planning)
