#pragma once

// The one costmap type of the navigation stack: a grid of uint8 costs with costmap_2d's values
// (docs/perception.md, Costmaps), its geometry, and the translation to nav_msgs/OccupancyGrid
// values that Nav2's costmap publisher uses, so RViz and Nav2 tools read it the same way.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/grid/grid_geometry.hpp"
#include "amr/maps/occupancy_grid.hpp"

namespace amr::costmap {

// costmap_2d's cost values (nav2_costmap_2d/cost_values.hpp); 1..252 are inflated costs.
inline constexpr std::uint8_t kFreeSpace = 0;
inline constexpr std::uint8_t kInscribedInflatedObstacle = 253;
inline constexpr std::uint8_t kLethalObstacle = 254;
inline constexpr std::uint8_t kNoInformation = 255;

/// Inclusive box of cells [min_x, max_x] x [min_y, max_y]; empty when min > max (the default).
struct CellBox {
  std::int64_t min_x = std::numeric_limits<std::int64_t>::max();
  std::int64_t min_y = std::numeric_limits<std::int64_t>::max();
  std::int64_t max_x = std::numeric_limits<std::int64_t>::min();
  std::int64_t max_y = std::numeric_limits<std::int64_t>::min();

  static CellBox of(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1) {
    return {x0, y0, x1, y1};
  }
  bool empty() const { return min_x > max_x || min_y > max_y; }
  std::int64_t width() const { return empty() ? 0 : max_x - min_x + 1; }
  std::int64_t height() const { return empty() ? 0 : max_y - min_y + 1; }
  bool contains(std::int64_t x, std::int64_t y) const {
    return x >= min_x && x <= max_x && y >= min_y && y <= max_y;
  }
  void expand(std::int64_t x, std::int64_t y);
  void expand(const CellBox& other);
  /// Grown by `cells` on every side (an empty box stays empty).
  CellBox grown(std::int64_t cells) const;
  /// Intersection with the cells of a width x height grid.
  CellBox clipped(std::int64_t width, std::int64_t height) const;
  bool operator==(const CellBox&) const = default;
};

/// Where the cells are. Costmaps are axis-aligned with their frame (as costmap_2d: no yaw).
struct CostmapGeometry {
  double resolution_m = 0.05;  // cell edge
  double origin_x_m = 0.0;     // outer corner of cell (0, 0) in the costmap frame
  double origin_y_m = 0.0;
  std::uint32_t width = 0;   // cells along x
  std::uint32_t height = 0;  // cells along y (need not equal width)

  /// Readable problems (resolution not finite and > 0, non-finite origin); empty if fine.
  std::vector<std::string> validate() const;
  /// The same lattice for the shared ray caster (amr/grid/raycast.hpp).
  grid::GridGeometry grid() const;
  bool operator==(const CostmapGeometry&) const = default;
};

class Costmap {
 public:
  Costmap() = default;
  Costmap(const CostmapGeometry& geometry, std::uint8_t default_value);

  const CostmapGeometry& geometry() const { return geometry_; }
  std::uint32_t width() const { return geometry_.width; }
  std::uint32_t height() const { return geometry_.height; }
  double resolution() const { return geometry_.resolution_m; }
  std::uint8_t defaultValue() const { return default_value_; }

  bool inBounds(std::int64_t x, std::int64_t y) const {
    return x >= 0 && y >= 0 && x < geometry_.width && y < geometry_.height;
  }
  std::size_t index(std::int64_t x, std::int64_t y) const {
    return static_cast<std::size_t>(y) * geometry_.width + static_cast<std::size_t>(x);
  }
  /// Unchecked access: (x, y) must be inBounds.
  std::uint8_t cost(std::int64_t x, std::int64_t y) const { return cells_[index(x, y)]; }
  void setCost(std::int64_t x, std::int64_t y, std::uint8_t cost) { cells_[index(x, y)] = cost; }
  /// Row-major, row 0 at the origin (as nav_msgs/OccupancyGrid).
  const std::vector<std::uint8_t>& data() const { return cells_; }
  std::vector<std::uint8_t>& data() { return cells_; }

  /// Cell holding a point of the costmap frame; nullopt outside or for NaN.
  std::optional<grid::Cell> worldToCell(double x_m, double y_m) const;
  /// Centre of a cell (any index, no bounds check).
  Eigen::Vector2d cellCentre(std::int64_t x, std::int64_t y) const;
  CellBox fullBox() const;

  void fill(std::uint8_t value);
  /// Sets the cells of `box` (clipped to the map) to `value`.
  void fill(const CellBox& box, std::uint8_t value);

  /// Takes a new geometry. With the same resolution, the cells whose place lies in both keep
  /// their cost (the offset between the origins is rounded to whole cells: the rolling window
  /// moves by whole cells) and the others get the default value; with another resolution every
  /// cell gets the default value.
  void reframe(const CostmapGeometry& geometry);

 private:
  CostmapGeometry geometry_;
  std::uint8_t default_value_ = kNoInformation;
  std::vector<std::uint8_t> cells_;
};

/// The nav_msgs/OccupancyGrid value of a cost, as Nav2's Costmap2DPublisher translates it:
/// 0 -> 0, 1..252 -> 1 + 97 * (cost - 1) / 251 (integer division, 1..98), 253 -> 99,
/// 254 -> 100, 255 -> -1.
std::int8_t toOccupancyValue(std::uint8_t cost);

/// The whole costmap as an occupancy grid (origin yaw 0), for /<name>/costmap.
maps::OccupancyGrid toOccupancyGrid(const Costmap& costmap);

/// map_msgs/OccupancyGridUpdate without ROS types: a box of the grid, row-major values.
struct OccupancyGridUpdate {
  std::uint32_t x = 0;  // cell of the box's first value
  std::uint32_t y = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::int8_t> data;  // width * height values, 0..100 or -1
};

/// The translated values of `box` (clipped to the map; `out` is reused: no allocation once warm).
void toOccupancyGridUpdate(const Costmap& costmap, const CellBox& box, OccupancyGridUpdate& out);

}  // namespace amr::costmap
