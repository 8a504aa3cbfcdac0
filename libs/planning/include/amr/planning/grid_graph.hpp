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

// The graph keeps the factor of every cell in a padded array (a border of blocked cells, so
// neighbours need no bounds checks). Vertices are padded indices; refresh() re-reads the whole
// costmap, refreshCell() one cell.
class GridGraph {
 public:
  GridGraph(const costmap::Costmap& costmap, const PlannerParams& params);

  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  std::size_t size() const { return static_cast<std::size_t>(width_) * height_; }
  const costmap::Costmap& costmap() const { return *costmap_; }
  const PlannerParams& params() const { return params_; }
  /// Bytes of the padded factor array.
  std::size_t memoryBytes() const { return factors_.capacity() * sizeof(float); }
  /// Vertices are in [0, vertexCount()) (padded indices; the border is never entered).
  std::size_t vertexCount() const { return factors_.size(); }

  void refresh();
  void refreshCell(const grid::Cell& c) {
    factors_[vertex(c)] = factorOfCost(costmap_->cost(c.x, c.y));
  }

  bool inBounds(const grid::Cell& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_;
  }
  /// Padded index of an in-bounds cell.
  CellIndex vertex(const grid::Cell& c) const {
    return static_cast<CellIndex>(c.y + 1) * stride_ + static_cast<CellIndex>(c.x + 1);
  }
  grid::Cell cell(CellIndex v) const {
    return {static_cast<std::int64_t>(v % stride_) - 1, static_cast<std::int64_t>(v / stride_) - 1};
  }
  /// Padded coordinates (cell + 1) of a vertex, for the heuristic.
  std::uint32_t px(CellIndex v) const { return v % stride_; }
  std::uint32_t py(CellIndex v) const { return v / stride_; }
  std::int64_t offset(int d) const { return offsets_[d]; }
  /// Row pitch of the padded arrays (width + 2).
  std::int64_t stride() const { return stride_; }
  /// The padded factor array (vertexCount() entries), for searches that unroll the neighbours.
  const float* factorData() const { return factors_.data(); }
  CellIndex neighbour(CellIndex v, int d) const {
    return static_cast<CellIndex>(static_cast<std::int64_t>(v) + offsets_[d]);
  }

  /// The factor of entering a cell of this cost (>= 1), infinity when it cannot be entered.
  float factorOfCost(std::uint8_t cost) const { return lut_[cost]; }
  bool enterableCost(std::uint8_t cost) const { return lut_[cost] != kInfinity; }
  float factor(CellIndex v) const { return factors_[v]; }
  bool enterable(CellIndex v) const { return factors_[v] != kInfinity; }
  /// Whether both cells beside the diagonal move from v in direction d (>= 4) can be entered
  /// (the same two cells for the move back).
  bool diagonalOpen(CellIndex v, int d) const {
    const float* f = factors_.data();
    return f[static_cast<std::int64_t>(v) + kDirX[d]] != kInfinity &&
           f[static_cast<std::int64_t>(v) + kDirY[d] * static_cast<std::int64_t>(stride_)] !=
               kInfinity;
  }
  /// Cost of the move from v in direction d; infinity if there is no such edge (target not
  /// enterable or off the grid, a corner cut).
  float edgeCost(CellIndex v, int d) const {
    const float* f = factors_.data();
    const float target = f[neighbour(v, d)];
    if (d >= 4 &&
        (f[static_cast<std::int64_t>(v) + kDirX[d]] == kInfinity ||
         f[static_cast<std::int64_t>(v) + kDirY[d] * static_cast<std::int64_t>(stride_)] ==
             kInfinity)) {
      return kInfinity;
    }
    return kStep[d] * target;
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
  const costmap::Costmap* costmap_;
  PlannerParams params_;
  std::uint32_t width_;
  std::uint32_t height_;
  std::uint32_t stride_;
  std::array<float, 256> lut_{};
  std::array<std::int64_t, 8> offsets_{};
  std::vector<float> factors_;
};

}  // namespace amr::planning
