# controller: the local controller node, amr_control's DAPF / APF / DWA and the collision
# monitor (docs/control.md, The amr_controller node).
amr_add_executable(amr_controller
  SOURCES main.cpp controller_node.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_control)
# The default robot description is found relative to the repository.
target_compile_definitions(amr_controller PRIVATE AMR_SOURCE_DIR="${AMR_SOURCE_DIR}")
