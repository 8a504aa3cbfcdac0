# scan_fusion: lidars + depth cameras into one /scan and /scan_points (amr_fusion).
amr_add_executable(amr_scan_fusion
  SOURCES main.cpp scan_fusion_node.cpp
  DEPS amr::amr_runtime amr::amr_fusion amr::amr_tf_ros amr::amr_robot_model)
# The default robot description is found relative to the repository.
target_compile_definitions(amr_scan_fusion PRIVATE AMR_SOURCE_DIR="${AMR_SOURCE_DIR}")
