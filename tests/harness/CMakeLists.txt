amr_add_test(test_harness SOURCES test_harness.cpp DEPS amr::amr_harness)
