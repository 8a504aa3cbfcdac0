#pragma once

// The bearings of a planar lidar that the robot's own chassis hides: one geometric rule shared by
// the simulator (which leaves those rays out) and scan fusion (which drops them as "no
// information"), so the two cannot disagree (docs/robot.md, Blocked sectors).

#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "amr/robot_model/robot_model.hpp"

namespace amr::robot_model {

/// [from, to] CCW in rad, in the sensor frame, within [-pi, pi], from <= to; a sector through
/// +-pi is split in two.
using AngularSector = std::pair<double, double>;

/// Sectors of `chassis_link`'s collision boxes cut by the scan plane of a lidar at
/// `base_to_sensor` (the lidar's pose in `chassis_link`): the span of each box's corner bearings.
/// A lidar inside a box is blocked all round. Boxes the scan plane misses block nothing.
std::vector<AngularSector> lidarBlockedSectors(const RobotModel& model,
                                               const Eigen::Isometry3d& base_to_sensor,
                                               std::string_view chassis_link = "base_link");

}  // namespace amr::robot_model
