// The process test: amr_costmap (global) beside amr_simulator (cameras off),
// amr_robot_state_publisher, amr_scan_fusion and amr_mapping (localization on cim_lab, the
// initial pose from parameters), all on sim time. The scenario's box waits 27 m away (out of the
// lidars' range) and jumps 1.6 m ahead of the standing robot at t = 2 s: it is not in the map,
// so it reaches /global_costmap/costmap_updates as a box of cells that covers its footprint and
// is a small part of the map.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "costmap_probe.hpp"
#include "sim_graph.hpp"

namespace {

using namespace amr::test::costmap;

std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

// The box: 0.4 m square, centre (2.6, 0.3) once it appeared.
constexpr double kBoxX = 2.6, kBoxY = 0.3, kHalf = 0.2;
constexpr std::int64_t kAppearNs = 2'010'000'000;

std::string writeScenario() {
  std::string path = "/tmp/" + amr::test::unique("costmap_appearing") + ".yaml";
  std::ofstream f(path);
  f << "name: costmap_appearing\n"
    << "description: a box appears 1.6 m ahead of the robot at t = 2 s\n"
    << "map: " << source("config/maps/cim_lab.yaml") << "\n"
    << "seed: 1\ntime_limit_s: 600.0\n"
    << "start: {x: 1.0, y: 0.0, yaw: 0.0}\n"
    << "goals:\n  - {x: 27.0, y: 0.0, yaw: 0.0}\n"
    << "obstacles:\n"
    << "  - name: box\n"
    << "    shape: {type: box, size_x_m: 0.4, size_y_m: 0.4, height_m: 0.5}\n"
    << "    pose: {x: 28.0, y: 6.0}\n"
    << "    motion:\n"
    << "      type: keyframes\n"
    << "      loop: false\n"
    << "      keyframes:\n"
    << "        - {t_s: 0.0, x: 28.0, y: 6.0}\n"
    << "        - {t_s: 2.0, x: 28.0, y: 6.0}\n"
    << "        - {t_s: 2.01, x: " << kBoxX << ", y: " << kBoxY << "}\n";
  return path;
}

TEST(CostmapSim, AppearingObstacleIsASmallUpdateBox) {
  Probe probe("global_costmap");  // first: it chooses the domain the children inherit
  const std::string scenario = writeScenario();
  amr::test::SimGraphOptions graph_options;
  graph_options.scenario_file = scenario;
  graph_options.global_costmap = true;
  amr::test::SimGraph graph(graph_options);
  const auto output = [&] { return graph.output(); };
  const Grid& g = probe.global;
  ASSERT_TRUE(probe.spinUntil([&] { return g.fulls > 0; }, 30s)) << output();
  ASSERT_EQ(g.width, 620U);
  ASSERT_EQ(g.height, 300U);
  EXPECT_EQ(g.frame, "map");
  // The map has no box there: free in the first costmap.
  EXPECT_EQ(g.at(g.cellX(kBoxX), g.cellY(kBoxY)), 0);

  // An update whose box covers the four corners of the box's footprint, and its face lethal.
  const auto coversBox = [&](const Update& u) {
    for (const double dx : {-kHalf + 0.03, kHalf - 0.03})
      for (const double dy : {-kHalf + 0.03, kHalf - 0.03})
        if (!u.covers(g.cellX(kBoxX + dx), g.cellY(kBoxY + dy))) return false;
    return true;
  };
  // Updates of clouds taken before the box appeared (the first scans mark returns in front of
  // the map's walls, a large box around the robot) do not count.
  const auto found = [&] {
    for (const auto& u : g.updates)
      if (u.stamp_ns >= kAppearNs && coversBox(u)) return &u;
    return static_cast<const Update*>(nullptr);
  };
  ASSERT_TRUE(probe.spinUntil(
      [&] { return found() != nullptr || graph.simulator().wait(0ms).has_value(); }, 40s));
  ASSERT_NE(found(), nullptr) << g.updates.size() << " updates\n" << output();
  const Update u = *found();
  const std::size_t map_cells = static_cast<std::size_t>(g.width) * g.height;
  std::printf(
      "update box %u x %u cells at (%d, %d) at t = %.3f s, %.2f %% of the map; %zu updates, %zu "
      "full\n",
      u.width, u.height, u.x, u.y, static_cast<double>(u.stamp_ns) * 1e-9,
      100.0 * static_cast<double>(u.width * u.height) / static_cast<double>(map_cells),
      g.updates.size(), g.fulls);
  EXPECT_EQ(u.frame, "map");
  // Not the map: within what one cycle can change around the robot at (1, 0), the clearing
  // range (3 m) grown by the inflation radius (0.55 m) and a cell; the box may hold other
  // changes of the same cycle (lidar noise at the walls).
  constexpr double kReachM = 3.0 + 0.55 + 0.05;
  EXPECT_GE(u.x, g.cellX(1.0 - kReachM));
  EXPECT_LE(u.x + static_cast<std::int64_t>(u.width) - 1, g.cellX(1.0 + kReachM));
  EXPECT_GE(u.y, g.cellY(-kReachM));
  EXPECT_LE(u.y + static_cast<std::int64_t>(u.height) - 1, g.cellY(kReachM));
  EXPECT_LT(static_cast<std::size_t>(u.width) * u.height, map_cells / 10) << "not the map";
  EXPECT_EQ(g.fulls, 1U) << "the obstacle came as an update, not a whole costmap";
  // The face the lidar sees (x = 2.4) is lethal in the costmap with the updates applied.
  bool lethal = false;
  for (int i = -1; i <= 1; ++i)
    lethal = lethal || g.at(g.cellX(kBoxX - kHalf + 0.025 * i), g.cellY(kBoxY)) == 100;
  EXPECT_TRUE(lethal) << output();
  std::remove(scenario.c_str());
}

}  // namespace
