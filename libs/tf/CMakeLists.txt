amr_add_library(amr_tf
  SOURCES src/message_filter.cpp src/time.cpp src/transform_buffer.cpp
  PUBLIC_DEPS amr::amr_geometry)
