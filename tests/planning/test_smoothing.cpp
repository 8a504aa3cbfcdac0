// The smoothed path: line-of-sight anchors (supercover, corners closed), samples every
// resolution from the start's centre to the goal's with the yaw of travel, never in a lethal
// or inscribed cell, never through costlier cells than the cell path it replaces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "amr/planning/astar.hpp"
#include "amr/planning/smoothing.hpp"
#include "planning_test_util.hpp"

namespace cm = amr::costmap;
namespace pl = amr::planning;
using amr::grid::Cell;

namespace {

cm::Costmap openGrid(std::uint32_t w, std::uint32_t h) {
  cm::CostmapGeometry g;
  g.resolution_m = 0.1;
  g.origin_x_m = 1.0;
  g.origin_y_m = -2.0;
  g.width = w;
  g.height = h;
  return cm::Costmap(g, cm::kFreeSpace);
}

TEST(Smoothing, OpenMapIsOneStraightSegment) {
  const cm::Costmap m = openGrid(40, 20);
  pl::AStar astar(m, {});
  const pl::PlanResult r = astar.plan({2, 3}, {30, 10});
  ASSERT_TRUE(r.ok());
  const auto anchors = pl::shortcutPath(astar.graph(), r.cells);
  EXPECT_EQ(anchors, (std::vector<Cell>{{2, 3}, {30, 10}}));
  const auto poses = pl::samplePath(m, anchors);
  const double length = std::hypot(28.0, 7.0) * 0.1;
  ASSERT_EQ(poses.size(), static_cast<std::size_t>(std::ceil(length / 0.1)) + 1);
  EXPECT_NEAR(poses.front().x_m, 1.0 + 0.25, 1e-12);
  EXPECT_NEAR(poses.front().y_m, -2.0 + 0.35, 1e-12);
  EXPECT_NEAR(poses.back().x_m, 1.0 + 3.05, 1e-12);
  EXPECT_NEAR(poses.back().y_m, -2.0 + 1.05, 1e-12);
  for (const auto& pose : poses)
    EXPECT_NEAR(pose.yaw_rad, std::atan2(7.0, 28.0), 1e-12);
}

TEST(Smoothing, LineOfSightClosesCorners) {
  cm::Costmap m = openGrid(4, 4);
  // The segment (0,0) -> (2,2) passes exactly through the corners at (1,1)'s: block a side cell.
  pl::GridGraph graph(m, {});
  EXPECT_TRUE(pl::lineOfSight(graph, {0, 0}, {2, 2}, 0));
  m.setCost(1, 0, cm::kLethalObstacle);
  EXPECT_FALSE(pl::lineOfSight(graph, {0, 0}, {2, 2}, 0));
  m.setCost(1, 0, 100);
  EXPECT_FALSE(pl::lineOfSight(graph, {0, 0}, {2, 2}, 99));
  EXPECT_TRUE(pl::lineOfSight(graph, {0, 0}, {2, 2}, 100));
  // (0,0) -> (4,1) crosses y = 1 at x = 2.5: it touches (0..2, 0) and (2..4, 1) only.
  cm::Costmap wide = openGrid(5, 2);
  pl::GridGraph wide_graph(wide, {});
  wide.setCost(3, 0, cm::kLethalObstacle);
  wide.setCost(1, 1, cm::kLethalObstacle);
  EXPECT_TRUE(pl::lineOfSight(wide_graph, {0, 0}, {4, 1}, 0));
  wide.setCost(2, 0, cm::kInscribedInflatedObstacle);
  EXPECT_FALSE(pl::lineOfSight(wide_graph, {0, 0}, {4, 1}, 0));
}

TEST(Smoothing, NeverEntersBlockedOrCostlierCellsOnRandomGrids) {
  std::mt19937 rng(41);
  std::uniform_int_distribution<std::uint32_t> size(5, 40);
  std::uniform_real_distribution<double> fraction(0.0, 0.3);
  int checked = 0;
  int shortened = 0;
  for (int grid = 0; grid < 300; ++grid) {
    const cm::Costmap m = pl::test::randomGrid(rng, size(rng), size(rng), fraction(rng));
    pl::PlannerParams p;
    p.allow_unknown = grid % 2 == 0;
    pl::AStar astar(m, p);
    std::uniform_int_distribution<std::int64_t> cx(0, m.width() - 1);
    std::uniform_int_distribution<std::int64_t> cy(0, m.height() - 1);
    const Cell start{cx(rng), cy(rng)};
    const Cell goal{cx(rng), cy(rng)};
    if (!pl::test::enterableCost(m.cost(start.x, start.y), p)) continue;
    const pl::PlanResult r = astar.plan(start, goal);
    if (!r.ok()) continue;
    int path_max = 0;
    for (const Cell& c : r.cells) {
      const int cost = m.cost(c.x, c.y) == cm::kNoInformation ? 0 : m.cost(c.x, c.y);
      path_max = std::max(path_max, cost);
    }
    const auto anchors = pl::shortcutPath(astar.graph(), r.cells);
    const auto poses = pl::samplePath(m, anchors);
    ASSERT_FALSE(poses.empty());
    shortened += anchors.size() < r.cells.size() ? 1 : 0;
    const Eigen::Vector2d s = m.cellCentre(start.x, start.y);
    const Eigen::Vector2d g = m.cellCentre(goal.x, goal.y);
    EXPECT_NEAR(poses.front().x_m, s.x(), 1e-9);
    EXPECT_NEAR(poses.front().y_m, s.y(), 1e-9);
    EXPECT_NEAR(poses.back().x_m, g.x(), 1e-9);
    EXPECT_NEAR(poses.back().y_m, g.y(), 1e-9);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const auto cell = m.worldToCell(poses[i].x_m, poses[i].y_m);
      ASSERT_TRUE(cell.has_value());
      const std::uint8_t cost = m.cost(cell->x, cell->y);
      ASSERT_TRUE(pl::test::enterableCost(cost, p)) << "grid " << grid << " pose " << i;
      EXPECT_LE(cost == cm::kNoInformation ? 0 : cost, path_max);
      if (i + 1 < poses.size()) {
        const double dx = poses[i + 1].x_m - poses[i].x_m;
        const double dy = poses[i + 1].y_m - poses[i].y_m;
        EXPECT_LE(std::hypot(dx, dy), m.resolution() + 1e-9);
        if (std::hypot(dx, dy) > 1e-6 && i + 2 < poses.size()) {
          // Within a segment the yaw is the direction of travel; at an anchor it turns.
          const double err = std::remainder(std::atan2(dy, dx) - poses[i].yaw_rad, 2 * M_PI);
          const double turn = std::remainder(poses[i + 1].yaw_rad - poses[i].yaw_rad, 2 * M_PI);
          if (std::abs(turn) < 1e-12) {
            EXPECT_NEAR(err, 0.0, 1e-9);
          }
        }
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(shortened, 50);
}

TEST(Smoothing, PathLengthIsThePolylineLength) {
  EXPECT_EQ(pl::pathLength({}), 0.0);
  const std::vector<pl::PathPose> one{{1.0, 2.0, 0.0}};
  EXPECT_EQ(pl::pathLength(one), 0.0);
  // A 3-4-5 leg then 1 m back along x: 5 + 1.
  const std::vector<pl::PathPose> path{{0.0, 0.0, 0.0}, {3.0, 4.0, 0.0}, {2.0, 4.0, 0.0}};
  EXPECT_NEAR(pl::pathLength(path), 6.0, 1e-12);
}

}  // namespace
