#pragma once

// Shared by the planning tests: random grids and an independent brute-force Dijkstra with the
// cost model written out again in double (docs/planning.md, Cost model).

#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <random>
#include <utility>
#include <vector>

#include "amr/costmap/costmap.hpp"
#include "amr/planning/grid_graph.hpp"

namespace amr::planning::test {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline bool enterableCost(std::uint8_t cost, const PlannerParams& p) {
  if (cost == costmap::kNoInformation) return p.allow_unknown;
  return cost < costmap::kInscribedInflatedObstacle;
}

inline double factorOf(std::uint8_t cost, const PlannerParams& p) {
  if (cost == costmap::kNoInformation) return 1.0;
  return 1.0 + p.cost_weight * cost / 252.0;
}

/// Cost of one move, kInf if it is not allowed (off the grid, blocked target, corner cut).
inline double stepCost(const costmap::Costmap& m, const PlannerParams& p, std::int64_t x,
                       std::int64_t y, int dx, int dy) {
  const std::int64_t nx = x + dx;
  const std::int64_t ny = y + dy;
  if (!m.inBounds(nx, ny) || !enterableCost(m.cost(nx, ny), p)) return kInf;
  if (dx != 0 && dy != 0 &&
      (!enterableCost(m.cost(x + dx, y), p) || !enterableCost(m.cost(x, y + dy), p))) {
    return kInf;
  }
  return (dx != 0 && dy != 0 ? std::sqrt(2.0) : 1.0) * factorOf(m.cost(nx, ny), p);
}

/// Brute-force Dijkstra (lazy deletion, double) from start to goal; kInf when unreachable.
inline double dijkstra(const costmap::Costmap& m, const PlannerParams& p, grid::Cell s,
                       grid::Cell t) {
  const std::size_t n = static_cast<std::size_t>(m.width()) * m.height();
  std::vector<double> dist(n, kInf);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[m.index(s.x, s.y)] = 0.0;
  q.emplace(0.0, m.index(s.x, s.y));
  while (!q.empty()) {
    const auto [d, u] = q.top();
    q.pop();
    if (d > dist[u]) continue;
    const auto x = static_cast<std::int64_t>(u % m.width());
    const auto y = static_cast<std::int64_t>(u / m.width());
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const double c = stepCost(m, p, x, y, dx, dy);
        if (c == kInf) continue;
        const std::size_t v = m.index(x + dx, y + dy);
        if (d + c < dist[v]) {
          dist[v] = d + c;
          q.emplace(dist[v], v);
        }
      }
    }
  }
  return dist[m.index(t.x, t.y)];
}

/// A width x height grid: lethal cells with probability `obstacles`, some inflated costs,
/// a few inscribed and unknown cells.
inline costmap::Costmap randomGrid(std::mt19937& rng, std::uint32_t width, std::uint32_t height,
                                   double obstacles) {
  costmap::CostmapGeometry geometry;
  geometry.resolution_m = 0.05;
  geometry.origin_x_m = -1.0;
  geometry.origin_y_m = 2.0;
  geometry.width = width;
  geometry.height = height;
  costmap::Costmap m(geometry, costmap::kFreeSpace);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> inflated(1, 252);
  const double inflation = u(rng) * 0.4;
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const double r = u(rng);
      if (r < obstacles) {
        m.setCost(x, y, costmap::kLethalObstacle);
      } else if (r < obstacles + 0.03) {
        m.setCost(x, y, costmap::kInscribedInflatedObstacle);
      } else if (r < obstacles + 0.06) {
        m.setCost(x, y, costmap::kNoInformation);
      } else if (u(rng) < inflation) {
        m.setCost(x, y, static_cast<std::uint8_t>(inflated(rng)));
      }
    }
  }
  return m;
}

}  // namespace amr::planning::test
