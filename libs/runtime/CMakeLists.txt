# Node runtime: options, parameters, executor, logging, names and the topic catalogue.
file(READ ${AMR_CONFIG_DIR}/dds/loopback.xml AMR_LOOPBACK_XML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AMR_CONFIG_DIR}/dds/loopback.xml)
configure_file(src/default_dds_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_dds_config.cpp @ONLY)

amr_add_library(amr_runtime
  SOURCES
    src/config_path.cpp
    src/diagnostics.cpp
    src/logging.cpp
    src/names.cpp
    src/node.cpp
    src/node_options.cpp
    src/run_node.cpp
    src/topics.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/default_dds_config.cpp
  PUBLIC_DEPS amr::amr_dds amr::amr_msgs amr::amr_params spdlog::spdlog Threads::Threads
)
