# amr_report: a navigation run's record into a picture (PNG) and a JSON summary (clearance from
# ground truth, path length, replans), and the /proc CPU reading of the demo. No DDS, no clock:
# amr_run_report feeds it from topics.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
amr_add_library(amr_report
  SOURCES
    src/run_report.cpp
    src/draw.cpp
    src/proc_cpu.cpp
  PUBLIC_DEPS
    amr::amr_maps
    Eigen3::Eigen
    opencv_core
  PRIVATE_DEPS
    amr::amr_files
    opencv_imgproc
    opencv_imgcodecs
)
