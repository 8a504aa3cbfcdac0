# navigator: the goal protocol's server, amr_navigation's Navigator driving the planner and the
# controller (docs/navigation.md, The amr_navigator node).
amr_add_executable(amr_navigator
  SOURCES main.cpp navigator_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_navigation)
