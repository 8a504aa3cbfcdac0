#pragma once

// The robot's footprint polygon (base_footprint frame) and the two radii the inflation needs, as
// nav2_costmap_2d's calculateMinAndMaxDistances computes them.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace amr::costmap {

struct FootprintRadii {
  double inscribed_m = 0.0;      // nearest edge to the robot's origin
  double circumscribed_m = 0.0;  // farthest vertex
};

/// Readable problems (fewer than 3 vertices, a non-finite vertex); empty if fine.
std::vector<std::string> validateFootprint(const std::vector<Eigen::Vector2d>& polygon);

/// Inscribed radius: the smallest distance from (0, 0) to an edge (segment) of the closed
/// polygon; circumscribed: the largest distance to a vertex.
FootprintRadii footprintRadii(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace amr::costmap
