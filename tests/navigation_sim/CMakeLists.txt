# Issue 15's closed-loop acceptance: the whole stack (libs/harness NavigationStack: fusion,
# localization, global costmap, D* Lite, the tracker, the controller and the monitor) on the
# four corridor scenarios, 20 seeds each; one ctest entry per scenario (ctest -j runs them in
# parallel); and the check that the stack's configuration still matches config/params/*.yaml.
amr_add_test(test_navigation_sim
  SOURCES test_navigation_sim.cpp
  DEPS amr::amr_harness yaml-cpp
  TIMEOUT 900)
