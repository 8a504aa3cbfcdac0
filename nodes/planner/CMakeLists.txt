# planner: the global planner node, amr_planning's GlobalPlanner on the global costmap
# (docs/planning.md, The amr_planner node).
amr_add_executable(amr_planner
  SOURCES main.cpp planner_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_planning)
