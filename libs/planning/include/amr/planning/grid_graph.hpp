#pragma once

// The search graph and cost model the planners share (docs/planning.md, Cost model): an
// 8-connected graph over a costmap's cells.
// - A cell can be entered when its cost is below the inscribed value (253); lethal (254) and
//   inscribed cells never, unknown (255) ones only with allow_unknown (then as free space,
//   D* Lite's optimistic assumption).
// - A diagonal move needs both orthogonally adjacent cells enterable (no corner cutting).
// - The edge cost is the step length (1 or sqrt 2, in cells) times the factor of the cell
//   entered: 1 + cost_weight * cost / 252. The factor is >= 1, so the octile distance is a
//   consistent heuristic, and on a map without inflation costs a path costs its octile length.
// The graph reads the costmap it was given (a view: the caller keeps it alive and says which
// cells changed); its size is fixed at construction.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "amr/costmap/costmap.hpp"
#include "amr/grid/grid_geometry.hpp"

namespace amr::planning {

struct PlannerParams {
  double cost_weight = 3.0;    // factor 1 + cost_weight * cost / 252 on the step length
  bool allow_unknown = false;  // unknown cells enterable, as free space

  /// Readable problems (cost_weight not finite or outside [0, 1000]); empty if fine.
  std::vector<std::string> validate() const;
};

using CellIndex = std::uint32_t;
inline constexpr CellIndex kNoCell = std::numeric_limits<CellIndex>::max();
inline constexpr float kInfinity = std::numeric_limits<float>::infinity();
inline constexpr float kSqrt2 = 1.41421356237309504880F;

// Directions 0..7: +x, -x, +y, -y, then the diagonals; d ^ 1 is the opposite of d.
inline constexpr std::array<int, 8> kDirX = {1, -1, 0, 0, 1, -1, 1, -1};
inline constexpr std::array<int, 8> kDirY = {0, 0, 1, -1, 1, -1, -1, 1};
inline constexpr std::array<float, 8> kStep = {1.0F,   1.0F,   1.0F,   1.0F,
                                               kSqrt2, kSqrt2, kSqrt2, kSqrt2};

class GridGraph {
 public:
  GridGraph(const costmap::Costmap& costmap, const PlannerParams& params);

  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  std::size_t size() const { return static_cast<std::size_t>(width_) * height_; }
  const costmap::Costmap& costmap() const { return *costmap_; }
  const PlannerParams& params() const { return params_; }

  bool inBounds(const grid::Cell& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_;
  }
  CellIndex index(const grid::Cell& c) const {
    return static_cast<CellIndex>(c.y) * width_ + static_cast<CellIndex>(c.x);
  }
  grid::Cell cell(CellIndex i) const { return {i % width_, i / width_}; }

  /// Factor of entering the cell (>= 1), infinity when it cannot be entered.
  float factor(CellIndex i) const { return factor_[cells()[i]]; }
  bool enterable(CellIndex i) const { return factor(i) != kInfinity; }
  /// Cost of the move from (x, y) in direction d; infinity if there is no such edge (off the
  /// grid, target not enterable, a corner cut).
  float edgeCost(std::uint32_t x, std::uint32_t y, int d) const {
    const std::int64_t nx = static_cast<std::int64_t>(x) + kDirX[d];
    const std::int64_t ny = static_cast<std::int64_t>(y) + kDirY[d];
    if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) return kInfinity;
    const std::uint8_t* c = cells();
    const std::size_t row = static_cast<std::size_t>(ny) * width_;
    const float f = factor_[c[row + static_cast<std::size_t>(nx)]];
    if (d >= 4 &&
        (factor_[c[static_cast<std::size_t>(y) * width_ + static_cast<std::size_t>(nx)]] ==
             kInfinity ||
         factor_[c[row + x]] == kInfinity)) {
      return kInfinity;
    }
    return kStep[d] * f;
  }
  /// Octile distance in cells: a lower bound of every path cost (consistent).
  static float heuristic(std::uint32_t ax, std::uint32_t ay, std::uint32_t bx, std::uint32_t by) {
    const std::uint32_t dx = ax > bx ? ax - bx : bx - ax;
    const std::uint32_t dy = ay > by ? ay - by : by - ay;
    const std::uint32_t lo = dx < dy ? dx : dy;
    const std::uint32_t hi = dx < dy ? dy : dx;
    return static_cast<float>(hi - lo) + kSqrt2 * static_cast<float>(lo);
  }

 private:
  const std::uint8_t* cells() const { return costmap_->data().data(); }

  const costmap::Costmap* costmap_;
  PlannerParams params_;
  std::uint32_t width_;
  std::uint32_t height_;
  std::array<float, 256> factor_{};
};

}  // namespace amr::planning
