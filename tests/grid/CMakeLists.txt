amr_add_test(test_grid SOURCES test_raycast.cpp DEPS amr::amr_grid)
