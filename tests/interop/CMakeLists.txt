# ROS 2 interoperability: amr_interop_peer is a ROS 2 stand-in written against the Cyclone DDS C
# API and the idlc C types only (amr_msgs is those generated C files; no middleware or runtime
# code). test_interop runs it against the real node executables (docs/interop.md).
add_executable(amr_interop_peer interop_peer.cpp)
target_link_libraries(amr_interop_peer PRIVATE amr::amr_msgs CycloneDDS::ddsc)
target_compile_definitions(amr_interop_peer PRIVATE
  AMR_INTEROP_DDS_CONFIG="${AMR_CONFIG_DIR}/dds/loopback.xml")
amr_set_warnings(amr_interop_peer)

# SERIAL: the base case asserts the issue's wall-clock acceptance bounds (0.5 s, 0.3 s), which a
# loaded 2-core CI machine running other tests beside it could break (about 16 s in all).
amr_add_test(test_interop
  SOURCES test_interop.cpp
  DEPS amr::amr_io
  TIMEOUT 180
  SERIAL)
target_include_directories(test_interop PRIVATE ${AMR_SOURCE_DIR}/tests/common)
add_dependencies(test_interop amr_interop_peer amr_mecanum_base amr_simulator
                 amr_robot_state_publisher amr_scan_monitor amr_mapping amr)
