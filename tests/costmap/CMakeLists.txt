# amr_costmap: cost values and translation, the static, obstacle and inflation layers on
# hand-built grids (inflation checked cell by cell against costmap_2d's formula), update boxes,
# the rolling window, footprint radii from the shipped URDF.
amr_add_test(test_costmap
  SOURCES
    test_costmap.cpp
    test_layers.cpp
    test_inflation.cpp
    test_layered_costmap.cpp
  DEPS amr::amr_costmap amr::amr_robot_model)
