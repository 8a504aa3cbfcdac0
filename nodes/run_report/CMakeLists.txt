# run_report: records a navigation run from the graph's topics and writes its picture (PNG) and
# JSON summary with amr_report (libs/report/README.md).
amr_add_executable(amr_run_report
  SOURCES main.cpp
  DEPS amr::amr_runtime amr::amr_tf_ros amr::amr_report amr::amr_robot_model)
# The default robot description is found relative to the repository.
target_compile_definitions(amr_run_report PRIVATE AMR_SOURCE_DIR="${AMR_SOURCE_DIR}")
