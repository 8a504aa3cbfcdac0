# amr_navigation: every transition of the goal state machine (repeats, preemption, cancels,
# timeouts, the recovery sequence and its bound, the reasons), and each recovery behaviour's
# twist and termination on a small kinematic loop.
amr_add_test(test_navigation SOURCES test_navigator.cpp test_recovery.cpp
  DEPS amr::amr_navigation)
