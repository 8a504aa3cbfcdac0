# Pure codecs and emulator cores for the AgileX CAN v2 and Slamtec RPLIDAR A1 protocols.
# No DDS, no I/O, no clock reads; <linux/can.h> only in the header-only socketcan_adapter.hpp.
amr_add_library(amr_protocols
  SOURCES
    src/agilex.cpp
    src/scout_emulator.cpp
    src/rplidar.cpp
    src/scan_stream_parser.cpp
    src/laser_scan.cpp
    src/rplidar_emulator.cpp
  # The Scout emulator moves its body with the project's Mecanum kinematics.
  PUBLIC_DEPS amr::amr_geometry amr::amr_kinematics
)
