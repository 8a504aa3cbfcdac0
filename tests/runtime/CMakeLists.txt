# The node executor: post(), contained callback failures, use_sim_time, time jumps (tf_ros).
amr_add_test(test_node_executor
  SOURCES test_post.cpp test_callback_failures.cpp test_sim_time.cpp test_tf_time_jump.cpp
          test_remove_subscription.cpp
  DEPS amr::amr_tf_ros amr::amr_runtime
  TIMEOUT 120)
target_include_directories(test_node_executor PRIVATE ${AMR_SOURCE_DIR}/tests/common)

# Replaces the global operator new and malloc to count allocations: its own executable.
amr_add_test(test_executor_allocations
  SOURCES test_executor_allocations.cpp
  DEPS amr::amr_runtime
  TIMEOUT 60)
target_include_directories(test_executor_allocations PRIVATE ${AMR_SOURCE_DIR}/tests/common)
