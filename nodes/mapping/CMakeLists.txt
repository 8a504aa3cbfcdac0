# mapping: online SLAM (amr_slam) or Monte Carlo localization in a known map (amr_localization).
amr_add_executable(amr_mapping
  SOURCES main.cpp mapping_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_slam amr::amr_localization amr::amr_maps)
# Relative map files are found relative to the repository too.
target_compile_definitions(amr_mapping PRIVATE AMR_SOURCE_DIR="${AMR_SOURCE_DIR}")
