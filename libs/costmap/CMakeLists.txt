# amr_costmap: the costmap type (costmap_2d's cost values) and its layers (static, obstacle,
# inflation) run by a layered costmap, global or rolling window (docs/perception.md, Costmaps).
# No DDS, no clock: the amr_costmap node feeds it and publishes the results.
amr_add_library(amr_costmap
  SOURCES
    src/costmap.cpp
    src/layered_costmap.cpp
    src/static_layer.cpp
    src/obstacle_layer.cpp
    src/inflation_layer.cpp
    src/footprint.cpp
  PUBLIC_DEPS
    amr::amr_grid
    amr::amr_geometry
    amr::amr_maps
    Eigen3::Eigen
)
