#pragma once

// Grid ray caster: the Amanatides-Woo traversal of the cells a segment or ray crosses, in
// order, with a visitor that may stop early. One implementation for the simulated sensors,
// likelihood fields / ray casting in localization, SLAM and costmap clearing.
//
// Which cells are visited (cells are half-open, [i, i + 1) x [j, j + 1), see grid_geometry.hpp):
// - exactly the cells in which the segment has positive length, in the order the ray meets
//   them; a zero-length segment visits the one cell that contains its point;
// - so a ray running exactly along a grid line visits the cells on the + side of that line
//   (the row or column whose half-open interval contains the coordinate); a ray starting exactly
//   on a cell edge and leaving it towards - does not visit the cell beyond that edge; a segment
//   ending exactly on an edge does not visit the cell behind it;
// - tie rule: a ray passing exactly through a cell corner steps diagonally: the two cells that
//   share only that corner point with the ray are not visited.
// - the grid clips the ray: a ray that starts outside begins at the cell where it enters, and
//   the traversal ends where it leaves.
// Non-finite inputs, a negative or NaN t_max, or an empty grid visit nothing.
//
// Exactness: the first boundary crossings and those near the end are exactly rounded divisions
// from the start point (between them, increments: a few ulps over hundreds of cells), so in cell
// coordinates a segment that ends exactly on a boundary reaches it at t = end exactly and does
// not enter the next cell, and a start or end on an edge follows the rules above. World coordinates
// add the rounding of the world -> cell conversion (one rotation and one division by the
// resolution).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "amr/grid/grid_geometry.hpp"

namespace amr::grid {

/// One visited cell and the part of the ray inside it, t_enter <= t_exit (the units of t are
/// those of the function called: cells, metres, or multiples of the ray's direction).
struct CellVisit {
  Cell cell;
  double t_enter = 0.0;  // where the ray enters the cell (the start, or where it enters the grid)
  double t_exit = 0.0;   // where it leaves the cell (at most the end)
};

enum class Visit { kContinue, kStop };

struct Traversal {
  std::size_t cells = 0;  // cells visited (the visitor was called this many times)
  bool stopped = false;   // the visitor returned Visit::kStop (at the last visited cell)
};

namespace detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Visitors may return Visit or nothing (visit every cell).
template <typename Visitor>
bool visitStops(Visitor& visit, const CellVisit& v) {
  if constexpr (std::is_void_v<std::invoke_result_t<Visitor&, const CellVisit&>>) {
    visit(v);
    return false;
  } else {
    return visit(v) == Visit::kStop;
  }
}

// First cell index along one axis at coordinate p for a ray moving with sign of d: the cell
// in which the ray has positive length right after p (on an edge, the side it moves into).
inline std::int64_t startIndex(double p, double d) {
  return d < 0.0 ? static_cast<std::int64_t>(std::ceil(p)) - 1
                 : static_cast<std::int64_t>(std::floor(p));
}

// Core: o + t * d in cell coordinates for t in [0, t_max]; reports t * scale.
template <typename Visitor>
Traversal traverse(const GridSize& size, double ox, double oy, double dx, double dy, double t_max,
                   double scale, Visitor& visit) {
  Traversal out;
  if (size.width <= 0 || size.height <= 0) return out;
  if (!std::isfinite(ox) || !std::isfinite(oy) || !std::isfinite(dx) || !std::isfinite(dy) ||
      !(t_max >= 0.0)) {
    return out;
  }
  const auto w = static_cast<double>(size.width);
  const auto h = static_cast<double>(size.height);
  if ((dx == 0.0 && dy == 0.0) || t_max == 0.0) {  // a point
    const Cell c{static_cast<std::int64_t>(std::floor(ox)),
                 static_cast<std::int64_t>(std::floor(oy))};
    if (ox >= 0.0 && oy >= 0.0 && ox < w && oy < h) {
      ++out.cells;
      out.stopped = visitStops(visit, CellVisit{c, 0.0, 0.0});
    }
    return out;
  }

  // Clip [0, t_max] to the grid rectangle [0, w] x [0, h] (half-open for a ray along an axis).
  double t0 = 0.0;
  double t1 = t_max;
  double entry_x = -kInf;
  double entry_y = -kInf;
  if (dx == 0.0) {
    if (!(ox >= 0.0 && ox < w)) return out;
  } else {
    const double a = (0.0 - ox) / dx;
    const double b = (w - ox) / dx;
    entry_x = std::min(a, b);
    t0 = std::max(t0, entry_x);
    t1 = std::min(t1, std::max(a, b));
  }
  if (dy == 0.0) {
    if (!(oy >= 0.0 && oy < h)) return out;
  } else {
    const double a = (0.0 - oy) / dy;
    const double b = (h - oy) / dy;
    entry_y = std::min(a, b);
    t0 = std::max(t0, entry_y);
    t1 = std::min(t1, std::max(a, b));
  }
  // Entering at the far end of the segment, or touching the grid only at its edge: nothing
  // has positive length inside (a zero-length segment was handled above).
  if (!(t0 < t1)) return out;

  // Start cell; on the axis through whose edge the ray enters, the entry coordinate is exact.
  const double px = t0 == entry_x ? (dx > 0.0 ? 0.0 : w) : ox + t0 * dx;
  const double py = t0 == entry_y ? (dy > 0.0 ? 0.0 : h) : oy + t0 * dy;
  Cell c{startIndex(px, dx), startIndex(py, dy)};
  // Rounding of o + t0 * d can put a start on the rim one cell out: keep it in the grid.
  c.x = std::clamp<std::int64_t>(c.x, 0, size.width - 1);
  c.y = std::clamp<std::int64_t>(c.y, 0, size.height - 1);
  const std::int64_t step_x = dx > 0.0 ? 1 : -1;
  const std::int64_t step_y = dy > 0.0 ? 1 : -1;
  // Next boundary along each axis: exactly rounded at the start, then by increments (the
  // classic traversal; drifts by a few ulps over hundreds of cells), exactly rounded again near
  // the end, so a segment that ends on a boundary stops there.
  const double delta_x = dx != 0.0 ? std::abs(1.0 / dx) : kInf;
  const double delta_y = dy != 0.0 ? std::abs(1.0 / dy) : kInf;
  const auto boundaryX = [&](std::int64_t ix) {
    return static_cast<double>(dx > 0.0 ? ix + 1 : ix) - ox;
  };
  const auto boundaryY = [&](std::int64_t iy) {
    return static_cast<double>(dy > 0.0 ? iy + 1 : iy) - oy;
  };
  const double near_end = t1 - 1e-12 * (1.0 + t1);
  double next_x = dx != 0.0 ? boundaryX(c.x) / dx : kInf;
  double next_y = dy != 0.0 ? boundaryY(c.y) / dy : kInf;
  double t = t0;
  while (true) {
    double t_next = std::min(next_x, next_y);
    if (t_next >= near_end) {  // the last cells: decide on exactly rounded crossings
      if (dx != 0.0) next_x = boundaryX(c.x) / dx;
      if (dy != 0.0) next_y = boundaryY(c.y) / dy;
      t_next = std::min(next_x, next_y);
    }
    const double t_exit = std::min(t_next, t1);
    ++out.cells;
    if (visitStops(visit, CellVisit{c, t * scale, t_exit * scale})) {
      out.stopped = true;
      return out;
    }
    if (!(t_next < t1)) return out;  // the segment ends in this cell (or on its far edge)
    // Tie (exactly through a corner): step both axes, the corner's side cells are not crossed.
    if (next_x == t_next) {
      c.x += step_x;
      next_x += delta_x;
    }
    if (next_y == t_next) {
      c.y += step_y;
      next_y += delta_y;
    }
    t = t_next;
    if (!size.contains(c)) return out;  // left the grid (rounding at the clip boundary)
  }
}

}  // namespace detail

/// Segment from `start` to `end` in cell coordinates; t = distance from start, in cells.
template <typename Visitor>
Traversal traverseCells(const GridSize& size, const Eigen::Vector2d& start,
                        const Eigen::Vector2d& end, Visitor&& visit) {
  const Eigen::Vector2d d = end - start;
  return detail::traverse(size, start.x(), start.y(), d.x(), d.y(), 1.0, d.norm(), visit);
}

/// Ray origin + t * direction in cell coordinates for t in [0, t_max] (t_max may be +inf: up to
/// the grid's edge); t is reported as is (in multiples of `direction`).
template <typename Visitor>
Traversal traverseRayCells(const GridSize& size, const Eigen::Vector2d& origin,
                           const Eigen::Vector2d& direction, double t_max, Visitor&& visit) {
  return detail::traverse(size, origin.x(), origin.y(), direction.x(), direction.y(), t_max, 1.0,
                          visit);
}

/// Segment between two world (map frame) points; t = distance from start, in metres.
template <typename Visitor>
Traversal traverse(const GridGeometry& grid, const Eigen::Vector2d& start_world,
                   const Eigen::Vector2d& end_world, Visitor&& visit) {
  const Eigen::Vector2d s = grid.worldToCells(start_world);
  const Eigen::Vector2d d = grid.worldToCells(end_world) - s;
  return detail::traverse(grid.size, s.x(), s.y(), d.x(), d.y(), 1.0,
                          (end_world - start_world).norm(), visit);
}

/// World ray origin + t * direction for t in [0, t_max]; t in multiples of `direction`
/// (metres when it is a unit vector).
template <typename Visitor>
Traversal traverseRay(const GridGeometry& grid, const Eigen::Vector2d& origin_world,
                      const Eigen::Vector2d& direction_world, double t_max, Visitor&& visit) {
  const Eigen::Vector2d o = grid.worldToCells(origin_world);
  const Eigen::Vector2d d = grid.directionToCells(direction_world);
  return detail::traverse(grid.size, o.x(), o.y(), d.x(), d.y(), t_max, 1.0, visit);
}

/// The first visited cell for which occupied(cell) is true (its t_enter is the hit distance),
/// or nullopt: the simulator's and a beam model's "first obstacle along the beam".
template <typename Occupied>
std::optional<CellVisit> firstHitRay(const GridGeometry& grid, const Eigen::Vector2d& origin_world,
                                     const Eigen::Vector2d& direction_world, double t_max,
                                     Occupied&& occupied) {
  std::optional<CellVisit> hit;
  traverseRay(grid, origin_world, direction_world, t_max, [&](const CellVisit& v) {
    if (!occupied(v.cell)) return Visit::kContinue;
    hit = v;
    return Visit::kStop;
  });
  return hit;
}

/// As firstHitRay, for the segment between two world points (t in metres from start).
template <typename Occupied>
std::optional<CellVisit> firstHit(const GridGeometry& grid, const Eigen::Vector2d& start_world,
                                  const Eigen::Vector2d& end_world, Occupied&& occupied) {
  std::optional<CellVisit> hit;
  traverse(grid, start_world, end_world, [&](const CellVisit& v) {
    if (!occupied(v.cell)) return Visit::kContinue;
    hit = v;
    return Visit::kStop;
  });
  return hit;
}

}  // namespace amr::grid
