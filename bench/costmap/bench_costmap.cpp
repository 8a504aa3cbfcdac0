// amr_bench_costmap: one costmap update as amr_costmap runs it per fused scan.
// - Global (frame map, the cim_lab map 620 x 300 cells at 0.05 m): static + obstacle + inflation
//   layers; a 360-beam scan (12 m) from the corridor, ray-cast in the map. /0: the same scan
//   again (ray tracing, nothing changes); /1: a 0.4 m box appears 1.5 m ahead, then goes, every
//   other update (ray tracing, marking, inflation and the update box); full: a whole-map
//   recomputation (a new map size).
// - Local: the 6 m x 6 m window at 0.05 m, obstacle + inflation, the robot 0.05 m further along
//   the corridor each update, so the window moves every time (a full window recomputation).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/costmap/static_layer.hpp"
#include "amr/grid/raycast.hpp"
#include "amr/maps/map_io.hpp"
#include "amr/robot_model/footprint.hpp"

namespace {

namespace cm = amr::costmap;

const amr::maps::OccupancyGrid& cimLab() {
  static const amr::maps::OccupancyGrid map =
      amr::maps::loadMap(std::string(AMR_SOURCE_DIR) + "/config/maps/cim_lab.yaml");
  return map;
}

std::vector<Eigen::Vector2d> footprint() {
  static const auto polygon = amr::robot_model::footprintPolygon(amr::robot_model::loadUrdfFile(
      std::string(AMR_SOURCE_DIR) + "/config/robot/scout_mini.urdf"));
  return polygon;
}

// 360 beams from `pose` in `map`, 12 m, +inf without a hit.
amr::geometry::LaserScanData castScan(const amr::maps::OccupancyGrid& map,
                                      const amr::geometry::Pose2& pose) {
  amr::grid::GridGeometry g;
  g.resolution_m = map.resolution_m;
  g.origin_x_m = map.origin.x;
  g.origin_y_m = map.origin.y;
  g.size = {map.width, map.height};
  amr::geometry::LaserScanData scan;
  scan.angle_increment_rad = 2.0 * std::numbers::pi / 360.0;
  scan.angle_min_rad = -std::numbers::pi + scan.angle_increment_rad / 2.0;
  scan.range_min_m = 0.15;
  scan.range_max_m = 12.0;
  for (int i = 0; i < 360; ++i) {
    const double a = pose.yaw + scan.angle_min_rad + i * scan.angle_increment_rad;
    const auto hit =
        amr::grid::firstHitRay(g, pose.translation(), {std::cos(a), std::sin(a)}, scan.range_max_m,
                               [&](const amr::grid::Cell& c) {
                                 return map.data[map.index(static_cast<std::uint32_t>(c.x),
                                                           static_cast<std::uint32_t>(c.y))] >= 65;
                               });
    scan.ranges_m.push_back(hit ? static_cast<float>(hit->t_enter)
                                : std::numeric_limits<float>::infinity());
  }
  return scan;
}

cm::Observation observationOf(const amr::geometry::LaserScanData& scan,
                              const amr::geometry::Pose2& pose) {
  cm::Observation obs;
  cm::appendScan(scan, pose, 0.2, obs);
  return obs;
}

struct Global {
  std::shared_ptr<cm::StaticLayer> stat = std::make_shared<cm::StaticLayer>();
  std::shared_ptr<cm::ObstacleLayer> obstacles;
  cm::LayeredCostmap costmap{cm::LayeredCostmapParams{}};
  Global() {
    cm::ObstacleLayerParams op;
    op.obstacle_max_range_m = 10.0;
    op.raytrace_max_range_m = 12.0;
    obstacles = std::make_shared<cm::ObstacleLayer>(op);
    costmap.addLayer(stat);
    costmap.addLayer(obstacles);
    costmap.addLayer(std::make_shared<cm::InflationLayer>(cm::InflationLayerParams{}, footprint()));
    stat->setMap(cimLab());
    costmap.update(0.0, 0.0);
  }
};

void BM_GlobalUpdate(benchmark::State& state) {
  const amr::geometry::Pose2 robot{4.0, 0.0, 0.0};
  auto with_box = cimLab();
  for (double y = -0.2; y < 0.2; y += 0.05) {
    for (double x = 5.3; x < 5.7; x += 0.05) {
      const auto c = with_box.worldToCell(x, y);
      if (c) with_box.at(c->x, c->y) = 100;
    }
  }
  const cm::Observation empty = observationOf(castScan(cimLab(), robot), robot);
  const cm::Observation box = observationOf(castScan(with_box, robot), robot);
  Global g;
  g.obstacles->addObservation(empty);
  g.costmap.update(robot.x, robot.y);
  const bool toggle = state.range(0) != 0;
  bool present = false;
  double changed_cells = 0.0;
  for (auto _ : state) {
    present = toggle && !present;
    g.obstacles->addObservation(present ? box : empty);
    const auto r = g.costmap.update(robot.x, robot.y);
    changed_cells += static_cast<double>(r.changed.width() * r.changed.height());
    benchmark::DoNotOptimize(r);
  }
  state.counters["update_box_cells"] = changed_cells / static_cast<double>(state.iterations());
  state.counters["map_cells"] = static_cast<double>(cimLab().data.size());
}
BENCHMARK(BM_GlobalUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_GlobalFullRecompute(benchmark::State& state) {
  const amr::geometry::Pose2 robot{4.0, 0.0, 0.0};
  const cm::Observation scan = observationOf(castScan(cimLab(), robot), robot);
  auto shifted = cimLab();
  shifted.origin.x += shifted.resolution_m;  // another geometry: everything is recomputed
  Global g;
  bool flip = false;
  for (auto _ : state) {
    flip = !flip;
    g.stat->setMap(flip ? shifted : cimLab());
    g.obstacles->addObservation(scan);
    benchmark::DoNotOptimize(g.costmap.update(robot.x, robot.y));
  }
}
BENCHMARK(BM_GlobalFullRecompute)->Unit(benchmark::kMillisecond);

void BM_LocalWindowUpdate(benchmark::State& state) {
  std::vector<amr::geometry::Pose2> poses;
  std::vector<cm::Observation> scans;
  for (int i = 0; i < 100; ++i) {
    poses.push_back({1.0 + 0.05 * i, 0.0, 0.0});
    scans.push_back(observationOf(castScan(cimLab(), poses.back()), poses.back()));
  }
  cm::LayeredCostmapParams p;
  p.rolling_window = true;  // 6 m x 6 m at 0.05 m
  cm::LayeredCostmap costmap(p);
  auto obstacles = std::make_shared<cm::ObstacleLayer>();  // 2.5 m marking, 3.0 m clearing
  costmap.addLayer(obstacles);
  costmap.addLayer(std::make_shared<cm::InflationLayer>(cm::InflationLayerParams{}, footprint()));
  std::size_t i = 0;
  for (auto _ : state) {
    obstacles->addObservation(scans[i]);
    benchmark::DoNotOptimize(costmap.update(poses[i].x, poses[i].y));
    i = (i + 1) % poses.size();
  }
  state.counters["window_cells"] = static_cast<double>(costmap.costmap().data().size());
}
BENCHMARK(BM_LocalWindowUpdate)->Unit(benchmark::kMicrosecond);

}  // namespace
