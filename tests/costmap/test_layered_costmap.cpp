// The layered costmap: update boxes, incremental updates equal a full recomputation, the rolling
// window.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/costmap/static_layer.hpp"

namespace cm = amr::costmap;

namespace {

std::vector<Eigen::Vector2d> robot() {
  return {{-0.371, -0.285}, {0.371, -0.285}, {0.371, 0.285}, {-0.371, 0.285}};
}

amr::maps::OccupancyGrid freeMap(std::uint32_t w, std::uint32_t h) {
  amr::maps::OccupancyGrid m;
  m.width = w;
  m.height = h;
  m.resolution_m = 0.05;
  m.data.assign(static_cast<std::size_t>(w) * h, 0);
  return m;
}

struct Global {
  std::shared_ptr<cm::StaticLayer> stat = std::make_shared<cm::StaticLayer>();
  std::shared_ptr<cm::ObstacleLayer> obstacles;
  std::shared_ptr<cm::InflationLayer> inflation =
      std::make_shared<cm::InflationLayer>(cm::InflationLayerParams{}, robot());
  cm::LayeredCostmap costmap{cm::LayeredCostmapParams{}};

  explicit Global(const amr::maps::OccupancyGrid& map, cm::ObstacleLayerParams op = {}) {
    obstacles = std::make_shared<cm::ObstacleLayer>(op);
    costmap.addLayer(stat);
    costmap.addLayer(obstacles);
    costmap.addLayer(inflation);
    EXPECT_EQ(stat->setMap(map), cm::MapStatus::kAccepted);
  }
};

cm::Observation pointFrom(const Eigen::Vector2d& origin, const Eigen::Vector2d& p) {
  cm::Observation o;
  o.origin_m = origin;
  o.points = {{static_cast<float>(p.x()), static_cast<float>(p.y()), 0.2F}};
  return o;
}

}  // namespace

// An obstacle appearing in a corner of a 10 m x 5 m map changes a box of the obstacle's cell
// grown by the inflation radius, not the map; a cycle without news changes nothing.
TEST(LayeredCostmap, UpdateBoxOfACornerChangeIsSmall) {
  Global g(freeMap(200, 100));
  const auto first = g.costmap.update(0.0, 0.0);
  EXPECT_TRUE(first.geometry_changed);
  EXPECT_EQ(first.changed, cm::CellBox::of(0, 0, 199, 99));

  g.obstacles->addObservation(pointFrom({9.0, 4.0}, {9.875, 4.875}));  // cell (197, 97)
  const auto r = g.costmap.update(0.0, 0.0);
  EXPECT_FALSE(r.geometry_changed);
  EXPECT_EQ(r.updated, cm::CellBox::of(186, 86, 199, 99));  // 11 cells of inflation, clipped
  EXPECT_EQ(g.costmap.costmap().cost(197, 97), cm::kLethalObstacle);
  EXPECT_EQ(r.changed, cm::CellBox::of(186, 86, 199, 99));
  EXPECT_LT(r.changed.width() * r.changed.height(), 200 * 100 / 50);

  const auto idle = g.costmap.update(0.0, 0.0);
  EXPECT_TRUE(idle.updated.empty());
  EXPECT_TRUE(idle.changed.empty());

  // The obstacle goes away (a longer return behind it): the same box changes back to free.
  g.obstacles->addObservation(pointFrom({9.0, 4.0}, {9.975, 4.975}));  // cell (199, 99)
  const auto cleared = g.costmap.update(0.0, 0.0);
  EXPECT_EQ(g.costmap.costmap().cost(197, 97), cm::kInscribedInflatedObstacle);  // near 199, 99
  EXPECT_EQ(cleared.changed.max_x, 199);
  EXPECT_GE(cleared.changed.min_x, 186);
  EXPECT_GE(cleared.changed.min_y, 86);
}

// Cycle after cycle of random returns, the incrementally updated master equals a costmap
// recomputed from scratch out of the same static map plus the obstacle layer's marks.
TEST(LayeredCostmap, IncrementalUpdatesEqualAFullRecomputation) {
  auto map = freeMap(160, 90);
  for (std::uint32_t x = 20; x < 140; ++x)
    map.data[map.index(x, 45)] = 100;  // a wall
  for (std::uint32_t y = 0; y < 10; ++y)
    map.data[map.index(5, y)] = -1;  // unknown
  cm::ObstacleLayerParams op;
  op.obstacle_max_range_m = 6.0;
  op.raytrace_max_range_m = 6.0;
  Global g(map, op);
  g.costmap.update(0.0, 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 8.0);
  std::uniform_real_distribution<double> uy(0.0, 4.5);
  for (int cycle = 0; cycle < 25; ++cycle) {
    cm::Observation obs;
    obs.origin_m = {ux(rng), uy(rng)};
    for (int i = 0; i < 20; ++i) {
      obs.points.emplace_back(static_cast<float>(ux(rng)), static_cast<float>(uy(rng)), 0.1F);
    }
    g.obstacles->addObservation(obs);
    const auto r = g.costmap.update(0.0, 0.0);

    auto combined = map;
    const cm::Costmap& marks = g.obstacles->grid();
    for (std::size_t i = 0; i < combined.data.size(); ++i) {
      if (marks.data()[i] == cm::kLethalObstacle) combined.data[i] = 100;
    }
    Global fresh(combined);
    fresh.costmap.update(0.0, 0.0);
    ASSERT_EQ(fresh.costmap.costmap().data(), g.costmap.costmap().data()) << "cycle " << cycle;
    EXPECT_FALSE(r.updated.empty());
    if (!r.changed.empty()) {  // what changed lies in what was recomputed
      EXPECT_TRUE(r.updated.contains(r.changed.min_x, r.changed.min_y));
      EXPECT_TRUE(r.updated.contains(r.changed.max_x, r.changed.max_y));
    }
  }
}

// The local costmap: 6 m x 6 m at 0.05 m centred on the robot, axis-aligned with odom; moving
// keeps the cells that stay inside at the same world position, by whole cells.
TEST(LayeredCostmap, RollingWindowKeepsCellsInPlace) {
  cm::LayeredCostmapParams p;
  p.rolling_window = true;
  cm::LayeredCostmap costmap(p);
  auto obstacles = std::make_shared<cm::ObstacleLayer>();
  costmap.addLayer(obstacles);
  auto r = costmap.update(10.0, -4.0);
  const cm::Costmap& m = costmap.costmap();
  ASSERT_EQ(m.width(), 120U);
  ASSERT_EQ(m.height(), 120U);
  EXPECT_TRUE(r.geometry_changed);
  EXPECT_NEAR(m.geometry().origin_x_m, 7.0, 1e-9);
  EXPECT_NEAR(m.geometry().origin_y_m, -7.0, 1e-9);

  const Eigen::Vector2d obstacle(11.02, -3.47);
  obstacles->addObservation(pointFrom({10.0, -4.0}, obstacle));
  costmap.update(10.0, -4.0);
  auto cell = m.worldToCell(obstacle.x(), obstacle.y());
  ASSERT_TRUE(cell);
  EXPECT_EQ(m.cost(cell->x, cell->y), cm::kLethalObstacle);
  const Eigen::Vector2d centre_before = m.cellCentre(cell->x, cell->y);

  // Less than half a cell: the window stays.
  r = costmap.update(10.02, -4.01);
  EXPECT_FALSE(r.geometry_changed);

  // 0.37 m and -1.21 m: the window moves by 7 and -24 cells; the mark stays where it was.
  r = costmap.update(10.37, -5.21);
  EXPECT_TRUE(r.geometry_changed);
  EXPECT_NEAR(m.geometry().origin_x_m, 7.35, 1e-9);
  EXPECT_NEAR(m.geometry().origin_y_m, -8.2, 1e-9);
  const Eigen::Vector2d centre = m.cellCentre(60, 60);  // the robot is within half a cell of it
  EXPECT_LE(std::abs(centre.x() - 0.025 - 10.37), 0.025 + 1e-9);
  EXPECT_LE(std::abs(centre.y() - 0.025 - -5.21), 0.025 + 1e-9);
  cell = m.worldToCell(obstacle.x(), obstacle.y());
  ASSERT_TRUE(cell);
  EXPECT_EQ(m.cost(cell->x, cell->y), cm::kLethalObstacle);
  EXPECT_NEAR((m.cellCentre(cell->x, cell->y) - centre_before).norm(), 0.0, 1e-9);
  int lethal = 0;
  for (auto c : m.data())
    lethal += c == cm::kLethalObstacle ? 1 : 0;
  EXPECT_EQ(lethal, 1);

  // Far away: the mark left the window.
  costmap.update(20.0, -4.0);
  lethal = 0;
  for (auto c : m.data())
    lethal += c == cm::kLethalObstacle ? 1 : 0;
  EXPECT_EQ(lethal, 0);
  EXPECT_FALSE(m.worldToCell(obstacle.x(), obstacle.y()));
}

TEST(LayeredCostmap, NonSquareRollingWindowWithInflation) {
  cm::LayeredCostmapParams p;
  p.rolling_window = true;
  p.width_m = 4.0;
  p.height_m = 2.0;
  p.resolution_m = 0.1;
  cm::LayeredCostmap costmap(p);
  auto obstacles = std::make_shared<cm::ObstacleLayer>();
  costmap.addLayer(obstacles);
  costmap.addLayer(std::make_shared<cm::InflationLayer>(cm::InflationLayerParams{}, robot()));
  obstacles->addObservation(pointFrom({0.0, 0.0}, {1.55, 0.75}));
  costmap.update(0.0, 0.0);
  const cm::Costmap& m = costmap.costmap();
  ASSERT_EQ(m.width(), 40U);
  ASSERT_EQ(m.height(), 20U);
  EXPECT_EQ(m.cost(35, 17), cm::kLethalObstacle);
  EXPECT_EQ(m.cost(33, 17), cm::kInscribedInflatedObstacle);  // 0.2 m <= 0.285 m
  EXPECT_EQ(m.cost(35, 13), static_cast<int>(252 * std::exp(-3.0 * (0.4 - 0.285))));
  EXPECT_EQ(m.cost(28, 17), cm::kFreeSpace);  // 0.7 m: beyond the radius
}

TEST(LayeredCostmap, ParamsValidate) {
  EXPECT_TRUE(cm::LayeredCostmapParams{}.validate().empty());
  cm::LayeredCostmapParams p;
  p.width_m = 0.01;
  EXPECT_FALSE(p.validate().empty());
  p = {};
  p.resolution_m = -0.05;
  EXPECT_FALSE(p.validate().empty());
  EXPECT_THROW(cm::LayeredCostmap{p}, std::invalid_argument);
}
