// The static and obstacle layers on hand-built grids.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/costmap/static_layer.hpp"

namespace cm = amr::costmap;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

amr::maps::OccupancyGrid makeMap(std::uint32_t w, std::uint32_t h, double res, double ox, double oy,
                                 std::int8_t value = 0) {
  amr::maps::OccupancyGrid m;
  m.width = w;
  m.height = h;
  m.resolution_m = res;
  m.origin = {ox, oy, 0.0};
  m.data.assign(static_cast<std::size_t>(w) * h, value);
  return m;
}

// A global costmap of w x h cells at res with the one layer given, origin at (ox, oy).
cm::LayeredCostmap globalWith(std::shared_ptr<cm::Layer> layer, double w_m, double h_m, double res,
                              double ox, double oy) {
  cm::LayeredCostmapParams p;
  p.resolution_m = res;
  p.width_m = w_m;
  p.height_m = h_m;
  p.origin_x_m = ox;
  p.origin_y_m = oy;
  cm::LayeredCostmap costmap(p);
  costmap.addLayer(std::move(layer));
  return costmap;
}

}  // namespace

TEST(StaticLayer, TranslatesAsCostmap2d) {
  cm::StaticLayerParams p;
  p.lethal_threshold = 65;
  const cm::StaticLayer layer(p);
  EXPECT_EQ(layer.interpretValue(-1), cm::kNoInformation);
  EXPECT_EQ(layer.interpretValue(0), cm::kFreeSpace);
  EXPECT_EQ(layer.interpretValue(64), cm::kFreeSpace);  // trinary: below the threshold is free
  EXPECT_EQ(layer.interpretValue(65), cm::kLethalObstacle);
  EXPECT_EQ(layer.interpretValue(100), cm::kLethalObstacle);

  p.track_unknown_space = false;
  EXPECT_EQ(cm::StaticLayer(p).interpretValue(-1), cm::kFreeSpace);

  p = {};
  p.trinary_costmap = false;  // Nav2: value / lethal_threshold * 254, truncated
  const cm::StaticLayer scaled(p);
  EXPECT_EQ(scaled.interpretValue(50), 127);
  EXPECT_EQ(scaled.interpretValue(33), static_cast<std::uint8_t>(0.33 * 254));
  EXPECT_EQ(scaled.interpretValue(100), cm::kLethalObstacle);

  p.lethal_threshold = 0;
  EXPECT_THROW(cm::StaticLayer{p}, std::invalid_argument);
}

// The master takes the map's geometry (non-square) and its translated values; a republished map
// with one changed cell updates only that cell.
TEST(StaticLayer, GlobalCostmapTakesTheMapAndUpdatesOnlyChangedCells) {
  auto layer = std::make_shared<cm::StaticLayer>();
  auto costmap = globalWith(layer, 1.0, 1.0, 0.1, 0.0, 0.0);
  auto map = makeMap(40, 25, 0.05, -1.5, -7.0);
  map.data[map.index(3, 4)] = 100;
  map.data[map.index(10, 20)] = -1;
  ASSERT_EQ(layer->setMap(map), cm::MapStatus::kAccepted);
  const auto first = costmap.update(0.0, 0.0);
  EXPECT_TRUE(first.geometry_changed);
  const cm::Costmap& master = costmap.costmap();
  EXPECT_EQ(master.width(), 40U);
  EXPECT_EQ(master.height(), 25U);
  EXPECT_DOUBLE_EQ(master.resolution(), 0.05);
  EXPECT_DOUBLE_EQ(master.geometry().origin_x_m, -1.5);
  EXPECT_DOUBLE_EQ(master.geometry().origin_y_m, -7.0);
  for (std::uint32_t y = 0; y < 25; ++y) {
    for (std::uint32_t x = 0; x < 40; ++x) {
      const std::uint8_t expected = (x == 3 && y == 4)     ? cm::kLethalObstacle
                                    : (x == 10 && y == 20) ? cm::kNoInformation
                                                           : cm::kFreeSpace;
      ASSERT_EQ(master.cost(x, y), expected) << x << "," << y;
    }
  }
  // The same map again: nothing to do.
  ASSERT_EQ(layer->setMap(map), cm::MapStatus::kAccepted);
  auto again = costmap.update(0.0, 0.0);
  EXPECT_FALSE(again.geometry_changed);
  EXPECT_TRUE(again.updated.empty());
  EXPECT_TRUE(again.changed.empty());
  // One corner cell turns occupied.
  map.data[map.index(39, 24)] = 100;
  ASSERT_EQ(layer->setMap(map), cm::MapStatus::kAccepted);
  const auto corner = costmap.update(0.0, 0.0);
  EXPECT_FALSE(corner.geometry_changed);
  EXPECT_EQ(corner.changed, cm::CellBox::of(39, 24, 39, 24));
  EXPECT_EQ(master.cost(39, 24), cm::kLethalObstacle);
  // A larger map (SLAM grew it): new geometry, everything redone.
  auto grown = makeMap(50, 25, 0.05, -2.0, -7.0);
  ASSERT_EQ(layer->setMap(grown), cm::MapStatus::kAccepted);
  EXPECT_TRUE(costmap.update(0.0, 0.0).geometry_changed);
  EXPECT_EQ(costmap.costmap().width(), 50U);
}

TEST(StaticLayer, RefusesInvalidAndRotatedMaps) {
  cm::StaticLayer layer;
  auto map = makeMap(4, 3, 0.05, 0.0, 0.0);
  map.data.pop_back();
  EXPECT_EQ(layer.setMap(map), cm::MapStatus::kInvalid);
  map = makeMap(4, 3, 0.05, 0.0, 0.0);
  map.origin.yaw = 0.1;
  EXPECT_EQ(layer.setMap(map), cm::MapStatus::kRotated);
  EXPECT_FALSE(layer.hasMap());
}

// A return marks its cell and clears the cells before it; a later, longer ray through an old mark
// clears it; a shorter one does not reach it.
TEST(ObstacleLayer, MarksAndClearsAlongTheRay) {
  cm::ObstacleLayerParams p;
  p.track_unknown_space = true;  // cells never seen stay 255 in the layer
  auto layer = std::make_shared<cm::ObstacleLayer>(p);
  auto costmap = globalWith(layer, 2.0, 1.0, 0.1, 0.0, 0.0);  // 20 x 10 cells
  const auto row5 = [&](std::int64_t x) { return layer->grid().cost(x, 5); };
  cm::Observation obs;
  obs.origin_m = {0.05, 0.55};  // centre of cell (0, 5)
  obs.points = {{1.55F, 0.55F, 0.1F}};
  layer->addObservation(obs);
  costmap.update(0.0, 0.0);
  for (std::int64_t x = 0; x < 15; ++x)
    EXPECT_EQ(row5(x), cm::kFreeSpace) << x;
  EXPECT_EQ(row5(15), cm::kLethalObstacle);
  EXPECT_EQ(row5(16), cm::kNoInformation);
  EXPECT_EQ(layer->grid().cost(5, 4), cm::kNoInformation);  // off the ray
  EXPECT_EQ(costmap.costmap().cost(15, 5), cm::kLethalObstacle);
  EXPECT_EQ(costmap.costmap().cost(5, 4), cm::kFreeSpace);  // unknown layer cells leave the master

  obs.points = {{1.05F, 0.55F, 0.1F}};
  layer->addObservation(obs);
  costmap.update(0.0, 0.0);
  EXPECT_EQ(row5(10), cm::kLethalObstacle);
  EXPECT_EQ(row5(15), cm::kLethalObstacle);  // behind the new return: not cleared

  obs.points = {{1.85F, 0.55F, 0.1F}};
  layer->addObservation(obs);
  const auto r = costmap.update(0.0, 0.0);
  EXPECT_EQ(row5(10), cm::kFreeSpace);
  EXPECT_EQ(row5(15), cm::kFreeSpace);
  EXPECT_EQ(row5(18), cm::kLethalObstacle);
  EXPECT_EQ(costmap.costmap().cost(15, 5), cm::kFreeSpace);
  EXPECT_EQ(r.changed, cm::CellBox::of(10, 5, 18, 5));  // 10 and 15 cleared, 18 marked
  EXPECT_EQ(layer->counters().points_marked, 3U);
}

// Rays without information (NaN, -inf, a finite range out of bounds) never clear; a "+inf" ray
// clears up to the scan's range_max (here below the raytrace range).
TEST(ObstacleLayer, NoInformationNeverClearsInfinityClearsToRange) {
  cm::ObstacleLayerParams p;
  p.track_unknown_space = true;
  auto layer = std::make_shared<cm::ObstacleLayer>(p);
  auto costmap = globalWith(layer, 4.0, 4.0, 0.1, -2.0, -2.0);  // 40 x 40, sensor cell (20, 20)
  amr::geometry::LaserScanData scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = std::numbers::pi / 2.0;  // 0, 90, 180, 270 deg
  scan.range_min_m = 0.1;
  scan.range_max_m = 1.2;
  scan.ranges_m = {1.02F, 1.02F, 1.02F, 1.02F};
  const amr::geometry::Pose2 sensor{0.05, 0.05, 0.0};
  cm::Observation obs;
  cm::appendScan(scan, sensor, 0.2, obs);
  ASSERT_EQ(obs.points.size(), 4U);
  layer->addObservation(obs);
  costmap.update(0.0, 0.0);
  const cm::Costmap& g = layer->grid();
  ASSERT_EQ(g.cost(30, 20), cm::kLethalObstacle);
  ASSERT_EQ(g.cost(20, 30), cm::kLethalObstacle);
  ASSERT_EQ(g.cost(10, 20), cm::kLethalObstacle);
  ASSERT_EQ(g.cost(20, 10), cm::kLethalObstacle);

  scan.ranges_m = {kNaN, -kInf, kInf, 1.5F};  // 1.5 > range_max: out of bounds
  obs.clear();
  cm::appendScan(scan, sensor, 0.2, obs);
  EXPECT_TRUE(obs.points.empty());
  ASSERT_EQ(obs.free_rays.size(), 1U);
  layer->addObservation(obs);
  costmap.update(0.0, 0.0);
  EXPECT_EQ(g.cost(30, 20), cm::kLethalObstacle);  // NaN
  EXPECT_EQ(g.cost(31, 20), cm::kNoInformation);
  EXPECT_EQ(g.cost(20, 30), cm::kLethalObstacle);  // -inf
  EXPECT_EQ(g.cost(20, 10), cm::kLethalObstacle);  // out of bounds
  EXPECT_EQ(g.cost(20, 9), cm::kNoInformation);
  // +inf towards -x: cleared from the sensor to 1.2 m (x = -1.15, cell 8), no further.
  for (std::int64_t x = 8; x <= 20; ++x)
    EXPECT_EQ(g.cost(x, 20), cm::kFreeSpace) << x;
  EXPECT_EQ(g.cost(7, 20), cm::kNoInformation);
  EXPECT_EQ(layer->counters().free_rays, 1U);
}

// raytrace_max_range_m caps the clearing of "+inf" rays and of far returns; returns beyond
// obstacle_max_range_m clear but do not mark; returns outside the height band do nothing.
TEST(ObstacleLayer, RangesAndHeightBand) {
  cm::ObstacleLayerParams p;
  p.track_unknown_space = true;
  p.obstacle_max_range_m = 1.0;
  p.raytrace_max_range_m = 0.5;
  p.max_obstacle_height_m = 1.5;
  auto layer = std::make_shared<cm::ObstacleLayer>(p);
  auto costmap = globalWith(layer, 4.0, 4.0, 0.1, -2.0, -2.0);
  const cm::Costmap& g = layer->grid();
  cm::Observation obs;
  obs.origin_m = {0.05, 0.05};
  obs.points = {{-0.27F, 0.05F, 0.0F},  // cell (17, 20), 0.32 m
                {-0.87F, 0.05F, 0.0F},  // cell (11, 20), 0.92 m
                {0.05F, 0.95F, 0.0F},   // cell (20, 29), 0.90 m
                {0.05F, 1.35F, 0.0F},   // cell (20, 33), 1.30 m: beyond obstacle_max_range
                {0.85F, 0.05F, 2.0F}};  // above the band: ignored
  layer->addObservation(obs);
  costmap.update(0.0, 0.0);
  EXPECT_EQ(g.cost(17, 20), cm::kLethalObstacle);
  EXPECT_EQ(g.cost(11, 20), cm::kLethalObstacle);
  EXPECT_EQ(g.cost(20, 29), cm::kLethalObstacle);
  EXPECT_EQ(g.cost(20, 33), cm::kNoInformation);  // not marked
  EXPECT_EQ(g.cost(20, 24), cm::kFreeSpace);      // cleared towards it, up to 0.5 m
  EXPECT_EQ(g.cost(20, 26), cm::kNoInformation);  // beyond the raytrace range
  EXPECT_EQ(g.cost(24, 20), cm::kNoInformation);  // the ignored point cleared nothing
  EXPECT_EQ(layer->counters().points_out_of_range, 1U);
  EXPECT_EQ(layer->counters().points_out_of_band, 1U);

  obs.points.clear();
  obs.free_rays = {{{-1.0, 0.0}, std::numeric_limits<double>::infinity()}};
  layer->addObservation(obs);
  costmap.update(0.0, 0.0);
  EXPECT_EQ(g.cost(17, 20), cm::kFreeSpace);  // within 0.5 m: cleared
  EXPECT_EQ(g.cost(15, 20), cm::kFreeSpace);  // the cell holding 0.5 m (x = -0.45)
  EXPECT_EQ(g.cost(14, 20), cm::kNoInformation);
  EXPECT_EQ(g.cost(11, 20), cm::kLethalObstacle);  // beyond the raytrace range: kept

  obs.free_rays = {{{0.0, 0.0}, 1.0}, {{1.0, 0.0}, std::nan("")}};
  layer->addObservation(obs);
  costmap.update(0.0, 0.0);
  EXPECT_EQ(layer->counters().free_rays_invalid, 2U);
}

TEST(ObstacleLayer, ParamsValidate) {
  EXPECT_TRUE(cm::ObstacleLayerParams{}.validate().empty());
  cm::ObstacleLayerParams p;
  p.raytrace_max_range_m = -1.0;
  EXPECT_FALSE(p.validate().empty());
  p = {};
  p.min_obstacle_height_m = 3.0;
  EXPECT_FALSE(p.validate().empty());
  p = {};
  p.obstacle_min_range_m = 4.0;
  EXPECT_FALSE(p.validate().empty());
  EXPECT_THROW(cm::ObstacleLayer{p}, std::invalid_argument);
}

// appendScan places rays with the sensor's pose in the costmap frame and sorts them by meaning.
TEST(ObstacleLayer, AppendScanUsesTheSensorPose) {
  amr::geometry::LaserScanData scan;
  scan.angle_min_rad = -0.5;
  scan.angle_increment_rad = 0.5;
  scan.range_min_m = 0.2;
  scan.range_max_m = 8.0;
  scan.ranges_m = {kInf, 2.0F, 0.1F};  // +inf, a return, closer than range_min (no information)
  cm::Observation obs;
  cm::appendScan(scan, {1.0, 2.0, std::numbers::pi / 2.0}, 0.3, obs);
  EXPECT_DOUBLE_EQ(obs.origin_m.x(), 1.0);
  EXPECT_DOUBLE_EQ(obs.origin_m.y(), 2.0);
  ASSERT_EQ(obs.points.size(), 1U);  // the 0 rad ray points along +y of the frame
  EXPECT_NEAR(obs.points[0].x(), 1.0F, 1e-6F);
  EXPECT_NEAR(obs.points[0].y(), 4.0F, 1e-6F);
  EXPECT_FLOAT_EQ(obs.points[0].z(), 0.3F);
  ASSERT_EQ(obs.free_rays.size(), 1U);
  EXPECT_NEAR(obs.free_rays[0].direction.x(), std::cos(std::numbers::pi / 2.0 - 0.5), 1e-12);
  EXPECT_NEAR(obs.free_rays[0].direction.y(), std::sin(std::numbers::pi / 2.0 - 0.5), 1e-12);
  EXPECT_DOUBLE_EQ(obs.free_rays[0].range_m, 8.0);
}
