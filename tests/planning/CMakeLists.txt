#amr_planning : one typed suite on both planners(costs against a brute - force Dijkstra on
#random grids, no corner cuts, statuses), D* Lite's repairs against fresh A* searches after
#random cell changes with a moving start, and the smoothed path's cells.
amr_add_test(test_planning SOURCES test_planners.cpp test_smoothing.cpp DEPS amr::amr_planning)
# The global planner's decisions (goal validation, rate limit, full replans, hysteresis).
amr_add_test(test_global_planner SOURCES test_global_planner.cpp DEPS amr::amr_planning)
