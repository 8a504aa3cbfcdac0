amr_add_test(test_params SOURCES test_params.cpp DEPS amr::amr_params amr::amr_files)
