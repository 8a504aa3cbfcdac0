// The robot footprint parameters the nodes that need one share (amr_costmap's inflation,
// amr_controller's field and monitor): a polygon, or the collision shapes of a URDF.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/params/registry.hpp"

namespace amr::tf_ros {

struct FootprintSource {
  std::string robot_description_file = "config/robot/scout_mini.urdf";
  std::vector<std::string> footprint_links;  // empty: every link's collision shapes
  std::vector<double> footprint;             // [x0, y0, x1, y1, ...] m; empty: from the URDF
};

/// Declares `robot_description_file`, `footprint_links` and `footprint` on the fields of `s`.
void declareFootprintParams(params::Registry& registry, FootprintSource& s);

/// The polygon of `footprint` ([x0, y0, x1, y1, ...]; a trailing odd value is ignored).
std::vector<Eigen::Vector2d> polygonFromXy(const std::vector<double>& xy);

/// Errors of the source itself: odd `footprint`, or neither a polygon nor a URDF. The polygon's
/// shape is the caller's to judge (each consumer has its own rules).
std::vector<std::string> footprintSourceErrors(const FootprintSource& s);

/// The polygon, or the URDF's footprint (the file resolved as runtime::resolveConfigPath does
/// against `source_dir`). Throws runtime ConfigError ("robot_description_file: ...") when the
/// URDF cannot be read: a start-up error.
std::vector<Eigen::Vector2d> loadFootprint(const FootprintSource& s,
                                           const std::filesystem::path& source_dir);

}  // namespace amr::tf_ros
