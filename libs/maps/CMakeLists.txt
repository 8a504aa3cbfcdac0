# amr_maps: map_server / Nav2 map YAML + image (PGM, PNG) reading and writing.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)

amr_add_library(amr_maps
  SOURCES
    src/occupancy_grid.cpp
    src/map_error.cpp
    src/pgm.cpp
    src/image_io.cpp
    src/map_io.cpp
  PRIVATE_DEPS amr::amr_files yaml-cpp opencv_core opencv_imgcodecs
)
