# Node-side glue between the transform buffer and DDS: message conversions, listener and
# broadcasters for /tf and /tf_static (the tf2_ros counterpart), the cloud intake, and the
# footprint parameters the nodes share.
amr_add_library(amr_tf_ros
  SOURCES
    src/cloud_intake.cpp
    src/conversions.cpp
    src/footprint_params.cpp
    src/message_filter.cpp
    src/point_cloud.cpp
    src/transform_broadcaster.cpp
    src/transform_listener.cpp
  PUBLIC_DEPS amr::amr_tf amr::amr_runtime amr::amr_robot_model
)
