find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)

# The lab map's layout is shared by its generator and by the test that checks the committed files.
add_library(amr_maps_cim_lab_layout STATIC cim_lab_layout.cpp)
target_include_directories(amr_maps_cim_lab_layout PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(amr_maps_cim_lab_layout PUBLIC amr::amr_maps)
amr_set_warnings(amr_maps_cim_lab_layout)

# Regenerate config/maps/cim_lab.{yaml,pgm}:  build/bin/amr_make_cim_lab config/maps/cim_lab
amr_add_executable(amr_make_cim_lab SOURCES make_cim_lab.cpp DEPS amr_maps_cim_lab_layout)

# Same for the office map:  build/bin/amr_make_office config/maps/office
add_library(amr_maps_office_layout STATIC office_layout.cpp)
target_include_directories(amr_maps_office_layout PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(amr_maps_office_layout PUBLIC amr::amr_maps)
amr_set_warnings(amr_maps_office_layout)
amr_add_executable(amr_make_office SOURCES make_office.cpp DEPS amr_maps_office_layout)

amr_add_test(test_maps
  SOURCES test_pgm.cpp test_map_io.cpp test_map_errors.cpp test_cim_lab.cpp test_office.cpp
  DEPS amr::amr_maps amr::amr_files amr_maps_cim_lab_layout amr_maps_office_layout opencv_core opencv_imgcodecs
)
