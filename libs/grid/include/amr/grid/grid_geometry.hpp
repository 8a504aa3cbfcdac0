#pragma once

// Where the cells of a planar grid are (no contents): resolution, origin pose and size.
//
// Cell coordinates: cell (i, j) covers [i, i + 1) x [j, j + 1), i.e. cells are half-open, so
// a point on a shared edge belongs to the cell with the larger index. The origin is the pose of
// the outer corner of cell (0, 0) in the world (map) frame, as in nav_msgs/OccupancyGrid.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace amr::grid {

struct Cell {
  std::int64_t x = 0;  // column, along the grid's x axis
  std::int64_t y = 0;  // row, along the grid's y axis (row 0 at the origin)
  bool operator==(const Cell&) const = default;
};

struct GridSize {
  std::int64_t width = 0;   // cells along x
  std::int64_t height = 0;  // cells along y

  bool contains(const Cell& c) const { return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height; }
};

struct GridGeometry {
  double resolution_m = 0.05;  // cell edge
  double origin_x_m = 0.0;     // world pose of the outer corner of cell (0, 0)
  double origin_y_m = 0.0;
  double origin_yaw_rad = 0.0;
  GridSize size;

  /// Readable problems (resolution not > 0, non-finite origin, negative size); empty if fine.
  std::vector<std::string> validate() const;

  /// World point -> cell coordinates (continuous: the cell is the floor of each component).
  Eigen::Vector2d worldToCells(const Eigen::Vector2d& p) const {
    const double c = std::cos(origin_yaw_rad);
    const double s = std::sin(origin_yaw_rad);
    const double dx = p.x() - origin_x_m;
    const double dy = p.y() - origin_y_m;
    return {(c * dx + s * dy) / resolution_m, (-s * dx + c * dy) / resolution_m};
  }
  /// World direction (or displacement) -> cell units.
  Eigen::Vector2d directionToCells(const Eigen::Vector2d& d) const {
    const double c = std::cos(origin_yaw_rad);
    const double s = std::sin(origin_yaw_rad);
    return {(c * d.x() + s * d.y()) / resolution_m, (-s * d.x() + c * d.y()) / resolution_m};
  }
  /// Cell coordinates -> world point.
  Eigen::Vector2d cellsToWorld(const Eigen::Vector2d& g) const {
    const double c = std::cos(origin_yaw_rad);
    const double s = std::sin(origin_yaw_rad);
    const double gx = g.x() * resolution_m;
    const double gy = g.y() * resolution_m;
    return {origin_x_m + c * gx - s * gy, origin_y_m + s * gx + c * gy};
  }
  /// World centre of a cell (any index, no bounds check).
  Eigen::Vector2d cellCentre(const Cell& cell) const {
    return cellsToWorld({static_cast<double>(cell.x) + 0.5, static_cast<double>(cell.y) + 0.5});
  }
};

}  // namespace amr::grid
