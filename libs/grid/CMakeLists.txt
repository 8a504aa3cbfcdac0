# amr_grid: planar grid geometry and the shared grid ray caster (Amanatides-Woo), used by the
# simulator and by localization, SLAM and costmap clearing. No DDS, no OpenCV, no map files.
amr_add_library(amr_grid
  SOURCES src/grid_geometry.cpp
  PUBLIC_DEPS Eigen3::Eigen)
