// The costmap type: cost values, the nav_msgs translation, geometry, boxes, reframing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amr/costmap/costmap.hpp"

namespace cm = amr::costmap;

TEST(CostValues, AreCostmap2dValues) {
  EXPECT_EQ(cm::kFreeSpace, 0);
  EXPECT_EQ(cm::kInscribedInflatedObstacle, 253);
  EXPECT_EQ(cm::kLethalObstacle, 254);
  EXPECT_EQ(cm::kNoInformation, 255);
}

// Nav2's Costmap2DPublisher table: 0, 1..252 -> 1 + 97 (c - 1) / 251 in integers, 99, 100, -1.
TEST(CostValues, OccupancyTranslationIsNav2Table) {
  EXPECT_EQ(cm::toOccupancyValue(0), 0);
  EXPECT_EQ(cm::toOccupancyValue(1), 1);
  EXPECT_EQ(cm::toOccupancyValue(127), 49);  // 1 + 12222 / 251 = 1 + 48
  EXPECT_EQ(cm::toOccupancyValue(252), 98);
  EXPECT_EQ(cm::toOccupancyValue(253), 99);
  EXPECT_EQ(cm::toOccupancyValue(254), 100);
  EXPECT_EQ(cm::toOccupancyValue(255), -1);
  for (int c = 1; c <= 252; ++c) {
    EXPECT_EQ(cm::toOccupancyValue(static_cast<std::uint8_t>(c)), 1 + (97 * (c - 1)) / 251) << c;
  }
}

TEST(Costmap, GeometryNonSquare) {
  cm::CostmapGeometry g;
  g.resolution_m = 0.1;
  g.origin_x_m = -1.0;
  g.origin_y_m = 2.0;
  g.width = 7;
  g.height = 3;
  cm::Costmap map(g, cm::kNoInformation);
  EXPECT_EQ(map.data().size(), 21U);
  EXPECT_EQ(map.cost(6, 2), cm::kNoInformation);
  const auto c = map.worldToCell(-0.35, 2.25);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->x, 6);
  EXPECT_EQ(c->y, 2);
  EXPECT_FALSE(map.worldToCell(-0.29, 2.25).has_value());  // x beyond the 7th column
  EXPECT_FALSE(map.worldToCell(-0.5, 2.31).has_value());   // y beyond the 3rd row
  EXPECT_FALSE(map.worldToCell(-1.01, 2.0).has_value());
  EXPECT_FALSE(map.worldToCell(std::nan(""), 2.0).has_value());
  const Eigen::Vector2d centre = map.cellCentre(6, 2);
  EXPECT_NEAR(centre.x(), -0.35, 1e-12);
  EXPECT_NEAR(centre.y(), 2.25, 1e-12);
  EXPECT_EQ(map.fullBox(), cm::CellBox::of(0, 0, 6, 2));
  EXPECT_TRUE(g.validate().empty());
  g.resolution_m = 0.0;
  EXPECT_FALSE(g.validate().empty());
}

TEST(Costmap, OccupancyGridAndUpdateOfABox) {
  cm::CostmapGeometry g;
  g.resolution_m = 0.05;
  g.origin_x_m = 1.5;
  g.origin_y_m = -0.5;
  g.width = 5;
  g.height = 3;
  cm::Costmap map(g, cm::kFreeSpace);
  map.setCost(4, 0, cm::kLethalObstacle);
  map.setCost(1, 2, cm::kNoInformation);
  map.setCost(2, 1, 128);
  const auto grid = cm::toOccupancyGrid(map);
  EXPECT_EQ(grid.width, 5U);
  EXPECT_EQ(grid.height, 3U);
  EXPECT_DOUBLE_EQ(grid.origin.x, 1.5);
  EXPECT_DOUBLE_EQ(grid.origin.y, -0.5);
  EXPECT_DOUBLE_EQ(grid.resolution_m, 0.05);
  ASSERT_EQ(grid.data.size(), 15U);
  EXPECT_EQ(grid.data[4], 100);  // row 0, column 4
  EXPECT_EQ(grid.data[2 * 5 + 1], -1);
  EXPECT_EQ(grid.data[5 + 2], 1 + (97 * 127) / 251);
  EXPECT_EQ(grid.data[0], 0);

  cm::OccupancyGridUpdate up;
  cm::toOccupancyGridUpdate(map, cm::CellBox::of(1, 1, 9, 9), up);  // clipped to the map
  EXPECT_EQ(up.x, 1U);
  EXPECT_EQ(up.y, 1U);
  EXPECT_EQ(up.width, 4U);
  EXPECT_EQ(up.height, 2U);
  ASSERT_EQ(up.data.size(), 8U);
  EXPECT_EQ(up.data[1], grid.data[5 + 2]);  // (2, 1)
  EXPECT_EQ(up.data[4], -1);                // (1, 2)
  cm::toOccupancyGridUpdate(map, cm::CellBox{}, up);
  EXPECT_EQ(up.width, 0U);
  EXPECT_TRUE(up.data.empty());
}

TEST(CellBox, ExpandGrowClip) {
  cm::CellBox b;
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.width(), 0);
  EXPECT_TRUE(b.grown(3).empty());
  b.expand(4, 7);
  b.expand(2, 9);
  EXPECT_EQ(b, cm::CellBox::of(2, 7, 4, 9));
  EXPECT_EQ(b.width(), 3);
  EXPECT_EQ(b.height(), 3);
  EXPECT_EQ(b.grown(3), cm::CellBox::of(-1, 4, 7, 12));
  EXPECT_EQ(b.grown(3).clipped(6, 10), cm::CellBox::of(0, 4, 5, 9));
  EXPECT_TRUE(b.clipped(2, 10).empty());  // entirely right of a 2-wide grid
}

// Reframing keeps every cell that stays inside at the same world position.
TEST(Costmap, ReframeKeepsCellsAtTheirWorldPosition) {
  cm::CostmapGeometry g;
  g.resolution_m = 0.1;
  g.width = 6;
  g.height = 4;
  cm::Costmap map(g, cm::kFreeSpace);
  for (std::int64_t y = 0; y < 4; ++y) {
    for (std::int64_t x = 0; x < 6; ++x)
      map.setCost(x, y, static_cast<std::uint8_t>(10 * y + x));
  }
  cm::CostmapGeometry moved = g;
  moved.origin_x_m = 0.2;   // two cells right
  moved.origin_y_m = -0.1;  // one cell down
  moved.width = 5;
  map.reframe(moved);
  ASSERT_EQ(map.width(), 5U);
  for (std::int64_t y = 0; y < 4; ++y) {
    for (std::int64_t x = 0; x < 5; ++x) {
      const std::int64_t ox = x + 2;
      const std::int64_t oy = y - 1;
      const bool kept = ox < 6 && oy >= 0;
      EXPECT_EQ(map.cost(x, y), kept ? 10 * oy + ox : cm::kFreeSpace) << x << "," << y;
    }
  }
  moved.resolution_m = 0.05;  // another lattice: nothing kept
  map.setCost(0, 1, 77);
  map.reframe(moved);
  for (auto c : map.data())
    EXPECT_EQ(c, cm::kFreeSpace);
}
