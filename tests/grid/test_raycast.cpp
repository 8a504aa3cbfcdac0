// The shared grid ray caster: visited cells, their entry/exit distances, the tie and edge rules
// written in raycast.hpp, clipping, early stop, and random rays against dense sampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <ostream>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "amr/grid/raycast.hpp"

namespace amr::grid {
// Readable failures.
void PrintTo(const Cell& c, std::ostream* os) {
  *os << "(" << c.x << ", " << c.y << ")";
}
}  // namespace amr::grid

namespace {

using amr::grid::Cell;
using amr::grid::CellVisit;
using amr::grid::GridGeometry;
using amr::grid::GridSize;
using amr::grid::Visit;
using Eigen::Vector2d;

constexpr double kInf = std::numeric_limits<double>::infinity();
const GridSize kSize{10, 8};

std::vector<CellVisit> cellsOf(const GridSize& size, const Vector2d& a, const Vector2d& b) {
  std::vector<CellVisit> out;
  amr::grid::traverseCells(size, a, b, [&](const CellVisit& v) { out.push_back(v); });
  return out;
}

std::vector<Cell> indices(const std::vector<CellVisit>& visits) {
  std::vector<Cell> out;
  out.reserve(visits.size());
  for (const auto& v : visits)
    out.push_back(v.cell);
  return out;
}

TEST(GridRaycast, AxisAlignedVisitsEachCellWithExactDistances) {
  const auto v = cellsOf(kSize, {0.5, 2.5}, {4.5, 2.5});
  ASSERT_EQ(indices(v), (std::vector<Cell>{{0, 2}, {1, 2}, {2, 2}, {3, 2}, {4, 2}}));
  EXPECT_EQ(v[0].t_enter, 0.0);
  EXPECT_EQ(v[0].t_exit, 0.5);
  EXPECT_EQ(v[1].t_enter, 0.5);
  EXPECT_EQ(v[1].t_exit, 1.5);
  EXPECT_EQ(v[4].t_enter, 3.5);
  EXPECT_EQ(v[4].t_exit, 4.0);  // the end, not the cell's far edge

  const auto up = cellsOf(kSize, {3.25, 0.25}, {3.25, 2.75});
  EXPECT_EQ(indices(up), (std::vector<Cell>{{3, 0}, {3, 1}, {3, 2}}));
}

TEST(GridRaycast, NegativeDirections) {
  const auto left = cellsOf(kSize, {4.5, 1.5}, {1.25, 1.5});
  EXPECT_EQ(indices(left), (std::vector<Cell>{{4, 1}, {3, 1}, {2, 1}, {1, 1}}));
  EXPECT_EQ(left[1].t_enter, 0.5);
  EXPECT_EQ(left[3].t_exit, 3.25);

  const auto down_left = cellsOf(kSize, {2.5, 3.75}, {0.5, 2.25});
  // Slope 3/4: x edges at x = 2 and 1, the y edge y = 3 at x = 1.5 in between.
  EXPECT_EQ(indices(down_left), (std::vector<Cell>{{2, 3}, {1, 3}, {1, 2}, {0, 2}}));
  for (std::size_t i = 1; i < down_left.size(); ++i) {
    EXPECT_EQ(down_left[i].t_enter, down_left[i - 1].t_exit) << i;  // contiguous
  }
}

TEST(GridRaycast, DiagonalThroughCornersStepsDiagonally) {
  // Through the corners (1, 1), (2, 2), (3, 3): the side cells touch the ray at one point only.
  const auto v = cellsOf(kSize, {0.5, 0.5}, {3.5, 3.5});
  EXPECT_EQ(indices(v), (std::vector<Cell>{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
  const double diag = std::sqrt(2.0);
  EXPECT_NEAR(v[1].t_enter, 0.5 * diag, 1e-15);
  EXPECT_NEAR(v[1].t_exit, 1.5 * diag, 1e-15);

  // Anti-diagonal, negative x.
  const auto w = cellsOf(kSize, {3.5, 0.5}, {0.5, 3.5});
  EXPECT_EQ(indices(w), (std::vector<Cell>{{3, 0}, {2, 1}, {1, 2}, {0, 3}}));

  // So a ray through the corner between two diagonal occupied cells passes (no hit).
  const auto occupied = [](const Cell& c) { return c == Cell{1, 0} || c == Cell{0, 1}; };
  bool hit = false;
  amr::grid::traverseCells(kSize, {0.5, 0.5}, {1.5, 1.5},
                           [&](const CellVisit& c) { hit = hit || occupied(c.cell); });
  EXPECT_FALSE(hit);
}

TEST(GridRaycast, AlongAGridLineVisitsThePlusSide) {
  EXPECT_EQ(indices(cellsOf(kSize, {0.5, 2.0}, {2.5, 2.0})),
            (std::vector<Cell>{{0, 2}, {1, 2}, {2, 2}}));
  EXPECT_EQ(indices(cellsOf(kSize, {3.0, 2.5}, {3.0, 0.5})),
            (std::vector<Cell>{{3, 2}, {3, 1}, {3, 0}}));
  // Along the grid's own edges: y = 0 is row 0, y = height is outside (half-open cells).
  EXPECT_EQ(cellsOf(kSize, {0.5, 0.0}, {1.5, 0.0}).size(), 2U);
  EXPECT_TRUE(cellsOf(kSize, {0.5, 8.0}, {1.5, 8.0}).empty());
  EXPECT_TRUE(cellsOf(kSize, {10.0, 0.5}, {10.0, 3.5}).empty());
}

TEST(GridRaycast, EndExactlyOnABoundaryDoesNotEnterTheNextCell) {
  const auto right = cellsOf(kSize, {0.5, 0.5}, {3.0, 0.5});
  EXPECT_EQ(indices(right), (std::vector<Cell>{{0, 0}, {1, 0}, {2, 0}}));
  EXPECT_EQ(right.back().t_exit, 2.5);
  const auto left = cellsOf(kSize, {3.5, 0.5}, {1.0, 0.5});
  EXPECT_EQ(indices(left), (std::vector<Cell>{{3, 0}, {2, 0}, {1, 0}}));
  EXPECT_EQ(left.back().t_exit, 2.5);
  // A non-representable-looking slope still ends exactly: boundary t from the start point.
  const auto slanted = cellsOf(GridSize{100, 100}, {0.1, 0.3}, {7.0, 5.3});
  EXPECT_EQ(slanted.back().cell, (Cell{6, 5}));
  EXPECT_EQ(slanted.back().t_exit, (Vector2d(7.0, 5.3) - Vector2d(0.1, 0.3)).norm());
}

TEST(GridRaycast, StartOnAnEdgeMovingAwayDoesNotVisitTheCellBehind) {
  EXPECT_EQ(indices(cellsOf(kSize, {2.0, 0.5}, {0.5, 0.5})), (std::vector<Cell>{{1, 0}, {0, 0}}));
  EXPECT_EQ(indices(cellsOf(kSize, {2.0, 0.5}, {3.5, 0.5})), (std::vector<Cell>{{2, 0}, {3, 0}}));
}

TEST(GridRaycast, StartOutsideIsClippedToTheGrid) {
  const auto v = cellsOf(kSize, {-2.0, 1.5}, {1.5, 1.5});
  ASSERT_EQ(indices(v), (std::vector<Cell>{{0, 1}, {1, 1}}));
  EXPECT_EQ(v[0].t_enter, 2.0);  // distance from the start, outside the grid
  // Entering through the far edges, moving towards -x / -y.
  const auto from_right = cellsOf(kSize, {12.5, 3.5}, {8.5, 3.5});
  EXPECT_EQ(indices(from_right), (std::vector<Cell>{{9, 3}, {8, 3}}));
  EXPECT_EQ(from_right[0].t_enter, 2.5);
  const auto from_top = cellsOf(kSize, {0.5, 9.0}, {0.5, 6.5});
  EXPECT_EQ(indices(from_top), (std::vector<Cell>{{0, 7}, {0, 6}}));
  // Crossing the whole grid, both ends outside.
  EXPECT_EQ(cellsOf(kSize, {-1.0, 4.5}, {11.0, 4.5}).size(), 10U);
  // Passing by, and touching only a corner.
  EXPECT_TRUE(cellsOf(kSize, {-1.0, -1.0}, {-1.0, 5.0}).empty());
  EXPECT_TRUE(cellsOf(kSize, {-1.0, 1.0}, {1.0, -1.0}).empty());
  // Ending before the grid.
  EXPECT_TRUE(cellsOf(kSize, {-3.0, 1.5}, {-0.5, 1.5}).empty());
}

TEST(GridRaycast, ZeroLengthAndInvalidInputs) {
  const auto point = cellsOf(kSize, {2.5, 3.5}, {2.5, 3.5});
  ASSERT_EQ(point.size(), 1U);
  EXPECT_EQ(point[0].cell, (Cell{2, 3}));
  EXPECT_EQ(point[0].t_enter, 0.0);
  EXPECT_EQ(point[0].t_exit, 0.0);
  EXPECT_TRUE(cellsOf(kSize, {-0.5, 3.5}, {-0.5, 3.5}).empty());
  std::size_t n = 0;
  amr::grid::traverseRayCells(kSize, {2.5, 3.5}, {1.0, 0.0}, 0.0, [&](const CellVisit&) { ++n; });
  EXPECT_EQ(n, 1U);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(cellsOf(kSize, {nan, 1.0}, {2.0, 1.0}).empty());
  EXPECT_TRUE(cellsOf(kSize, {1.0, 1.0}, {kInf, 1.0}).empty());
  EXPECT_TRUE(cellsOf(GridSize{0, 5}, {0.5, 0.5}, {0.5, 2.5}).empty());
  amr::grid::traverseRayCells(kSize, {2.5, 3.5}, {1.0, 0.0}, -1.0, [&](const CellVisit&) { ++n; });
  amr::grid::traverseRayCells(kSize, {2.5, 3.5}, {1.0, 0.0}, nan, [&](const CellVisit&) { ++n; });
  EXPECT_EQ(n, 1U);
}

TEST(GridRaycast, RayToTheEdgeOfTheGridAndEarlyStop) {
  std::vector<CellVisit> all;
  const auto r = amr::grid::traverseRayCells(kSize, {0.5, 0.5}, {2.0, 0.0}, kInf,
                                             [&](const CellVisit& v) { all.push_back(v); });
  EXPECT_EQ(r.cells, 10U);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(all.back().t_exit, 4.75);  // in multiples of the direction (2 cells)

  std::vector<Cell> seen;
  const auto s =
      amr::grid::traverseRayCells(kSize, {0.5, 0.5}, {1.0, 0.0}, kInf, [&](const CellVisit& v) {
        seen.push_back(v.cell);
        return v.cell.x == 2 ? Visit::kStop : Visit::kContinue;
      });
  EXPECT_TRUE(s.stopped);
  EXPECT_EQ(s.cells, 3U);
  EXPECT_EQ(seen.back(), (Cell{2, 0}));
}

TEST(GridRaycast, WorldFrameHitDistanceOnARotatedGrid) {
  GridGeometry g;
  g.resolution_m = 0.05;
  g.origin_x_m = 1.0;
  g.origin_y_m = -2.0;
  g.origin_yaw_rad = 0.3;
  g.size = {200, 100};
  ASSERT_TRUE(g.validate().empty());
  // Wall: column 120 of the grid. A ray along the grid's x axis from the centre of (20, 40).
  const auto wall = [](const Cell& c) { return c.x == 120; };
  const Vector2d start = g.cellCentre({20, 40});
  const Vector2d along(std::cos(0.3), std::sin(0.3));
  const auto hit = amr::grid::firstHitRay(g, start, along, 20.0, wall);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->cell, (Cell{120, 40}));
  EXPECT_NEAR(hit->t_enter, 99.5 * 0.05, 1e-9);
  // The segment form: metres from the start; beyond range -> no hit.
  const auto seg = amr::grid::firstHit(g, start, start + 10.0 * along, wall);
  ASSERT_TRUE(seg.has_value());
  EXPECT_NEAR(seg->t_enter, 99.5 * 0.05, 1e-9);
  EXPECT_FALSE(amr::grid::firstHit(g, start, start + 4.0 * along, wall).has_value());
  // Conversions round-trip.
  const Vector2d c = g.worldToCells(g.cellCentre({7, 9}));
  EXPECT_NEAR(c.x(), 7.5, 1e-9);
  EXPECT_NEAR(c.y(), 9.5, 1e-9);
}

TEST(GridGeometry, ValidateNamesTheProblem) {
  GridGeometry g;
  g.resolution_m = 0.0;
  g.origin_yaw_rad = std::numeric_limits<double>::quiet_NaN();
  g.size = {-1, 3};
  EXPECT_EQ(g.validate().size(), 3U);
}

// Length of the segment a + s (b - a), s in [0, 1], inside the closed box of `cell`.
double lengthInCell(const Vector2d& a, const Vector2d& b, const Cell& cell) {
  double s0 = 0.0;
  double s1 = 1.0;
  const Vector2d d = b - a;
  for (int k = 0; k < 2; ++k) {
    const double lo = static_cast<double>(k == 0 ? cell.x : cell.y);
    if (d[k] == 0.0) {
      if (a[k] < lo || a[k] > lo + 1.0) return -1.0;
      continue;
    }
    double p = (lo - a[k]) / d[k];
    double q = (lo + 1.0 - a[k]) / d[k];
    if (p > q) std::swap(p, q);
    s0 = std::max(s0, p);
    s1 = std::min(s1, q);
  }
  return (s1 - s0) * d.norm();
}

TEST(GridRaycast, RandomRaysMatchDenseSampling) {
  const GridSize size{40, 30};
  std::mt19937_64 rng(20240917);
  std::uniform_real_distribution<double> ux(-5.0, 45.0);
  std::uniform_real_distribution<double> uy(-5.0, 35.0);
  constexpr int kRays = 1500;
  constexpr int kSamples = 20000;
  std::size_t total_cells = 0;
  for (int r = 0; r < kRays; ++r) {
    const Vector2d a(ux(rng), uy(rng));
    const Vector2d b = r % 3 == 0 ? Vector2d(a.x() + 0.3 * (ux(rng) - 20.0), a.y())  // along x
                                  : Vector2d(ux(rng), uy(rng));
    const auto visits = cellsOf(size, a, b);
    total_cells += visits.size();
    const double length = (b - a).norm();
    std::set<std::pair<std::int64_t, std::int64_t>> visited;
    for (std::size_t i = 0; i < visits.size(); ++i) {
      const CellVisit& v = visits[i];
      ASSERT_TRUE(size.contains(v.cell)) << "ray " << r;
      ASSERT_TRUE(visited.insert({v.cell.x, v.cell.y}).second) << "ray " << r << " twice";
      ASSERT_LE(v.t_enter, v.t_exit) << "ray " << r;
      ASSERT_GE(v.t_enter, -1e-12);
      ASSERT_LE(v.t_exit, length + 1e-9);
      if (i > 0) {
        ASSERT_NEAR(v.t_enter, visits[i - 1].t_exit, 1e-9) << "ray " << r;
        ASSERT_LE(
            std::abs(v.cell.x - visits[i - 1].cell.x) + std::abs(v.cell.y - visits[i - 1].cell.y),
            2);
      }
      // Every visited cell really holds the part [t_enter, t_exit] of the segment.
      ASSERT_NEAR(lengthInCell(a, b, v.cell), v.t_exit - v.t_enter, 1e-9) << "ray " << r;
    }
    std::set<std::pair<std::int64_t, std::int64_t>> sampled;
    for (int k = 0; k < kSamples; ++k) {
      const Vector2d p = a + (b - a) * ((k + 0.5) / kSamples);
      const Cell c{static_cast<std::int64_t>(std::floor(p.x())),
                   static_cast<std::int64_t>(std::floor(p.y()))};
      if (size.contains(c)) sampled.insert({c.x, c.y});
    }
    // Sampled cells are all visited; visited cells are all sampled unless the segment holds
    // less than two sample spacings of them (a corner clipped by the ray).
    for (const auto& c : sampled) {
      ASSERT_TRUE(visited.count(c)) << "ray " << r << " misses " << c.first << "," << c.second;
    }
    for (const auto& v : visits) {
      if (v.t_exit - v.t_enter > 2.0 * length / kSamples) {
        ASSERT_TRUE(sampled.count({v.cell.x, v.cell.y})) << "ray " << r << " extra cell";
      }
    }
  }
  EXPECT_GT(total_cells, 10000U);  // the rays do cross the grid
}

}  // namespace
