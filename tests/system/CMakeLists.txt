# System tests: the whole navigation graph as processes over DDS on loopback (own domain), the
# simulator in the robot's place (issue 15's process test, issue 16's clean exit). Label
# "system": one goal on corridor_static, about 70 s of sim time at twice real time, so about 40 s
# of wall time (a failing run ends at the scenario's 120 s limit, 60 s of wall time).
amr_add_test(test_system_navigation
  SOURCES test_system_navigation.cpp
  DEPS amr::amr_runtime amr::amr_report
  TIMEOUT 240
  LABELS system)
target_include_directories(test_system_navigation PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_system_navigation amr_simulator amr_robot_state_publisher amr_odom_fusion
  amr_scan_fusion amr_mapping amr_costmap_node amr_obstacle_tracker amr_planner amr_controller)

# The clean-exit helpers (tests/common/stop.hpp, clean_exit.hpp) against a node stopped with
# SIGINT and one killed with SIGKILL, so the system tests' exit checks fail when they should.
amr_add_test(test_clean_exit
  SOURCES test_clean_exit.cpp
  DEPS amr::amr_runtime amr::amr_report
  TIMEOUT 60)
target_include_directories(test_clean_exit PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_clean_exit amr_scan_monitor)

# Issue 16's system tests: the same graph with amr_navigator, goals through the real `amr goal`
# (rejection, preemption, Ctrl-C, the far end on corridor_static; moving_headon; a blocked
# corridor ending FAILED after the recoveries), each graph's clean exit. About 3 min of wall
# time for the three at x2.
amr_add_test(test_system_goals
  SOURCES test_system_goals.cpp
  DEPS amr::amr_runtime amr::amr_report
  TIMEOUT 240
  LABELS system)
target_include_directories(test_system_goals PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_system_goals amr amr_simulator amr_robot_state_publisher amr_odom_fusion
  amr_scan_fusion amr_mapping amr_costmap_node amr_obstacle_tracker amr_planner amr_controller
  amr_navigator)
