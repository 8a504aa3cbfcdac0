# `amr goal` and `amr cancel` as processes against a fake navigator in the test process, over
# DDS on loopback (docs/navigation-protocol.md): acknowledgement, repeats, the goal's fields,
# exit codes, --wait output, --timeout and Ctrl-C cancels (issue 16).
amr_add_test(test_cli_goal SOURCES test_cli_goal.cpp DEPS amr::amr_runtime TIMEOUT 120)
target_include_directories(test_cli_goal PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_cli_goal amr)
