# URDF robot description (urdfdom). No DDS, no clock.
# Debian 12's urdfdom 3.0 exports imported targets urdfdom::urdfdom_model (which links
# console_bridge, urdfdom_headers and TinyXML 2.6). TinyXML is also used directly for
# the structural pre-check, so it is found explicitly rather than relied on transitively.
find_package(urdfdom REQUIRED)
find_path(AMR_TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(AMR_TINYXML_LIBRARY tinyxml REQUIRED)

amr_add_library(amr_robot_model
  SOURCES
    src/robot_model.cpp
    src/mecanum.cpp
    src/blocked_sectors.cpp
    src/footprint.cpp
    src/xml_check.cpp
  PUBLIC_DEPS
    Eigen3::Eigen
  PRIVATE_DEPS
    amr::amr_files
    urdfdom::urdfdom_model
    ${AMR_TINYXML_LIBRARY}
)
target_include_directories(amr_robot_model SYSTEM PRIVATE ${AMR_TINYXML_INCLUDE_DIR})
