amr_add_test(test_tf SOURCES test_tf.cpp test_message_filter.cpp DEPS amr::amr_tf)
