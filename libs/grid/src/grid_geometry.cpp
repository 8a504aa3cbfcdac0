#include "amr/grid/grid_geometry.hpp"

namespace amr::grid {

std::vector<std::string> GridGeometry::validate() const {
  std::vector<std::string> errors;
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    errors.emplace_back("resolution_m must be finite and > 0");
  }
  if (!std::isfinite(origin_x_m) || !std::isfinite(origin_y_m) || !std::isfinite(origin_yaw_rad)) {
    errors.emplace_back("origin must be finite");
  }
  if (size.width < 0 || size.height < 0) errors.emplace_back("size must be >= 0");
  return errors;
}

}  // namespace amr::grid
