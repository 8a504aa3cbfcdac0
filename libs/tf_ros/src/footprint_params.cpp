#include "amr/tf_ros/footprint_params.hpp"

#include "amr/robot_model/footprint.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/runtime/config_path.hpp"
#include "amr/runtime/run_node.hpp"

namespace amr::tf_ros {

void declareFootprintParams(params::Registry& registry, FootprintSource& s) {
  registry.declare(
      "robot_description_file", s.robot_description_file,
      {.description = "URDF whose collision shapes give the footprint; relative paths are "
                      "tried against the working directory, then the repository"});
  registry.declare(
      "footprint_links", s.footprint_links,
      {.description = "links whose collision shapes make the footprint; empty: every link"});
  registry.declare("footprint", s.footprint,
                   {.description = "footprint polygon [x0, y0, x1, y1, ...] in robot_base_frame, "
                                   "overrides the URDF; empty: from the URDF",
                    .unit = "m",
                    .min = -50.0,
                    .max = 50.0});
}

std::vector<Eigen::Vector2d> polygonFromXy(const std::vector<double>& xy) {
  std::vector<Eigen::Vector2d> polygon;
  for (std::size_t i = 0; i + 1 < xy.size(); i += 2)
    polygon.emplace_back(xy[i], xy[i + 1]);
  return polygon;
}

std::vector<std::string> footprintSourceErrors(const FootprintSource& s) {
  std::vector<std::string> errors;
  if (!s.footprint.empty()) {
    if (s.footprint.size() % 2 != 0)
      errors.emplace_back("footprint must hold pairs [x0, y0, x1, y1, ...]");
  } else if (s.robot_description_file.empty()) {
    errors.emplace_back("robot_description_file is empty and no footprint given");
  }
  return errors;
}

std::vector<Eigen::Vector2d> loadFootprint(const FootprintSource& s,
                                           const std::filesystem::path& source_dir) {
  if (!s.footprint.empty()) return polygonFromXy(s.footprint);
  try {
    const auto model =
        robot_model::loadUrdfFile(resolveConfigPath(s.robot_description_file, source_dir));
    return robot_model::footprintPolygon(model, {.links = s.footprint_links});
  } catch (const robot_model::RobotModelError& e) {
    throw ConfigError(std::string("robot_description_file: ") + e.what());
  }
}

}  // namespace amr::tf_ros
