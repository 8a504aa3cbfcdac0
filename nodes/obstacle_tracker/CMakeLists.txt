# obstacle_tracker: moving obstacles from /scan_points (amr_perception over its own rolling
# window, docs/perception.md, The amr_obstacle_tracker node); publishes /tracked_obstacles.
amr_add_executable(amr_obstacle_tracker
  SOURCES main.cpp obstacle_tracker_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_costmap amr::amr_perception)
