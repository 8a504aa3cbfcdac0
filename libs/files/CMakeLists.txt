# Bounded reads of the files we are given (launch, parameters, scenarios, maps, URDF,
# camera_info). No dependencies, so that every library that reads a file can link it.
amr_add_library(amr_files
  SOURCES src/read_file.cpp
)
