#pragma once

// Ray casting primitives of the simulated sensors (private to amr_simulation).

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/se2.hpp"
#include "amr/grid/raycast.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "amr/simulation/scenario.hpp"

namespace amr::simulation::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Occupied cells of a map as a flat byte mask (occupied = value >= 50; unknown and free are
/// empty space), with the map-frame <-> grid-frame transform.
class GridMask {
 public:
  explicit GridMask(const maps::OccupancyGrid& grid);

  bool occupied(std::int64_t ix, std::int64_t iy) const {
    return ix >= 0 && iy >= 0 && ix < width_ && iy < height_ &&
           mask_[static_cast<std::size_t>(iy * width_ + ix)] != 0;
  }
  bool inBounds(std::int64_t ix, std::int64_t iy) const {
    return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
  }
  double resolution() const { return resolution_; }
  /// Map-frame point -> grid frame (metres from the lower-left corner, axes along the cells).
  Eigen::Vector2d pointToGrid(double x, double y) const {
    const double dx = x - origin_x_;
    const double dy = y - origin_y_;
    return {cos_ * dx + sin_ * dy, -sin_ * dx + cos_ * dy};
  }
  Eigen::Vector2d directionToGrid(double dx, double dy) const {
    return {cos_ * dx + sin_ * dy, -sin_ * dx + cos_ * dy};
  }
  /// Map-frame centre of cell (ix, iy).
  Eigen::Vector2d cellCentre(std::int64_t ix, std::int64_t iy) const;
  double originYaw() const { return origin_yaw_; }

  /// First hit along origin + t * direction (grid frame, metres; direction need not be unit)
  /// for t in [0, t_max], by the shared grid traversal (amr/grid/raycast.hpp). For every
  /// occupied cell crossed, calls hit(t_enter, t_exit) which returns the hit distance or +inf
  /// to continue. Returns the first hit or +inf.
  template <typename HitInCell>
  double cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double t_max,
              const HitInCell& hit) const {
    double result = kInf;
    grid::traverseRayCells(size_, origin * inv_resolution_, direction * inv_resolution_, t_max,
                           [&](const grid::CellVisit& v) {
                             if (mask_[static_cast<std::size_t>(v.cell.y * width_ + v.cell.x)] == 0)
                               return grid::Visit::kContinue;
                             const double h = hit(v.t_enter, v.t_exit);
                             if (h == kInf) return grid::Visit::kContinue;
                             result = h;
                             return grid::Visit::kStop;
                           });
    return result;
  }

 private:
  std::int64_t width_ = 0;
  std::int64_t height_ = 0;
  grid::GridSize size_;
  double resolution_ = 0.05;
  double inv_resolution_ = 20.0;
  double origin_x_ = 0.0;
  double origin_y_ = 0.0;
  double origin_yaw_ = 0.0;
  double cos_ = 1.0;
  double sin_ = 0.0;
  std::vector<std::uint8_t> mask_;
};

/// An obstacle at one pose, prepared for intersection tests (map frame, z up from the floor).
struct Solid {
  ShapeKind kind = ShapeKind::kBox;
  double cx = 0.0;
  double cy = 0.0;
  double cos_yaw = 1.0;
  double sin_yaw = 0.0;
  double half_x = 0.0;  // box
  double half_y = 0.0;
  double radius = 0.0;  // cylinder, sphere
  double z_min = 0.0;
  double z_max = 0.0;
  double sphere_cz = 0.0;
  double bounding_radius = 0.0;  // in xy, about (cx, cy)
};

Solid makeSolid(const ShapeSpec& shape, const geometry::Pose2& pose);

/// Smallest t >= 0 at which origin + t * direction (map frame, 3D) is inside the solid; 0 when
/// the origin is inside; +inf when the ray misses.
double intersect(const Solid& solid, const Eigen::Vector3d& origin,
                 const Eigen::Vector3d& direction);

}  // namespace amr::simulation::detail
