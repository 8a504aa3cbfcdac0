// The inflation layer against costmap_2d's formula, computed here independently cell by cell
// (brute-force nearest lethal cell), and the footprint radii.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "amr/costmap/footprint.hpp"
#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/static_layer.hpp"
#include "amr/robot_model/footprint.hpp"

namespace cm = amr::costmap;

namespace {

const std::string kShipped = std::string(AMR_SOURCE_DIR) + "/config/robot/scout_mini.urdf";

std::vector<Eigen::Vector2d> rectangle(double half_x, double half_y) {
  return {{-half_x, -half_y}, {half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}};
}

// costmap_2d InflationLayer::computeCost, written out again.
int nav2Cost(double distance_cells, double resolution, double inscribed, double scaling) {
  if (distance_cells == 0.0) return 254;
  if (distance_cells * resolution <= inscribed) return 253;
  const double factor = std::exp(-1.0 * scaling * (distance_cells * resolution - inscribed));
  return static_cast<unsigned char>(252 * factor);
}

struct Case {
  double resolution = 0.05;
  double inflation_radius = 0.55;
  double scaling = 3.0;
  double inscribed_half = 0.285;  // footprint half width (the inscribed radius)
};

// The expected master: every cell of `base` (static costs) raised to the inflated cost of its
// nearest lethal cell within the inflation radius (ceil(radius / res) cells), unknown cells only
// by costs >= 253, as costmap_2d.
std::vector<int> expected(const amr::maps::OccupancyGrid& map, const Case& c) {
  const auto w = static_cast<std::int64_t>(map.width);
  const auto h = static_cast<std::int64_t>(map.height);
  const auto cells = static_cast<std::int64_t>(std::ceil(c.inflation_radius / c.resolution - 1e-9));
  std::vector<int> out(map.data.size());
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      const std::int8_t v = map.data[static_cast<std::size_t>(y * w + x)];
      int base = v < 0 ? 255 : (v >= 100 ? 254 : 0);
      double best = std::numeric_limits<double>::infinity();
      for (std::int64_t oy = 0; oy < h; ++oy) {
        for (std::int64_t ox = 0; ox < w; ++ox) {
          if (map.data[static_cast<std::size_t>(oy * w + ox)] < 100) continue;
          best =
              std::min(best, std::hypot(static_cast<double>(ox - x), static_cast<double>(oy - y)));
        }
      }
      if (best <= static_cast<double>(cells)) {
        const int cost = nav2Cost(best, c.resolution, c.inscribed_half, c.scaling);
        if (base == 255) {
          if (cost >= 253) base = cost;
        } else {
          base = std::max(base, cost);
        }
      }
      out[static_cast<std::size_t>(y * w + x)] = base;
    }
  }
  return out;
}

void checkCase(const amr::maps::OccupancyGrid& map, const Case& c) {
  cm::InflationLayerParams ip;
  ip.inflation_radius_m = c.inflation_radius;
  ip.cost_scaling_factor = c.scaling;
  auto inflation =
      std::make_shared<cm::InflationLayer>(ip, rectangle(c.inscribed_half + 0.1, c.inscribed_half));
  auto stat = std::make_shared<cm::StaticLayer>();
  cm::LayeredCostmap costmap(cm::LayeredCostmapParams{});
  costmap.addLayer(stat);
  costmap.addLayer(inflation);
  ASSERT_EQ(stat->setMap(map), cm::MapStatus::kAccepted);
  costmap.update(0.0, 0.0);
  const auto want = expected(map, c);
  const cm::Costmap& got = costmap.costmap();
  ASSERT_EQ(got.width(), map.width);
  int mismatches = 0;
  int inflated = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    if (got.data()[i] != want[i] && ++mismatches < 10) {
      ADD_FAILURE() << "cell " << i % map.width << "," << i / map.width << ": got "
                    << int{got.data()[i]} << ", costmap_2d " << want[i];
    }
    inflated += want[i] > 0 && want[i] < 253 ? 1 : 0;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(inflated, 100);  // the case exercises the exponential, not only 253/254
}

amr::maps::OccupancyGrid randomMap(std::uint32_t w, std::uint32_t h, double res, unsigned seed) {
  amr::maps::OccupancyGrid m;
  m.width = w;
  m.height = h;
  m.resolution_m = res;
  m.data.assign(static_cast<std::size_t>(w) * h, 0);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> ux(0, w - 1);
  std::uniform_int_distribution<std::uint32_t> uy(0, h - 1);
  for (int i = 0; i < 12; ++i)
    m.data[m.index(ux(rng), uy(rng))] = 100;  // isolated obstacles
  for (std::uint32_t x = 5; x < 25 && x < w; ++x)
    m.data[m.index(x, h / 2)] = 100;  // a wall
  m.data[m.index(0, 0)] = 100;        // corners
  m.data[m.index(w - 1, h - 1)] = 100;
  for (std::uint32_t y = 0; y < 6; ++y) {
    for (std::uint32_t x = w - 8; x < w - 2; ++x)
      m.data[m.index(x, y)] = -1;  // unknown patch
  }
  return m;
}

}  // namespace

TEST(Inflation, ComputeCostValues) {
  cm::InflationLayerParams p;  // 0.55 m, 3.0
  const cm::InflationLayer layer(p, rectangle(0.4, 0.3));
  ASSERT_DOUBLE_EQ(layer.radii().inscribed_m, 0.3);
  EXPECT_EQ(layer.inflationRadiusCells(), 11);  // 0.55 / 0.05, not 12 by rounding
  EXPECT_EQ(layer.computeCost(0.0), cm::kLethalObstacle);
  EXPECT_EQ(layer.computeCost(1.0), cm::kInscribedInflatedObstacle);
  EXPECT_EQ(layer.computeCost(5.0), cm::kInscribedInflatedObstacle);  // 0.25 m <= inscribed
  // 6 * 0.05 is 0.30000000000000004 in doubles: above the inscribed radius, as in costmap_2d.
  EXPECT_EQ(layer.computeCost(6.0), 251);
  // 7 cells = 0.35 m: 252 * exp(-3 * 0.05) = 216.9 -> 216 (truncated as costmap_2d).
  EXPECT_EQ(layer.computeCost(7.0), 216);
  EXPECT_EQ(layer.computeCost(11.0), static_cast<int>(252 * std::exp(-3.0 * 0.25)));  // 119
}

TEST(Inflation, CellByCellAgainstCostmap2dFormula) {
  checkCase(randomMap(61, 43, 0.05, 1), Case{});
  checkCase(randomMap(37, 70, 0.05, 2), Case{0.05, 1.0, 10.0, 0.2});
  checkCase(randomMap(50, 30, 0.1, 3), Case{0.1, 0.8, 2.0, 0.25});
  checkCase(randomMap(45, 45, 0.05, 4), Case{0.05, 0.53, 5.0, 0.1});
}

TEST(Inflation, ParamsValidate) {
  cm::InflationLayerParams p;
  EXPECT_TRUE(p.validate().empty());
  p.cost_scaling_factor = 0.0;
  EXPECT_FALSE(p.validate().empty());
  EXPECT_THROW(cm::InflationLayer(p, rectangle(0.3, 0.2)), std::invalid_argument);
  EXPECT_THROW(cm::InflationLayer(cm::InflationLayerParams{}, {{0.0, 0.0}, {1.0, 0.0}}),
               std::invalid_argument);
}

TEST(Footprint, RadiiOfPolygons) {
  const auto r = cm::footprintRadii(rectangle(0.4, 0.3));
  EXPECT_DOUBLE_EQ(r.inscribed_m, 0.3);
  EXPECT_DOUBLE_EQ(r.circumscribed_m, 0.5);
  // Off-centre triangle: nearest edge is y = -0.1, farthest vertex (2, -0.1).
  const auto t = cm::footprintRadii({{-1.0, -0.1}, {2.0, -0.1}, {0.0, 1.0}});
  EXPECT_DOUBLE_EQ(t.inscribed_m, 0.1);
  EXPECT_DOUBLE_EQ(t.circumscribed_m, std::hypot(2.0, 0.1));
}

// The shipped robot: every collision shape (x +-0.371 m by the lidars, y +-0.285 m by the
// wheels), and the chassis box alone.
TEST(Footprint, RadiiFromTheShippedUrdf) {
  const auto model = amr::robot_model::loadUrdfFile(kShipped);
  const auto all = cm::footprintRadii(amr::robot_model::footprintPolygon(model));
  EXPECT_NEAR(all.inscribed_m, 0.285, 1e-12);
  EXPECT_NEAR(all.circumscribed_m, std::hypot(0.371, 0.285), 1e-12);
  amr::robot_model::FootprintParams chassis;
  chassis.links = {"base_link"};
  const auto box = cm::footprintRadii(amr::robot_model::footprintPolygon(model, chassis));
  EXPECT_NEAR(box.inscribed_m, 0.205, 1e-12);
  EXPECT_NEAR(box.circumscribed_m, std::hypot(0.306, 0.205), 1e-12);
  const cm::InflationLayer layer(cm::InflationLayerParams{},
                                 amr::robot_model::footprintPolygon(model));
  EXPECT_NEAR(layer.radii().inscribed_m, 0.285, 1e-12);
}
