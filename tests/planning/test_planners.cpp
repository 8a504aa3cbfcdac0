// One typed suite on both planners (D* Lite and A*): path costs equal a brute-force Dijkstra on
// 1000 random grids, paths are 8-connected moves that never cut a corner, statuses for
// unreachable and invalid starts and goals. Then D* Lite alone: after random cell changes with
// the start moving along the path, its repaired path costs what a fresh A* finds. Last, the
// radix heap of the first searches against a sorted reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "amr/planning/astar.hpp"
#include "amr/planning/dstar_lite.hpp"
#include "amr/planning/planner.hpp"
#include "amr/planning/radix_heap.hpp"
#include "planning_test_util.hpp"

namespace cm = amr::costmap;
namespace pl = amr::planning;
using amr::grid::Cell;
using pl::PlanStatus;
using pl::test::kInf;

namespace {

cm::Costmap openGrid(std::uint32_t w, std::uint32_t h) {
  cm::CostmapGeometry g;
  g.width = w;
  g.height = h;
  return cm::Costmap(g, cm::kFreeSpace);
}

double tolerance(double cost) {
  return 1e-4 * std::max(1.0, cost);
}

// The result is a path of allowed moves from start to goal whose cost (recomputed in double)
// is the reported cost.
void expectValidPath(const cm::Costmap& m, const pl::PlannerParams& p, const pl::PlanResult& r,
                     Cell start, Cell goal) {
  ASSERT_TRUE(r.ok());
  ASSERT_FALSE(r.cells.empty());
  EXPECT_EQ(r.cells.front(), start);
  EXPECT_EQ(r.cells.back(), goal);
  double cost = 0.0;
  for (std::size_t i = 1; i < r.cells.size(); ++i) {
    const auto dx = static_cast<int>(r.cells[i].x - r.cells[i - 1].x);
    const auto dy = static_cast<int>(r.cells[i].y - r.cells[i - 1].y);
    ASSERT_TRUE(std::abs(dx) <= 1 && std::abs(dy) <= 1 && (dx != 0 || dy != 0));
    // stepCost is kInf for a blocked target and for a corner cut.
    const double c = pl::test::stepCost(m, p, r.cells[i - 1].x, r.cells[i - 1].y, dx, dy);
    ASSERT_NE(c, kInf) << "step " << i << " enters a blocked cell or cuts a corner";
    cost += c;
  }
  EXPECT_NEAR(cost, r.cost, tolerance(cost));
}

template <typename P>
class PlannerSuite : public ::testing::Test {
 protected:
  static std::unique_ptr<pl::Planner> make(const cm::Costmap& m, const pl::PlannerParams& p) {
    return std::make_unique<P>(m, p);
  }
};

using Planners = ::testing::Types<pl::DStarLite, pl::AStar>;
TYPED_TEST_SUITE(PlannerSuite, Planners);

TYPED_TEST(PlannerSuite, CostsEqualBruteForceDijkstraOnRandomGrids) {
  std::mt19937 rng(14);
  std::uniform_int_distribution<std::uint32_t> size(2, 24);
  std::uniform_real_distribution<double> fraction(0.0, 0.4);
  const std::vector<double> weights = {0.0, 1.0, 3.0, 10.0};
  int ok = 0;
  int no_path = 0;
  int invalid = 0;
  for (int grid = 0; grid < 1000; ++grid) {
    const cm::Costmap m = pl::test::randomGrid(rng, size(rng), size(rng), fraction(rng));
    pl::PlannerParams p;
    p.cost_weight = weights[static_cast<std::size_t>(grid) % weights.size()];
    p.allow_unknown = grid % 3 == 0;
    auto planner = TestFixture::make(m, p);
    std::uniform_int_distribution<std::int64_t> cx(0, m.width() - 1);
    std::uniform_int_distribution<std::int64_t> cy(0, m.height() - 1);
    const Cell goal{cx(rng), cy(rng)};
    // Two starts: a plan, then a replan from elsewhere to the same goal (D* Lite reuses).
    for (int query = 0; query < 2; ++query) {
      const Cell start{cx(rng), cy(rng)};
      const pl::PlanResult r = query == 0 ? planner->plan(start, goal) : planner->replan(start);
      SCOPED_TRACE(::testing::Message() << "grid " << grid << " query " << query);
      if (!pl::test::enterableCost(m.cost(goal.x, goal.y), p)) {
        EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
        ++invalid;
        break;
      }
      if (m.cost(start.x, start.y) == cm::kLethalObstacle) {
        EXPECT_EQ(r.status, PlanStatus::kInvalidStart);
        ++invalid;
        continue;
      }
      const double expected = pl::test::dijkstra(m, p, start, goal);
      if (expected == kInf) {
        EXPECT_EQ(r.status, PlanStatus::kNoPath);
        EXPECT_TRUE(r.cells.empty());
        ++no_path;
        continue;
      }
      ASSERT_EQ(r.status, PlanStatus::kOk);
      EXPECT_NEAR(r.cost, expected, tolerance(expected));
      expectValidPath(m, p, r, start, goal);
      ++ok;
    }
  }
  // The grids cover each outcome often.
  EXPECT_GT(ok, 800);
  EXPECT_GT(no_path, 50);
  EXPECT_GT(invalid, 100);
}

TYPED_TEST(PlannerSuite, NeverCutsACorner) {
  // . #      the diagonal (0,0) -> (1,1) passes the corner of two lethal cells: no path.
  // # .
  cm::Costmap m = openGrid(2, 2);
  m.setCost(1, 0, cm::kLethalObstacle);
  m.setCost(0, 1, cm::kLethalObstacle);
  auto planner = TestFixture::make(m, {});
  EXPECT_EQ(planner->plan({0, 0}, {1, 1}).status, PlanStatus::kNoPath);
  // One corner cell blocked (inscribed counts as blocked): around it, 2 straight steps.
  cm::Costmap m2 = openGrid(2, 2);
  m2.setCost(1, 0, cm::kInscribedInflatedObstacle);
  auto planner2 = TestFixture::make(m2, {});
  const pl::PlanResult r = planner2->plan({0, 0}, {1, 1});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.cells, (std::vector<Cell>{{0, 0}, {0, 1}, {1, 1}}));
  EXPECT_DOUBLE_EQ(r.cost, 2.0);
}

TYPED_TEST(PlannerSuite, PathCostIsTheOctileDistanceWithoutInflation) {
  cm::Costmap m = openGrid(60, 40);
  pl::PlannerParams p;
  p.cost_weight = 10.0;
  auto planner = TestFixture::make(m, p);
  const pl::PlanResult r = planner->plan({2, 3}, {50, 20});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cost, 31.0 + 17.0 * std::sqrt(2.0), 1e-4);
  EXPECT_EQ(r.cells.size(), 49U);  // max(dx, dy) + 1 cells
  // Uniform inflation cost c scales it by 1 + w c / 252.
  m.fill(126);
  std::vector<Cell> all;
  for (std::int64_t y = 0; y < 40; ++y) {
    for (std::int64_t x = 0; x < 60; ++x)
      all.push_back({x, y});
  }
  planner->updateCells(all);
  const pl::PlanResult scaled = planner->replan({2, 3});
  ASSERT_TRUE(scaled.ok());
  EXPECT_NEAR(scaled.cost, (31.0 + 17.0 * std::sqrt(2.0)) * 6.0, 1e-3);
}

TYPED_TEST(PlannerSuite, UnreachableGoalIsNoPath) {
  cm::Costmap m = openGrid(12, 12);
  m.fill(cm::CellBox::of(6, 6, 10, 10), cm::kLethalObstacle);
  m.setCost(8, 8, cm::kFreeSpace);  // the goal, walled in
  auto planner = TestFixture::make(m, {});
  const pl::PlanResult r = planner->plan({1, 1}, {8, 8});
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  EXPECT_TRUE(r.cells.empty());
  EXPECT_GT(r.expansions, 0U);
}

TYPED_TEST(PlannerSuite, InvalidStartsAndGoals) {
  cm::Costmap m = openGrid(10, 8);
  m.setCost(3, 3, cm::kLethalObstacle);
  m.setCost(4, 3, cm::kInscribedInflatedObstacle);
  m.setCost(5, 3, cm::kNoInformation);
  auto planner = TestFixture::make(m, {});
  EXPECT_EQ(planner->replan({0, 0}).status, PlanStatus::kNoGoal);
  for (const Cell start : {Cell{-1, 0}, Cell{10, 0}, Cell{0, 8}, Cell{3, 3}}) {
    EXPECT_EQ(planner->plan(start, {9, 7}).status, PlanStatus::kInvalidStart);
  }
  for (const Cell goal :
       {Cell{-1, 0}, Cell{0, -1}, Cell{10, 7}, Cell{3, 3}, Cell{4, 3}, Cell{5, 3}}) {
    EXPECT_EQ(planner->plan({0, 0}, goal).status, PlanStatus::kInvalidGoal);
  }
  // The robot may stand in an inscribed or unknown cell: it can leave it.
  EXPECT_TRUE(planner->plan({4, 3}, {9, 7}).ok());
  EXPECT_TRUE(planner->plan({5, 3}, {9, 7}).ok());
  // With allow_unknown an unknown goal is free space.
  pl::PlannerParams p;
  p.allow_unknown = true;
  auto optimistic = TestFixture::make(m, p);
  const pl::PlanResult r = optimistic->plan({5, 0}, {5, 3});
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.cost, 3.0);
}

TYPED_TEST(PlannerSuite, StartAtGoal) {
  cm::Costmap m = openGrid(5, 5);
  auto planner = TestFixture::make(m, {});
  const pl::PlanResult r = planner->plan({2, 2}, {2, 2});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.cells, (std::vector<Cell>{{2, 2}}));
  EXPECT_EQ(r.cost, 0.0);
}

TEST(PlannerParams, Validate) {
  pl::PlannerParams p;
  EXPECT_TRUE(p.validate().empty());
  for (const double bad : {-1.0, std::nan(""), 1e9}) {
    p.cost_weight = bad;
    EXPECT_EQ(p.validate().size(), 1U);
    const cm::Costmap m = openGrid(3, 3);
    EXPECT_THROW((void)pl::makePlanner(pl::Algorithm::kAStar, m, p), std::invalid_argument);
  }
}

TEST(DStarLite, MemoryPerCellWithinTarget) {
  std::mt19937 rng(7);
  const cm::Costmap m = pl::test::randomGrid(rng, 300, 300, 0.1);
  auto planner = pl::makePlanner(pl::Algorithm::kDStarLite, m, {});
  EXPECT_EQ(planner->name(), "dstar_lite");
  (void)planner->plan({0, 0}, {299, 299});
  // g, rhs, heap handle: 12 bytes; heap entries (12 bytes) at most one per cell, and a vector
  // may hold twice what it needs.
  EXPECT_GE(planner->bytesPerCell(), 12.0);
  EXPECT_LE(planner->bytesPerCell(), 40.0);
}

// plan() from a lethal start searches nothing; D* Lite's first search (its own loop) then runs
// at the first replan() that has a valid start, after cells changed in between: the costs of a
// brute-force Dijkstra on 200 random grids, each after a few random changes.
TEST(DStarLite, FirstSearchAfterAnInvalidStartEqualsDijkstra) {
  std::mt19937 rng(14);
  std::uniform_int_distribution<std::uint32_t> size(4, 24);
  int ok = 0;
  for (int run = 0; run < 200; ++run) {
    cm::Costmap m = pl::test::randomGrid(rng, size(rng), size(rng), 0.3);
    pl::PlannerParams p;
    p.cost_weight = run % 2 == 0 ? 3.0 : 0.0;
    std::uniform_int_distribution<std::int64_t> cx(0, m.width() - 1);
    std::uniform_int_distribution<std::int64_t> cy(0, m.height() - 1);
    const Cell start{cx(rng), cy(rng)};
    const Cell goal{cx(rng), cy(rng)};
    if (start == goal) continue;
    m.setCost(start.x, start.y, cm::kLethalObstacle);
    m.setCost(goal.x, goal.y, cm::kFreeSpace);
    pl::DStarLite dstar(m, p);
    ASSERT_EQ(dstar.plan(start, goal).status, PlanStatus::kInvalidStart);
    std::vector<Cell> changed = {start};
    m.setCost(start.x, start.y, cm::kFreeSpace);
    for (int k = 0; k < 3; ++k) {
      const Cell c{cx(rng), cy(rng)};
      if (c == goal || c == start) continue;
      m.setCost(c.x, c.y, rng() % 2 == 0 ? cm::kLethalObstacle : cm::kFreeSpace);
      changed.push_back(c);
    }
    dstar.updateCells(changed);
    const pl::PlanResult r = dstar.replan(start);
    const double expected = pl::test::dijkstra(m, p, start, goal);
    SCOPED_TRACE(::testing::Message() << "run " << run);
    if (expected == kInf) {
      EXPECT_EQ(r.status, PlanStatus::kNoPath);
      continue;
    }
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r.cost, expected, tolerance(expected));
    expectValidPath(m, p, r, start, goal);
    ++ok;
  }
  EXPECT_GT(ok, 50);
}

// Random sequences of changes: cells blocked and freed (lethal, inscribed, unknown, inflated,
// free) next to the robot and anywhere, the robot moving 1-3 cells along its path between
// them. After each, D* Lite's repaired path costs what a fresh A* finds, with the same status.
TEST(DStarLite, RepairsEqualFreshAStarAfterRandomChanges) {
  std::mt19937 rng(2002);
  std::uniform_int_distribution<std::uint32_t> size(8, 40);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::vector<std::uint8_t> values = {cm::kLethalObstacle,
                                            cm::kLethalObstacle,
                                            cm::kInscribedInflatedObstacle,
                                            cm::kNoInformation,
                                            cm::kFreeSpace,
                                            cm::kFreeSpace,
                                            40,
                                            200};
  std::uniform_int_distribution<std::size_t> value(0, values.size() - 1);
  int compared = 0;
  int ok = 0;
  for (int run = 0; run < 300; ++run) {
    cm::Costmap m = pl::test::randomGrid(rng, size(rng), size(rng), 0.3 * unit(rng));
    pl::PlannerParams p;
    p.cost_weight = run % 2 == 0 ? 3.0 : 0.0;
    p.allow_unknown = run % 4 == 1;
    pl::DStarLite dstar(m, p);
    pl::AStar astar(m, p);
    std::uniform_int_distribution<std::int64_t> cx(0, m.width() - 1);
    std::uniform_int_distribution<std::int64_t> cy(0, m.height() - 1);
    Cell start{cx(rng), cy(rng)};
    const Cell goal{cx(rng), cy(rng)};
    m.setCost(start.x, start.y, cm::kFreeSpace);
    m.setCost(goal.x, goal.y, cm::kFreeSpace);
    pl::PlanResult current = dstar.plan(start, goal);
    for (int step = 0; step < 15; ++step) {
      if (current.ok() && current.cells.size() > 1) {
        const auto advance = std::min<std::size_t>(1 + rng() % 3, current.cells.size() - 1);
        start = current.cells[advance];
      }
      std::vector<Cell> changed;
      const int count = 1 + static_cast<int>(rng() % 6);
      for (int k = 0; k < count; ++k) {
        Cell c{cx(rng), cy(rng)};
        if (k % 2 == 0) {  // near the robot
          c = {
              std::clamp<std::int64_t>(start.x + static_cast<int>(rng() % 7) - 3, 0, m.width() - 1),
              std::clamp<std::int64_t>(start.y + static_cast<int>(rng() % 7) - 3, 0,
                                       m.height() - 1)};
        }
        m.setCost(c.x, c.y, values[value(rng)]);
        changed.push_back(c);
      }
      dstar.updateCells(changed);
      current = dstar.replan(start);
      const pl::PlanResult fresh = astar.plan(start, goal);
      SCOPED_TRACE(::testing::Message() << "run " << run << " step " << step);
      ASSERT_EQ(current.status, fresh.status);
      ++compared;
      if (!fresh.ok()) continue;
      ++ok;
      EXPECT_NEAR(current.cost, fresh.cost, tolerance(fresh.cost));
      expectValidPath(m, p, current, start, goal);
    }
  }
  EXPECT_EQ(compared, 300 * 15);
  EXPECT_GT(ok, 2000);
}

// The radix heap against a sorted reference: random pushes at or above the last popped key
// (A*'s pattern: a few at once, often equal keys, and duplicates of one cell) interleaved with
// pops; pops come in nondecreasing order, each the smallest key queued, and every pushed entry
// (duplicates too) pops exactly once. A key below the last popped one is raised to it, and keys
// pushed equal to the last popped one pop last in, first out.
TEST(PlanningRadixHeap, PopsInNondecreasingOrderWithMonotonePushes) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> step(0.0F, 3.0F);
  std::uniform_int_distribution<int> count(0, 2);  // a queue of a few dozen
  std::uniform_int_distribution<pl::CellIndex> cell(0, 50);
  std::bernoulli_distribution equal(0.3);
  pl::RadixHeap heap;
  for (int round = 0; round < 20; ++round) {
    heap.clear();
    // (key, push order, cell): the reference pops the smallest key, the latest pushed first.
    std::vector<std::tuple<float, int, pl::CellIndex>> reference;
    int order = 0;
    float last = 0.0F;
    std::size_t popped = 0;
    heap.push(7, 0.0F);
    reference.emplace_back(0.0F, order++, 7);
    while (!heap.empty()) {
      ASSERT_EQ(heap.size(), reference.size());
      const float min_key = std::get<0>(*std::min_element(
          reference.begin(), reference.end(),
          [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); }));
      const pl::RadixHeap::Entry top = heap.top();
      const float key = std::bit_cast<float>(top.key);
      ASSERT_GE(key, last);
      ASSERT_EQ(key, min_key);
      // Among equal keys, the one pushed last.
      const auto best =
          std::max_element(reference.begin(), reference.end(), [&](const auto& a, const auto& b) {
            return (std::get<0>(a) == key && std::get<2>(a) == top.cell ? std::get<1>(a) : -1) <
                   (std::get<0>(b) == key && std::get<2>(b) == top.cell ? std::get<1>(b) : -1);
          });
      ASSERT_EQ(std::get<0>(*best), key);
      ASSERT_EQ(std::get<2>(*best), top.cell);
      heap.pop();
      reference.erase(best);
      ++popped;
      last = key;
      EXPECT_EQ(heap.lastKey(), last);
      if (popped > 3000) continue;  // drain
      const int n = std::max(count(rng), heap.empty() ? 1 : 0);
      for (int i = 0; i < n; ++i) {
        const float k = equal(rng) ? last : last + step(rng);
        const pl::CellIndex c = cell(rng);  // often a cell already queued: a duplicate
        heap.push(c, k);
        reference.emplace_back(k, order++, c);
      }
    }
    EXPECT_TRUE(reference.empty());
    EXPECT_GT(popped, 3000U);
  }
  // Below the last popped key: raised to it, and pops before the larger keys.
  heap.clear();
  heap.push(1, 5.0F);
  heap.push(2, 9.0F);
  EXPECT_EQ(heap.top().cell, 1U);
  heap.pop();
  heap.push(3, 4.5F);
  EXPECT_EQ(heap.top().cell, 3U);
  EXPECT_EQ(std::bit_cast<float>(heap.top().key), 5.0F);
  heap.pop();
  EXPECT_EQ(heap.top().cell, 2U);
  heap.pop();
  EXPECT_TRUE(heap.empty());
  heap.push(4, 2.0F);
  heap.pop();
  for (const pl::CellIndex c : {5U, 6U, 7U})
    heap.push(c, 2.0F);
  for (const pl::CellIndex c : {7U, 6U, 5U}) {
    EXPECT_EQ(heap.top().cell, c);
    heap.pop();
  }
}

}  // namespace
