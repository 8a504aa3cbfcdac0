# costmap: the global and the local costmap (amr_costmap library), one executable run twice from
# parameters. The target is amr_costmap_node (amr_costmap is the library); the binary amr_costmap.
amr_add_executable(amr_costmap_node
  SOURCES main.cpp costmap_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_costmap)
set_target_properties(amr_costmap_node PROPERTIES OUTPUT_NAME amr_costmap)
# The default robot description is found relative to the repository.
target_compile_definitions(amr_costmap_node PRIVATE AMR_SOURCE_DIR="${AMR_SOURCE_DIR}")
