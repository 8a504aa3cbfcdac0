// The shipped config/maps/office map: the committed files are exactly what the generator writes,
// rooms are closed except for their doors, and the 0.58 m-wide robot fits through every door.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "amr/maps/map_io.hpp"
#include "office_layout.hpp"
#include "test_util.hpp"

namespace amr::maps {
namespace {

namespace fs = std::filesystem;

fs::path officeBase() {
  return fs::path(AMR_SOURCE_DIR) / "config" / "maps" / "office";
}

std::vector<char> fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::int8_t valueAt(const OccupancyGrid& g, double x, double y) {
  const auto c = g.worldToCell(x, y);
  EXPECT_TRUE(c) << x << ", " << y;
  return c ? g.at(c->x, c->y) : std::int8_t{-2};
}

// Cells reachable from (x, y) through cells for which `passable(index)` holds (4-connected).
std::vector<bool> reachable(const OccupancyGrid& g, double x, double y,
                            const std::vector<bool>& passable) {
  std::vector<bool> seen(g.data.size(), false);
  const auto start = g.worldToCell(x, y);
  if (!start || !passable[g.index(start->x, start->y)]) return seen;
  std::deque<CellIndex> queue{*start};
  seen[g.index(start->x, start->y)] = true;
  while (!queue.empty()) {
    const CellIndex c = queue.front();
    queue.pop_front();
    const std::int64_t dx[] = {1, -1, 0, 0};
    const std::int64_t dy[] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const std::int64_t nx = c.x + dx[k];
      const std::int64_t ny = c.y + dy[k];
      if (!g.inBounds(nx, ny)) continue;
      const std::size_t i = g.index(static_cast<std::uint32_t>(nx), static_cast<std::uint32_t>(ny));
      if (seen[i] || !passable[i]) continue;
      seen[i] = true;
      queue.push_back({static_cast<std::uint32_t>(nx), static_cast<std::uint32_t>(ny)});
    }
  }
  return seen;
}

std::vector<bool> freeCells(const OccupancyGrid& g) {
  std::vector<bool> out(g.data.size());
  for (std::size_t i = 0; i < g.data.size(); ++i)
    out[i] = g.data[i] == OccupancyGrid::kFree;
  return out;
}

// Free cells whose centre is at least `clearance_m` from the centre of every non-free cell:
// where the centre of a disc of that radius may go.
std::vector<bool> clearCells(const OccupancyGrid& g, double clearance_m) {
  const auto r = static_cast<std::int64_t>(std::ceil(clearance_m / g.resolution_m));
  const double r2 = std::pow(clearance_m / g.resolution_m, 2);
  std::vector<bool> out(g.data.size(), false);
  for (std::uint32_t y = 0; y < g.height; ++y) {
    for (std::uint32_t x = 0; x < g.width; ++x) {
      bool clear = g.at(x, y) == OccupancyGrid::kFree;
      for (std::int64_t dy = -r; clear && dy <= r; ++dy) {
        for (std::int64_t dx = -r; clear && dx <= r; ++dx) {
          if (static_cast<double>(dx * dx + dy * dy) >= r2) continue;
          const std::int64_t nx = x + dx;
          const std::int64_t ny = y + dy;
          clear = g.inBounds(nx, ny) &&
                  g.at(static_cast<std::uint32_t>(nx), static_cast<std::uint32_t>(ny)) ==
                      OccupancyGrid::kFree;
        }
      }
      out[g.index(x, y)] = clear;
    }
  }
  return out;
}

bool inRect(const OccupancyGrid& g, std::size_t i, const office::Rect& r) {
  const Point2 p =
      g.cellToWorld(static_cast<std::int64_t>(i % g.width), static_cast<std::int64_t>(i / g.width));
  return p.x >= r.x0 && p.x < r.x1 && p.y >= r.y0 && p.y < r.y1;
}

// A free point well inside each room, away from its furniture (order of office::kRooms).
constexpr Point2 kRoomPoints[] = {{3.0, 5.0},  {9.5, 7.2},  {9.0, 2.5},   {17.2, 7.2},
                                  {24.5, 7.0}, {4.0, 14.0}, {12.0, 14.1}, {20.0, 11.5}};

class OfficeMap : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    grid_ = new OccupancyGrid(loadMap(officeBase().string() + ".yaml"));
  }
  static void TearDownTestSuite() {
    delete grid_;
    grid_ = nullptr;
  }
  static inline OccupancyGrid* grid_ = nullptr;
};

TEST_F(OfficeMap, LoadsWithExpectedGeometry) {
  const MapMetadata meta = loadMapYaml(officeBase().string() + ".yaml");
  EXPECT_EQ(meta.mode, MapMode::kTrinary);
  EXPECT_FALSE(meta.negate);
  EXPECT_EQ(meta.image_path.filename(), "office.pgm");
  EXPECT_DOUBLE_EQ(meta.occupied_thresh, 0.65);
  EXPECT_DOUBLE_EQ(meta.free_thresh, 0.196);
  EXPECT_EQ(grid_->width, 600u);  // 30 m x 20 m at 0.05 m
  EXPECT_EQ(grid_->height, 400u);
  EXPECT_DOUBLE_EQ(grid_->resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(grid_->origin.x, -1.0);
  EXPECT_DOUBLE_EQ(grid_->origin.y, -1.0);
  EXPECT_DOUBLE_EQ(grid_->origin.yaw, 0.0);
}

class OfficeGenerator : public testing::TempDirTest {};

TEST_F(OfficeGenerator, RegeneratingGivesTheCommittedBytes) {
  const SavedMapFiles files = saveMap(office::buildGrid(), dir_ / "office", office::saveParams());
  const std::string stale =
      "config/maps/office.* is stale: rerun amr_make_office config/maps/office";
  const auto yaml = fileBytes(files.yaml_path);
  const auto pgm = fileBytes(files.image_path);
  ASSERT_GT(pgm.size(), 600u * 400u);
  EXPECT_TRUE(yaml == fileBytes(officeBase().string() + ".yaml")) << stale;
  EXPECT_TRUE(pgm == fileBytes(officeBase().string() + ".pgm")) << stale;
}

TEST_F(OfficeMap, HasTheThreeKindsOfCells) {
  const auto count = [&](std::int8_t v) {
    return std::count(grid_->data.begin(), grid_->data.end(), v);
  };
  EXPECT_EQ(count(OccupancyGrid::kFree) + count(OccupancyGrid::kOccupied) +
                count(OccupancyGrid::kUnknown),
            static_cast<std::ptrdiff_t>(grid_->data.size()));
  EXPECT_GT(count(OccupancyGrid::kFree), 150000);  // most of the 28 m x 18 m inside
  EXPECT_GT(count(OccupancyGrid::kOccupied), 10000);
  EXPECT_GT(count(OccupancyGrid::kUnknown), 20000);  // the margin and the machine enclosure
  EXPECT_EQ(valueAt(*grid_, -0.5, 9.0), OccupancyGrid::kUnknown);     // outside, west
  EXPECT_EQ(valueAt(*grid_, 22.7, 16.5), OccupancyGrid::kUnknown);    // inside the enclosure
  EXPECT_EQ(valueAt(*grid_, 21.55, 16.5), OccupancyGrid::kOccupied);  // its shell
}

TEST_F(OfficeMap, CorridorsAreFreeAndTheOuterWallIsClosed) {
  for (double x = 0.025; x < 28.0; x += 0.05) {
    for (double y = 8.025; y < 10.0; y += 0.05)
      ASSERT_EQ(valueAt(*grid_, x, y), OccupancyGrid::kFree) << x << ", " << y;
  }
  for (double x = 13.025; x < 15.0; x += 0.05) {
    for (double y = 0.025; y < 8.0; y += 0.05)
      ASSERT_EQ(valueAt(*grid_, x, y), OccupancyGrid::kFree) << x << ", " << y;
  }
  for (double x = -0.125; x < 28.15; x += 0.05) {
    ASSERT_EQ(valueAt(*grid_, x, -0.075), OccupancyGrid::kOccupied) << x;
    ASSERT_EQ(valueAt(*grid_, x, 18.075), OccupancyGrid::kOccupied) << x;
  }
  for (double y = -0.125; y < 18.15; y += 0.05) {
    ASSERT_EQ(valueAt(*grid_, -0.075, y), OccupancyGrid::kOccupied) << y;
    ASSERT_EQ(valueAt(*grid_, 28.075, y), OccupancyGrid::kOccupied) << y;
  }
}

TEST_F(OfficeMap, EveryFreeCellIsReachableFromTheCorridor) {
  const auto free = freeCells(*grid_);
  const auto seen = reachable(*grid_, 1.0, 9.0, free);
  for (std::size_t i = 0; i < free.size(); ++i)
    ASSERT_EQ(seen[i], free[i]) << "cell " << i % grid_->width << ", " << i / grid_->width;
}

TEST_F(OfficeMap, RoomsAreClosedExceptForTheirDoors) {
  // Shut every door: the free space reachable from inside a room is that room and nothing else.
  OccupancyGrid shut = *grid_;
  for (const office::Rect& d : office::kDoors) {
    for (std::size_t i = 0; i < shut.data.size(); ++i) {
      if (inRect(shut, i, d)) shut.data[i] = OccupancyGrid::kOccupied;
    }
  }
  const auto free = freeCells(shut);
  ASSERT_EQ(std::size(kRoomPoints), std::size(office::kRooms));
  for (std::size_t r = 0; r < std::size(office::kRooms); ++r) {
    const auto seen = reachable(shut, kRoomPoints[r].x, kRoomPoints[r].y, free);
    const auto cells = std::count(seen.begin(), seen.end(), true);
    EXPECT_GT(cells, 1000) << "room " << r;
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (seen[i]) {
        ASSERT_TRUE(inRect(shut, i, office::kRooms[r]))
            << "room " << r << " leaks at cell " << i % shut.width << ", " << i / shut.width;
      }
    }
  }
}

TEST_F(OfficeMap, TheRobotFitsThroughEveryDoorIntoEveryRoom) {
  // A disc of the robot's half width (0.58 m / 2) plus 1 cm: its centre reaches every room.
  const auto clear = clearCells(*grid_, 0.30);
  const auto seen = reachable(*grid_, 1.0, 9.0, clear);
  for (std::size_t r = 0; r < std::size(kRoomPoints); ++r) {
    const auto c = grid_->worldToCell(kRoomPoints[r].x, kRoomPoints[r].y);
    ASSERT_TRUE(c);
    EXPECT_TRUE(seen[grid_->index(c->x, c->y)]) << "room " << r;
  }
  // Each door itself, at its centre.
  for (const office::Rect& d : office::kDoors) {
    const auto c = grid_->worldToCell(0.5 * (d.x0 + d.x1), 0.5 * (d.y0 + d.y1));
    ASSERT_TRUE(c);
    EXPECT_TRUE(seen[grid_->index(c->x, c->y)]) << d.x0 << ", " << d.y0;
    EXPECT_GE(std::max(d.x1 - d.x0, d.y1 - d.y0), 0.9 - 1e-9);
  }
  // The test can fail: a disc 0.5 m in radius does not fit through the 0.9 m door S1 <-> S3.
  const auto wide = clearCells(*grid_, 0.5);
  const auto c = grid_->worldToCell(6.075, 1.45);
  EXPECT_FALSE(wide[grid_->index(c->x, c->y)]);
}

}  // namespace
}  // namespace amr::maps
