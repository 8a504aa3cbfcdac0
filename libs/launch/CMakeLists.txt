amr_add_library(amr_launch
  SOURCES src/launch_description.cpp src/launcher.cpp
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS amr::amr_files yaml-cpp)
