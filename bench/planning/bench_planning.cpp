// amr_bench_planning: D* Lite's incremental replans against A* from scratch (issue 14).
// Maps of 1000 x 1000 cells: random lethal cells (10 %, 20 %), rooms (10 x 10 rooms with
// doors, inflated walls), a maze (corridors 16 cells wide, inflated walls). Start near one
// corner, goal near the opposite one.
// - Initial plan: D* Lite's plan() (from scratch) and A*'s, the median of 5 runs each.
// Times are the thread's CPU time (the machine is shared).
// - 50 steps: the robot moves 3 cells along its current path, then a 5 x 5 lethal block is put
//   on the path 40 cells ahead of it and the block of the step before is taken away; D* Lite
//   gets updateCells(those 50 cells) + replan(robot),
//   A* plans from scratch. Median and p90 over the steps; the two costs are compared each step.
// Usage: amr_bench_planning [--seed N]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "amr/planning/astar.hpp"
#include "amr/planning/dstar_lite.hpp"

namespace {

namespace cm = amr::costmap;
namespace pl = amr::planning;
using amr::grid::Cell;

constexpr std::uint32_t kSize = 1000;
constexpr Cell kStart{5, 5};
constexpr Cell kGoal{994, 994};

cm::Costmap emptyMap() {
  cm::CostmapGeometry g;
  g.resolution_m = 0.05;
  g.width = kSize;
  g.height = kSize;
  return cm::Costmap(g, cm::kFreeSpace);
}

void clearAround(cm::Costmap& m, const Cell& c) {
  m.fill(cm::CellBox::of(c.x - 2, c.y - 2, c.x + 2, c.y + 2), cm::kFreeSpace);
}

// costmap_2d-like decay next to lethal cells (chessboard distance, up to 5 cells).
void inflate(cm::Costmap& m) {
  const cm::Costmap src = m;
  for (std::int64_t y = 0; y < kSize; ++y) {
    for (std::int64_t x = 0; x < kSize; ++x) {
      if (src.cost(x, y) == cm::kLethalObstacle) continue;
      int best = 0;
      for (std::int64_t dy = -5; dy <= 5; ++dy) {
        for (std::int64_t dx = -5; dx <= 5; ++dx) {
          if (!src.inBounds(x + dx, y + dy) || src.cost(x + dx, y + dy) != cm::kLethalObstacle) {
            continue;
          }
          const double d = std::max(std::abs(dx), std::abs(dy));
          best =
              std::max(best, d <= 1.0 ? 253 : static_cast<int>(252.0 * std::exp(-0.8 * (d - 1.0))));
        }
      }
      m.setCost(x, y, static_cast<std::uint8_t>(best));
    }
  }
}

cm::Costmap randomMap(std::mt19937& rng, double fraction) {
  cm::Costmap m = emptyMap();
  std::bernoulli_distribution lethal(fraction);
  for (auto& c : m.data())
    c = lethal(rng) ? cm::kLethalObstacle : cm::kFreeSpace;
  clearAround(m, kStart);
  clearAround(m, kGoal);
  return m;
}

cm::Costmap roomsMap(std::mt19937& rng) {
  cm::Costmap m = emptyMap();
  std::uniform_int_distribution<std::int64_t> door(10, 80);
  for (std::int64_t k = 1; k < 10; ++k) {
    const std::int64_t wall = k * 100;
    m.fill(cm::CellBox::of(wall, 0, wall + 1, kSize - 1), cm::kLethalObstacle);
    m.fill(cm::CellBox::of(0, wall, kSize - 1, wall + 1), cm::kLethalObstacle);
  }
  for (std::int64_t room = 0; room < 10; ++room) {
    for (std::int64_t k = 1; k < 10; ++k) {  // a 12-cell door in each wall segment
      const std::int64_t a = room * 100 + door(rng);
      m.fill(cm::CellBox::of(k * 100, a, k * 100 + 1, a + 11), cm::kFreeSpace);
      const std::int64_t b = room * 100 + door(rng);
      m.fill(cm::CellBox::of(b, k * 100, b + 11, k * 100 + 1), cm::kFreeSpace);
    }
  }
  inflate(m);
  return m;
}

cm::Costmap mazeMap(std::mt19937& rng) {
  // Recursive backtracker on 50 x 50 maze cells of 20 x 20 (walls 4 cells thick).
  constexpr int kN = 50;
  constexpr std::int64_t kPitch = 20;
  cm::Costmap m = emptyMap();
  m.fill(cm::kLethalObstacle);
  std::vector<bool> seen(kN * kN, false);
  std::vector<int> stack = {0};
  seen[0] = true;
  auto carve = [&](int c) {
    const std::int64_t x = (c % kN) * kPitch + 2;
    const std::int64_t y = (c / kN) * kPitch + 2;
    m.fill(cm::CellBox::of(x, y, x + kPitch - 5, y + kPitch - 5), cm::kFreeSpace);
  };
  carve(0);
  while (!stack.empty()) {
    const int c = stack.back();
    std::vector<int> next;
    const int cx = c % kN;
    const int cy = c / kN;
    if (cx > 0 && !seen[c - 1]) next.push_back(c - 1);
    if (cx + 1 < kN && !seen[c + 1]) next.push_back(c + 1);
    if (cy > 0 && !seen[c - kN]) next.push_back(c - kN);
    if (cy + 1 < kN && !seen[c + kN]) next.push_back(c + kN);
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const int n = next[rng() % next.size()];
    seen[n] = true;
    carve(n);
    // The passage between the two: the union of both cells' open squares.
    const std::int64_t x0 = std::min(c % kN, n % kN) * kPitch + 2;
    const std::int64_t y0 = std::min(c / kN, n / kN) * kPitch + 2;
    const std::int64_t x1 = std::max(c % kN, n % kN) * kPitch + kPitch - 3;
    const std::int64_t y1 = std::max(c / kN, n / kN) * kPitch + kPitch - 3;
    m.fill(cm::CellBox::of(x0, y0, x1, y1), cm::kFreeSpace);
    stack.push_back(n);
  }
  inflate(m);
  return m;
}

// CPU time of this thread: the machine is shared with builds, and wall time then mostly
// measures the scheduler.
double threadMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

struct Row {
  std::string map;
  double astar_initial_ms = 0.0;
  double dstar_initial_ms = 0.0;
  std::size_t astar_initial_exp = 0;
  std::size_t dstar_initial_exp = 0;
  std::vector<double> astar_ms;
  std::vector<double> dstar_ms;
  std::vector<double> dstar_exp;
  double max_cost_diff = 0.0;  // relative, D* Lite against A*
  double dstar_bytes = 0.0;
  double astar_bytes = 0.0;
  int failed = 0;
};

Row run(const std::string& name, cm::Costmap map) {
  Row row;
  row.map = name;
  const pl::PlannerParams params;
  pl::AStar astar(map, params);
  pl::DStarLite dstar(map, params);
  std::vector<double> a_times;
  std::vector<double> d_times;
  pl::PlanResult a;
  pl::PlanResult d;
  for (int rep = 0; rep < 5; ++rep) {
    double t0 = threadMs();
    a = astar.plan(kStart, kGoal);
    a_times.push_back(threadMs() - t0);
    t0 = threadMs();
    d = dstar.plan(kStart, kGoal);
    d_times.push_back(threadMs() - t0);
  }
  row.astar_initial_ms = percentile(a_times, 0.5);
  row.dstar_initial_ms = percentile(d_times, 0.5);
  row.astar_initial_exp = a.expansions;
  row.dstar_initial_exp = d.expansions;
  if (!a.ok() || !d.ok()) {
    std::fprintf(stderr, "%s: no initial path\n", name.c_str());
    row.failed = 1;
    return row;
  }
  row.max_cost_diff = std::abs(a.cost - d.cost) / a.cost;
  Cell robot = kStart;
  std::vector<Cell> path = d.cells;
  std::vector<Cell> previous_block;
  std::vector<std::uint8_t> previous_cost;
  for (int step = 0; step < 50; ++step) {
    if (path.size() < 50) break;
    robot = path[3];
    const Cell ahead = path[43];  // 40 cells ahead of the robot
    // The block of the step before moves on (freed), so blocks do not pile up into walls that
    // close corridors and doors; D* Lite then repairs both the freed and the new cells.
    std::vector<Cell> changed = previous_block;
    for (const Cell& c : previous_block)
      map.setCost(c.x, c.y, previous_cost[&c - previous_block.data()]);
    previous_block.clear();
    previous_cost.clear();
    for (std::int64_t dy = -2; dy <= 2; ++dy) {
      for (std::int64_t dx = -2; dx <= 2; ++dx) {
        const Cell c{ahead.x + dx, ahead.y + dy};
        if (!map.inBounds(c.x, c.y) || c == kGoal) continue;
        previous_block.push_back(c);
        previous_cost.push_back(map.cost(c.x, c.y));
        map.setCost(c.x, c.y, cm::kLethalObstacle);
        changed.push_back(c);
      }
    }
    double t0 = threadMs();
    dstar.updateCells(changed);
    d = dstar.replan(robot);
    row.dstar_ms.push_back(threadMs() - t0);
    row.dstar_exp.push_back(static_cast<double>(d.expansions));
    t0 = threadMs();
    a = astar.plan(robot, kGoal);
    row.astar_ms.push_back(threadMs() - t0);
    if (a.ok() != d.ok()) {
      ++row.failed;
      break;
    }
    if (!d.ok()) break;
    row.max_cost_diff = std::max(row.max_cost_diff, std::abs(a.cost - d.cost) / a.cost);
    path = d.cells;
  }
  row.dstar_bytes = dstar.bytesPerCell() + 1.0;  // + the costmap's byte
  row.astar_bytes = astar.bytesPerCell() + 1.0;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned seed = 14;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--seed") == 0) seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
  }
  std::mt19937 rng(seed);
  std::vector<Row> rows;
  rows.push_back(run("random 10 %", randomMap(rng, 0.10)));
  rows.push_back(run("random 20 %", randomMap(rng, 0.20)));
  rows.push_back(run("rooms", roomsMap(rng)));
  rows.push_back(run("maze", mazeMap(rng)));
  std::printf(
      "| map | A* initial ms (exp.) | D* Lite initial ms (exp.) | ratio | A* replan ms median / "
      "p90 "
      "| D* Lite replan ms median / p90 (exp. median) | speed-up median | steps | max cost diff "
      "| B/cell D* / A* |\n|---|---|---|---|---|---|---|---|---|---|\n");
  int failed = 0;
  for (const Row& r : rows) {
    const double a_med = percentile(r.astar_ms, 0.5);
    const double d_med = percentile(r.dstar_ms, 0.5);
    std::printf(
        "| %s | %.1f (%zu) | %.1f (%zu) | %.2f | %.2f / %.2f | %.3f / %.3f (%.0f) | %.0fx | %zu "
        "| %.1e | %.1f / %.1f |\n",
        r.map.c_str(), r.astar_initial_ms, r.astar_initial_exp, r.dstar_initial_ms,
        r.dstar_initial_exp, r.dstar_initial_ms / r.astar_initial_ms, a_med,
        percentile(r.astar_ms, 0.9), d_med, percentile(r.dstar_ms, 0.9),
        percentile(r.dstar_exp, 0.5), d_med > 0.0 ? a_med / d_med : 0.0, r.dstar_ms.size(),
        r.max_cost_diff, r.dstar_bytes, r.astar_bytes);
    failed += r.failed;
  }
  if (failed > 0) std::printf("D* Lite and A* disagreed on a path's existence %d times\n", failed);
  return failed > 0 ? 1 : 0;
}
