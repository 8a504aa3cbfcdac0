amr_add_test(test_files SOURCES test_read_file.cpp DEPS amr::amr_files)
