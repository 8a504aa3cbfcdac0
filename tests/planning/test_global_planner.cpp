// The global planner's decisions (global_planner.hpp) on both algorithms: every goal-validation
// status, the rate limit and the full replan period on simulated time, path-switch hysteresis
// (keep a path when a slightly cheaper one appears, switch when it is blocked or much dearer),
// updates outside the grid refused, a resync and a resize.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/planning/global_planner.hpp"

namespace cm = amr::costmap;
namespace pl = amr::planning;
using amr::geometry::Pose2;
using amr::grid::Cell;

namespace {

constexpr double kRes = 0.1;

cm::Costmap grid(std::uint32_t w, std::uint32_t h, std::uint8_t value = cm::kFreeSpace) {
  cm::CostmapGeometry g;
  g.resolution_m = kRes;
  g.origin_x_m = 0.0;
  g.origin_y_m = 0.0;
  g.width = w;
  g.height = h;
  return cm::Costmap(g, value);
}

Pose2 centre(std::int64_t x, std::int64_t y, double yaw = 0.0) {
  return {(static_cast<double>(x) + 0.5) * kRes, (static_cast<double>(y) + 0.5) * kRes, yaw};
}

const std::vector<pl::Algorithm> kAlgorithms = {pl::Algorithm::kDStarLite, pl::Algorithm::kAStar};

pl::GlobalPlannerParams params(pl::Algorithm a) {
  pl::GlobalPlannerParams p;
  p.algorithm = a;
  p.full_replan_period_s = 0.0;  // only where a test asks for it
  return p;
}

bool allInRow(const std::vector<Cell>& cells, std::int64_t row, std::int64_t x0, std::int64_t x1) {
  for (const auto& c : cells)
    if (c.x >= x0 && c.x <= x1 && c.y != row) return false;
  return true;
}

TEST(GlobalPlanner, ParamsValidate) {
  EXPECT_TRUE(pl::GlobalPlannerParams{}.validate().empty());
  for (const double bad : {0.0, -1.0, std::nan(""), 2000.0}) {
    pl::GlobalPlannerParams p;
    p.max_rate_hz = bad;
    EXPECT_EQ(p.validate().size(), 1U) << bad;
  }
  pl::GlobalPlannerParams p;
  p.full_replan_period_s = -1.0;
  p.goal_tolerance_m = NAN;
  p.switch_margin_ratio = 1.0;
  p.planner.cost_weight = -1.0;
  EXPECT_EQ(p.validate().size(), 4U);
  EXPECT_THROW(pl::GlobalPlanner{p}, std::invalid_argument);
}

TEST(GlobalPlanner, OccupancyValuesBackToCosts) {
  for (int v = 0; v <= 100; ++v) {
    const std::uint8_t c = pl::costFromOccupancyValue(static_cast<std::int8_t>(v));
    EXPECT_EQ(cm::toOccupancyValue(c), v) << v;
    if (v >= 1 && v <= 98) {
      EXPECT_NE(cm::toOccupancyValue(static_cast<std::uint8_t>(c - 1)), v);
    }
  }
  EXPECT_EQ(pl::costFromOccupancyValue(-1), cm::kNoInformation);
  EXPECT_EQ(pl::costFromOccupancyValue(101), cm::kNoInformation);
  EXPECT_EQ(pl::costFromOccupancyValue(100), cm::kLethalObstacle);
  EXPECT_EQ(pl::costFromOccupancyValue(99), cm::kInscribedInflatedObstacle);
}

TEST(GlobalPlanner, GoalStatuses) {
  for (const auto a : kAlgorithms) {
    SCOPED_TRACE(static_cast<int>(a));
    pl::GlobalPlanner gp(params(a));
    EXPECT_EQ(gp.setGoal(centre(5, 5)).status, pl::GoalStatus::kRejectedNoCostmap);

    cm::Costmap m = grid(40, 40);
    m.fill(cm::CellBox::of(19, 19, 21, 21), cm::kLethalObstacle);  // 3 x 3 around (20, 20)
    m.fill(cm::CellBox::of(2, 30, 8, 36), cm::kLethalObstacle);    // 7 x 7 around (5, 33)
    m.fill(cm::CellBox::of(30, 0, 30, 39), cm::kLethalObstacle);   // a wall at x = 30
    gp.setCostmap(m);

    for (const Pose2& outside : {Pose2{-0.01, 1.0, 0.0}, Pose2{4.0, 1.0, 0.0}, Pose2{1.0, 4.2, 0.0},
                                 Pose2{NAN, 1.0, 0.0}}) {
      const pl::GoalCheck g = gp.setGoal(outside);
      EXPECT_EQ(g.status, pl::GoalStatus::kRejectedOutsideMap) << outside.x << " " << outside.y;
      EXPECT_NE(g.reason.find("outside"), std::string::npos) << g.reason;
      EXPECT_FALSE(gp.hasGoal());
    }

    // Lethal, free cells 0.2 m away (tolerance 0.25 m): moved to the first nearest one.
    const pl::GoalCheck moved = gp.setGoal(centre(20, 20, 1.0));
    EXPECT_EQ(moved.status, pl::GoalStatus::kMoved);
    EXPECT_EQ(moved.cell, (Cell{20, 18}));
    EXPECT_NEAR(std::hypot(moved.goal.x - 2.05, moved.goal.y - 2.05), 0.2, 1e-9);
    EXPECT_DOUBLE_EQ(moved.goal.yaw, 1.0);
    EXPECT_NE(moved.reason.find("lethal"), std::string::npos) << moved.reason;
    ASSERT_TRUE(gp.hasGoal());
    const pl::StepResult r = gp.update(0.0, centre(3, 3));
    ASSERT_EQ(r.status, pl::StepStatus::kOk) << r.reason;
    EXPECT_EQ(r.trigger, pl::Trigger::kNewGoal);
    ASSERT_TRUE(r.new_path);
    EXPECT_EQ(r.cells.front(), (Cell{3, 3}));
    EXPECT_EQ(r.cells.back(), (Cell{20, 18}));
    EXPECT_NEAR(r.poses.back().x_m, 2.05, 1e-9);
    EXPECT_NEAR(r.poses.back().y_m, 1.85, 1e-9);
    EXPECT_DOUBLE_EQ(r.poses.back().yaw_rad, 1.0);  // the goal's heading at the end
    for (const auto& p : r.poses) {
      const auto c = m.worldToCell(p.x_m, p.y_m);
      ASSERT_TRUE(c);
      EXPECT_LT(m.cost(c->x, c->y), cm::kInscribedInflatedObstacle);
    }

    // Lethal, the nearest free cell 0.4 m away: rejected, the previous goal stays.
    const pl::GoalCheck blocked = gp.setGoal(centre(5, 33));
    EXPECT_EQ(blocked.status, pl::GoalStatus::kRejectedBlocked);
    EXPECT_NE(blocked.reason.find("no free cell is within 0.25 m"), std::string::npos)
        << blocked.reason;
    EXPECT_EQ(gp.goal().cell, (Cell{20, 18}));
    // The goal's own tolerance: 0.45 m reaches the free cells 0.4 m away.
    const pl::GoalCheck own = gp.setGoal(centre(5, 33), 0.45);
    EXPECT_EQ(own.status, pl::GoalStatus::kMoved);
    EXPECT_NEAR(std::hypot(own.goal.x - 0.55, own.goal.y - 3.35), 0.4, 1e-9);

    // Accepted but behind the wall: no path, with the reason; no path is kept.
    const pl::GoalCheck behind = gp.setGoal(centre(35, 20));
    EXPECT_EQ(behind.status, pl::GoalStatus::kAccepted);
    EXPECT_TRUE(behind.reason.empty());
    const pl::StepResult none = gp.update(1.0, centre(3, 3));
    EXPECT_EQ(none.status, pl::StepStatus::kNoPath);
    EXPECT_TRUE(none.searched);
    EXPECT_FALSE(none.new_path);
    EXPECT_NE(none.reason.find("no path"), std::string::npos) << none.reason;
    EXPECT_TRUE(gp.pathCells().empty());
    // Failed searches are retried at most max_rate_hz, and succeed once the wall opens.
    EXPECT_FALSE(gp.update(1.05, centre(3, 3)).searched);
    EXPECT_EQ(gp.update(1.05, centre(3, 3)).status, pl::StepStatus::kNoPath);
    const std::vector<std::uint8_t> gap(1, cm::kFreeSpace);
    EXPECT_EQ(gp.applyUpdate(30, 20, 1, 1, gap), pl::UpdateStatus::kApplied);
    const pl::StepResult open = gp.update(1.1, centre(3, 3));
    EXPECT_EQ(open.status, pl::StepStatus::kOk) << open.reason;
    EXPECT_TRUE(open.new_path);

    // The robot outside the map or in a lethal cell.
    gp.setGoal(centre(25, 25));
    EXPECT_EQ(gp.update(2.0, Pose2{-1.0, 1.0, 0.0}).status, pl::StepStatus::kInvalidStart);
    gp.setGoal(centre(25, 25));
    const pl::StepResult lethal = gp.update(3.0, centre(20, 20));
    EXPECT_EQ(lethal.status, pl::StepStatus::kInvalidStart);
    EXPECT_NE(lethal.reason.find("lethal"), std::string::npos) << lethal.reason;
  }
}

TEST(GlobalPlanner, RateLimitAndFullReplanPeriodOnSimulatedTime) {
  for (const auto a : kAlgorithms) {
    SCOPED_TRACE(static_cast<int>(a));
    pl::GlobalPlannerParams p = params(a);
    p.max_rate_hz = 4.0;  // 0.25 s between searches for changes (times exact in binary)
    p.full_replan_period_s = 2.0;
    pl::GlobalPlanner gp(p);
    gp.setCostmap(grid(40, 40));
    ASSERT_TRUE(gp.setGoal(centre(35, 20)).accepted());
    EXPECT_EQ(gp.update(0.0, centre(5, 20)).trigger, pl::Trigger::kNewGoal);
    EXPECT_EQ(gp.update(0.0625, centre(5, 20)).trigger, pl::Trigger::kNone);

    const std::vector<std::uint8_t> cost(4, 100);
    ASSERT_EQ(gp.applyUpdate(10, 5, 2, 2, cost), pl::UpdateStatus::kApplied);
    EXPECT_EQ(gp.pendingCells(), 4U);
    const pl::StepResult early = gp.update(0.125, centre(5, 20));
    EXPECT_EQ(early.trigger, pl::Trigger::kNone);  // 0.125 s after the last search
    EXPECT_FALSE(early.searched);
    EXPECT_EQ(early.status, pl::StepStatus::kOk);
    EXPECT_EQ(gp.pendingCells(), 4U);
    const pl::StepResult due = gp.update(0.25, centre(5, 20));
    EXPECT_EQ(due.trigger, pl::Trigger::kUpdate);
    EXPECT_TRUE(due.searched);
    EXPECT_EQ(gp.pendingCells(), 0U);
    // The same costs again change nothing: nothing to search.
    ASSERT_EQ(gp.applyUpdate(10, 5, 2, 2, cost), pl::UpdateStatus::kApplied);
    EXPECT_EQ(gp.pendingCells(), 0U);
    EXPECT_FALSE(gp.update(0.5, centre(5, 20)).searched);
    // Changes at 4 Hz and a step every 1/16 s: one search per 0.25 s, no more.
    int searches = 0;
    for (int k = 9; k <= 24; ++k) {  // t = 0.5625 .. 1.5
      const std::vector<std::uint8_t> c(1, static_cast<std::uint8_t>(k));
      ASSERT_EQ(gp.applyUpdate(0, 0, 1, 1, c), pl::UpdateStatus::kApplied);
      searches += gp.update(k / 16.0, centre(5, 20)).searched ? 1 : 0;
    }
    EXPECT_EQ(searches, 4);
    EXPECT_TRUE(gp.update(1.75, centre(5, 20)).searched);  // the change of t = 1.5

    // From scratch every 2 s after the last full plan (at 0), whatever happens between.
    EXPECT_FALSE(gp.update(1.9375, centre(5, 20)).searched);
    const pl::StepResult full = gp.update(2.0, centre(5, 20));
    EXPECT_EQ(full.trigger, pl::Trigger::kPeriodic);
    EXPECT_TRUE(full.searched);
    EXPECT_GT(full.expansions, 0U);
    EXPECT_FALSE(full.new_path);  // the same path: kept
    EXPECT_FALSE(gp.update(3.9375, centre(5, 20)).searched);
    EXPECT_EQ(gp.update(4.0, centre(5, 20)).trigger, pl::Trigger::kPeriodic);

    // A new goal is planned at once, never rate limited.
    ASSERT_TRUE(gp.setGoal(centre(30, 30)).accepted());
    const pl::StepResult goal = gp.update(4.0625, centre(5, 20));
    EXPECT_EQ(goal.trigger, pl::Trigger::kNewGoal);
    EXPECT_TRUE(goal.new_path);
  }
}

// Two corridors of equal length from (5, 20) to (35, 20): below along row 10, above along row
// 30; everything else lethal. A corridor's cost is set on its horizontal run.
cm::Costmap corridors(std::uint8_t lower, std::uint8_t upper) {
  cm::Costmap m = grid(41, 41, cm::kLethalObstacle);
  m.fill(cm::CellBox::of(5, 10, 5, 30), cm::kFreeSpace);
  m.fill(cm::CellBox::of(35, 10, 35, 30), cm::kFreeSpace);
  m.fill(cm::CellBox::of(6, 10, 34, 10), lower);
  m.fill(cm::CellBox::of(6, 30, 34, 30), upper);
  return m;
}

std::vector<std::uint8_t> run(std::uint8_t cost) {
  return std::vector<std::uint8_t>(29, cost);
}

TEST(GlobalPlanner, HysteresisKeepsAPathUntilBlockedOrMuchDearer) {
  for (const auto a : kAlgorithms) {
    SCOPED_TRACE(static_cast<int>(a));
    pl::GlobalPlanner gp(params(a));  // switch_margin_ratio 0.1
    gp.setCostmap(corridors(0, 25));
    ASSERT_TRUE(gp.setGoal(centre(35, 20)).accepted());
    const Pose2 robot = centre(5, 20);
    const pl::StepResult first = gp.update(0.0, robot);
    ASSERT_TRUE(first.new_path);
    EXPECT_TRUE(allInRow(first.cells, 10, 6, 34)) << "the cheap lower corridor";

    // The lower corridor now costs 30: the upper (25) is cheaper, by 3 %: kept.
    ASSERT_EQ(gp.applyUpdate(6, 10, 29, 1, run(30)), pl::UpdateStatus::kApplied);
    const pl::StepResult slight = gp.update(1.0, robot);
    ASSERT_EQ(slight.status, pl::StepStatus::kOk);
    EXPECT_TRUE(slight.searched);
    EXPECT_TRUE(slight.kept);
    EXPECT_FALSE(slight.new_path);
    EXPECT_LT(slight.cost, slight.current_cost);
    EXPECT_GT(slight.cost, 0.9 * slight.current_cost);
    EXPECT_TRUE(allInRow(gp.pathCells(), 10, 6, 34));

    // The lower corridor costs 200: the upper is less than 0.9 times it: switched.
    ASSERT_EQ(gp.applyUpdate(6, 10, 29, 1, run(200)), pl::UpdateStatus::kApplied);
    const pl::StepResult much = gp.update(2.0, robot);
    EXPECT_TRUE(much.new_path);
    EXPECT_FALSE(much.kept);
    EXPECT_LT(much.cost, 0.9 * much.current_cost);
    EXPECT_TRUE(allInRow(much.cells, 30, 6, 34));
    EXPECT_TRUE(allInRow(gp.pathCells(), 30, 6, 34));

    // Back to the start: a free lower corridor, much cheaper again: switched back.
    ASSERT_EQ(gp.applyUpdate(6, 10, 29, 1, run(0)), pl::UpdateStatus::kApplied);
    ASSERT_TRUE(gp.update(3.0, robot).new_path);
    ASSERT_TRUE(allInRow(gp.pathCells(), 10, 6, 34));
    // One lethal cell on it: blocked, so the dearer upper corridor replaces it.
    const std::vector<std::uint8_t> lethal(1, cm::kLethalObstacle);
    ASSERT_EQ(gp.applyUpdate(20, 10, 1, 1, lethal), pl::UpdateStatus::kApplied);
    const pl::StepResult blocked = gp.update(4.0, robot);
    EXPECT_TRUE(blocked.new_path);
    EXPECT_TRUE(std::isinf(blocked.current_cost));
    EXPECT_TRUE(allInRow(blocked.cells, 30, 6, 34));
    EXPECT_GT(blocked.cost, first.cost);  // dearer than the old path was
  }
}

TEST(GlobalPlanner, HysteresisFollowsTheRobotAlongItsPath) {
  pl::GlobalPlanner gp(params(pl::Algorithm::kDStarLite));
  gp.setCostmap(corridors(0, 0));  // two equal corridors: never flip between them
  ASSERT_TRUE(gp.setGoal(centre(35, 20)).accepted());
  ASSERT_TRUE(gp.update(0.0, centre(5, 20)).new_path);
  const auto path = gp.pathCells();
  for (std::size_t i = 1; i < path.size(); i += 3) {
    // An unrelated change somewhere makes the planner search from the robot's new cell.
    const std::vector<std::uint8_t> c(1, static_cast<std::uint8_t>(i % 2 == 0 ? 254 : 253));
    ASSERT_EQ(gp.applyUpdate(0, 0, 1, 1, c), pl::UpdateStatus::kApplied);
    const pl::StepResult r = gp.update(static_cast<double>(i), centre(path[i].x, path[i].y));
    ASSERT_EQ(r.status, pl::StepStatus::kOk);
    EXPECT_TRUE(r.searched);
    EXPECT_FALSE(r.new_path) << "step " << i;
    EXPECT_EQ(gp.pathCells(), path);
  }
}

TEST(GlobalPlanner, UpdatesOutsideTheGridAreRefused) {
  pl::GlobalPlanner gp(params(pl::Algorithm::kDStarLite));
  const std::vector<std::uint8_t> five(5, cm::kLethalObstacle);
  EXPECT_EQ(gp.applyUpdate(0, 0, 5, 1, five), pl::UpdateStatus::kNoCostmap);
  gp.setCostmap(grid(40, 30));
  EXPECT_EQ(gp.applyUpdate(36, 0, 5, 1, five), pl::UpdateStatus::kOutOfBounds);
  EXPECT_EQ(gp.applyUpdate(-1, 0, 5, 1, five), pl::UpdateStatus::kOutOfBounds);
  EXPECT_EQ(gp.applyUpdate(0, 29, 1, 5, five), pl::UpdateStatus::kOutOfBounds);
  EXPECT_EQ(gp.applyUpdate(0, -3, 1, 5, five), pl::UpdateStatus::kOutOfBounds);
  EXPECT_EQ(gp.applyUpdate(0, 0, 2, 2, five), pl::UpdateStatus::kBadSize);
  EXPECT_EQ(gp.pendingCells(), 0U);
  for (std::uint8_t v : gp.costmap().data())
    ASSERT_EQ(v, cm::kFreeSpace);
  EXPECT_EQ(gp.applyUpdate(35, 29, 5, 1, five), pl::UpdateStatus::kApplied);  // the last row
  EXPECT_EQ(gp.pendingCells(), 5U);
  EXPECT_EQ(gp.costmap().cost(39, 29), cm::kLethalObstacle);
}

TEST(GlobalPlanner, SameGeometryResyncsAndAResizeRebuilds) {
  for (const auto a : kAlgorithms) {
    SCOPED_TRACE(static_cast<int>(a));
    pl::GlobalPlanner gp(params(a));
    cm::Costmap m = grid(40, 40);
    EXPECT_TRUE(gp.setCostmap(m));
    ASSERT_TRUE(gp.setGoal(centre(35, 20)).accepted());
    ASSERT_TRUE(gp.update(0.0, centre(5, 20)).new_path);

    // The same geometry with a wall across the straight path: only the changed cells queue,
    // and the blocked path is replaced.
    m.fill(cm::CellBox::of(20, 10, 20, 30), cm::kLethalObstacle);
    EXPECT_FALSE(gp.setCostmap(m));
    EXPECT_EQ(gp.pendingCells(), 21U);
    const pl::StepResult r = gp.update(1.0, centre(5, 20));
    EXPECT_EQ(r.trigger, pl::Trigger::kUpdate);
    ASSERT_TRUE(r.new_path);
    for (const auto& c : r.cells)
      EXPECT_FALSE(c.x == 20 && c.y >= 10 && c.y <= 30);

    // Another size: a new planner on the new grid, a fresh plan to the same goal.
    const cm::Costmap bigger = grid(60, 40);
    EXPECT_TRUE(gp.setCostmap(bigger));
    EXPECT_EQ(gp.pendingCells(), 0U);
    EXPECT_TRUE(gp.pathCells().empty());
    EXPECT_EQ(gp.costmap().width(), 60U);
    const pl::StepResult again = gp.update(1.01, centre(5, 20));
    EXPECT_EQ(again.trigger, pl::Trigger::kNewGoal);
    ASSERT_TRUE(again.new_path);
    EXPECT_NEAR(again.cost, 30.0, 1e-4);  // straight: the wall is gone
    // A goal beyond the old width is on the new map.
    EXPECT_TRUE(gp.setGoal(centre(55, 20)).accepted());
    EXPECT_TRUE(gp.update(1.02, centre(5, 20)).new_path);
  }
}

TEST(GlobalPlanner, GoalBlockedLaterMovesOrFails) {
  pl::GlobalPlanner gp(params(pl::Algorithm::kDStarLite));
  gp.setCostmap(grid(40, 40));
  ASSERT_EQ(gp.setGoal(centre(30, 20)).status, pl::GoalStatus::kAccepted);
  ASSERT_TRUE(gp.update(0.0, centre(5, 20)).new_path);
  // The goal cell turns lethal: the goal moves to a free neighbour (0.1 m, within 0.25 m).
  const std::vector<std::uint8_t> one(1, cm::kLethalObstacle);
  ASSERT_EQ(gp.applyUpdate(30, 20, 1, 1, one), pl::UpdateStatus::kApplied);
  const pl::StepResult moved = gp.update(1.0, centre(5, 20));
  EXPECT_EQ(moved.status, pl::StepStatus::kOk) << moved.reason;
  EXPECT_TRUE(moved.new_path);
  EXPECT_EQ(gp.goal().status, pl::GoalStatus::kMoved);
  EXPECT_NE(moved.cells.back(), (Cell{30, 20}));
  // Everything within 0.4 m lethal: no path, the reason names the goal.
  const std::vector<std::uint8_t> block(81, cm::kLethalObstacle);
  ASSERT_EQ(gp.applyUpdate(26, 16, 9, 9, block), pl::UpdateStatus::kApplied);
  const pl::StepResult failed = gp.update(2.0, centre(5, 20));
  EXPECT_EQ(failed.status, pl::StepStatus::kNoPath);
  EXPECT_NE(failed.reason.find("goal blocked"), std::string::npos) << failed.reason;
}

}  // namespace
