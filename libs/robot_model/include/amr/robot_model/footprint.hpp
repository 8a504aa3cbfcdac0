#pragma once

// The robot's planar footprint from its collision shapes, so the costmap's inflation and the
// simulator's collisions take the robot's size from one source (config/robot/scout_mini.urdf).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/robot_model/robot_model.hpp"

namespace amr::robot_model {

struct FootprintParams {
  // Links whose collision shapes count; empty: every link (chassis, wheels, lidars, cameras),
  // the same shapes as the simulator's collision rectangle.
  std::vector<std::string> links;
};

/// The axis-aligned rectangle bounding the xy projection of the collision shapes (boxes,
/// cylinders and spheres by their local bounding boxes; meshes are left out), in the root link's
/// frame (base_footprint), counter-clockwise from (min x, min y). Links behind moving joints are
/// placed at joint position 0. Throws RobotModelError when a named link is unknown or no shape
/// is found.
std::vector<Eigen::Vector2d> footprintPolygon(const RobotModel& model,
                                              const FootprintParams& params = {});

}  // namespace amr::robot_model
