// amr_bench_grid: cells per second of the grid traversal for random 10 m rays on a 0.05 m grid
// (40 m x 40 m, 800 x 800 cells), visiting every cell (clearing) and stopping at the first
// occupied cell of a 2 % random map (a beam model / the simulated lidar).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "amr/grid/raycast.hpp"

namespace {

using amr::grid::CellVisit;
using amr::grid::Visit;

struct Rays {
  amr::grid::GridGeometry grid;
  std::vector<Eigen::Vector2d> origins;
  std::vector<Eigen::Vector2d> directions;
  std::vector<std::uint8_t> occupied;
};

Rays makeRays() {
  Rays r;
  r.grid.resolution_m = 0.05;
  r.grid.size = {800, 800};
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> pos(10.0, 30.0);
  std::uniform_real_distribution<double> angle(-3.141592653589793, 3.141592653589793);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 4096; ++i) {
    r.origins.emplace_back(pos(rng), pos(rng));
    const double a = angle(rng);
    r.directions.emplace_back(std::cos(a), std::sin(a));
  }
  r.occupied.resize(800 * 800);
  for (auto& c : r.occupied)
    c = u(rng) < 0.02 ? 1 : 0;
  return r;
}

void BM_TraverseAllCells10m(benchmark::State& state) {
  const Rays r = makeRays();
  std::size_t cells = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto k = i++ % r.origins.size();
    const auto t = amr::grid::traverseRay(r.grid, r.origins[k], r.directions[k], 10.0,
                                          [](const CellVisit& v) { benchmark::DoNotOptimize(v); });
    cells += t.cells;
  }
  state.counters["cells/s"] =
      benchmark::Counter(static_cast<double>(cells), benchmark::Counter::kIsRate);
  state.counters["cells/ray"] = static_cast<double>(cells) / static_cast<double>(i);
}
BENCHMARK(BM_TraverseAllCells10m);

void BM_FirstOccupied10m(benchmark::State& state) {
  const Rays r = makeRays();
  const std::int64_t width = r.grid.size.width;
  std::size_t cells = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto k = i++ % r.origins.size();
    const auto t = amr::grid::traverseRay(
        r.grid, r.origins[k], r.directions[k], 10.0, [&](const CellVisit& v) {
          return r.occupied[static_cast<std::size_t>(v.cell.y * width + v.cell.x)] != 0
                     ? Visit::kStop
                     : Visit::kContinue;
        });
    cells += t.cells;
  }
  state.counters["cells/s"] =
      benchmark::Counter(static_cast<double>(cells), benchmark::Counter::kIsRate);
  state.counters["cells/ray"] = static_cast<double>(cells) / static_cast<double>(i);
}
BENCHMARK(BM_FirstOccupied10m);

}  // namespace
