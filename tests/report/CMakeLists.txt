amr_add_test(test_report
  SOURCES test_run_report.cpp test_draw.cpp test_proc_cpu.cpp
  DEPS amr::amr_report)
