# The node side of the tf message filter: real nodes, own DDS domain.
amr_add_test(test_tf_message_filter
  SOURCES test_message_filter_node.cpp
  DEPS amr::amr_tf_ros amr::amr_runtime
  TIMEOUT 120)
target_include_directories(test_tf_message_filter PRIVATE
  ${AMR_SOURCE_DIR}/tests/common ${AMR_SOURCE_DIR}/tests/runtime)
