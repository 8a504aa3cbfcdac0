# Order matters: a library comes after the ones it links.
# Algorithm libraries never link CycloneDDS; only `middleware` (amr_dds) does.
set(AMR_LIBS
  files         # bounded reads of regular files, the size limits (no dependencies)
  params        # YAML parameters into plain structs (no DDS)
  geometry      # SE(2)/SE(3) on Eigen
  grid          # grid geometry and the shared grid ray caster
  tf            # transform buffer
  fusion        # orientation filter, odometry EKF, scan merge (no DDS)
  kinematics    # Mecanum kinematics, limiting, wheel odometry
  robot_model   # URDF (urdfdom)
  maps          # map_server format I/O
  slam          # online 2D SLAM: correlative matching + odometry, log-odds map (after maps: uses its grid type)
  localization  # Monte Carlo localizer in a known map (no DDS)
  costmap       # costmap_2d-style layered costmaps: static, obstacle, inflation (no DDS)
  perception    # moving obstacles: background subtraction, blobs, Kalman tracks (no DDS)
  planning      # global planner search: D* Lite and A* on a costmap, path smoothing (no DDS)
  control       # local controllers: DAPF, APF, DWA behind one interface, collision monitor (no DDS)
  navigation    # the navigator's goal state machine and recovery behaviours (no DDS)
  report        # a run's picture (PNG) and JSON summary, /proc CPU figures (no DDS)
  simulation    # embedded world, simulated sensors and base
  harness       # closed-loop harness: World + navigation libraries on simulated time
  protocols     # AgileX CAN v2 and RPLIDAR codecs
  io            # CAN, serial transports over file descriptors
  rplidar_driver  # RPLIDAR A1 session: start-up sequence, scan assembly, reconnect (no I/O)
  base_driver   # Scout mini base: command watchdog, limiting, feedback, odometry (no I/O)
  camera_io     # D435i depth through V4L2 (Z16), IMU through IIO, camera_info YAML
  launch        # process supervision for `amr launch`
  middleware    # the only Cyclone DDS wrapper
  runtime       # node runtime: parameters, executor, logging, topic catalogue
  tf_ros        # /tf and /tf_static: conversions, listener, broadcasters (node side)
)
foreach(lib IN LISTS AMR_LIBS)
  if(NOT AMR_COMPONENTS STREQUAL "all" AND NOT lib IN_LIST AMR_COMPONENTS)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
