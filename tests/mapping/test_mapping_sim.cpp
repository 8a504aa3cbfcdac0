// amr_mapping in localization mode on cim_lab beside amr_simulator (cameras off, noise on),
// amr_robot_state_publisher and amr_scan_fusion, all on sim time: it publishes map -> odom from
// its (deliberately wrong) parameter pose; after /initialpose near the true pose and a short
// drive, `amr topic echo /amcl_pose --once` is within 0.2 m of /sim/ground_truth. In slam mode
// beside the same graph, the scans go to SLAM with their /scan_points cloud (paired by stamp).
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mapping_probe.hpp"
#include "sim_graph.hpp"

namespace {

using namespace amr::test::mapping;

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}

// The numbers after "x:", "y:", "sec:", "nanosec:" in `amr topic echo` output (first of each).
double field(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto k = line.find_first_not_of(' ');
    if (k == std::string::npos || line.compare(k, key.size() + 1, key + ":") != 0) continue;
    return std::stod(line.substr(k + key.size() + 1));
  }
  return NAN;
}

TEST(MappingSim, LocalizesOnCimLabAfterInitialPose) {
  Probe probe;  // first: it chooses the domain the children inherit
  // corridor_static starts at (1, 0, 0); the parameter pose is 1.5 m off along the corridor.
  amr::test::SimGraphOptions graph_options;
  graph_options.sim_args = {"--rate", "2"};
  graph_options.initial_x_m = 2.5;
  graph_options.initial_std_xy_m = 0.1;
  amr::test::SimGraph graph(graph_options);
  const auto output = [&] { return graph.output(); };
  ASSERT_TRUE(probe.spinUntil([&] { return probe.maps > 0; }, 20s)) << output();
  EXPECT_EQ(probe.map_width, 620U);
  EXPECT_EQ(probe.map_height, 300U);
  ASSERT_TRUE(
      probe.spinUntil([&] { return !probe.map_to_odom.empty() && !probe.truth.empty(); }, 30s))
      << output();

  // /initialpose near the true pose, as RViz's "2D Pose Estimate" sends it.
  const Pose truth0 = probe.truth.rbegin()->second;
  probe.sendInitialPose({truth0.x + 0.1, truth0.y - 0.05, truth0.yaw + 0.03}, 0.15, 0.05,
                        probe.truth.rbegin()->first);
  ASSERT_TRUE(probe.spinUntil([&] { return probe.counter("initial pose", "accepted") == 1; }, 20s))
      << output();
  // A short drive, so the filter updates on several scans (0.3 m/s, 2 s of sim time).
  const std::int64_t t0 = probe.truth.rbegin()->first;
  auto last_cmd = Clock::now() - 1s;
  ASSERT_TRUE(probe.spinUntil([&] { return probe.truth.rbegin()->first - t0 > 2'000'000'000; }, 30s,
                              [&] {
                                if (Clock::now() - last_cmd > 50ms) {
                                  probe.sendCmd(0.3);
                                  last_cmd = Clock::now();
                                }
                              }))
      << output();
  probe.sendCmd(0.0);
  probe.spinUntil([] { return false; }, 500ms);
  ASSERT_GE(probe.counter("localization", "updates"), 3) << output();

  const auto echo =
      amr::test::runCommand(bin("amr"), {"topic", "echo", "/amcl_pose", "--once"}, 20s);
  ASSERT_EQ(echo.code, 0) << echo.output;
  const double x = field(echo.output, "x");
  const double y = field(echo.output, "y");
  const std::int64_t stamp_ns =
      static_cast<std::int64_t>(field(echo.output, "sec")) * 1'000'000'000 +
      static_cast<std::int64_t>(field(echo.output, "nanosec"));
  ASSERT_TRUE(std::isfinite(x) && std::isfinite(y)) << echo.output;
  probe.spinUntil([] { return false; }, 100ms);
  const auto truth = probe.truthAt(stamp_ns);
  ASSERT_TRUE(truth.has_value()) << "no ground truth at " << stamp_ns << "\n" << echo.output;
  const double error_m = std::hypot(x - truth->x, y - truth->y);
  std::printf("/amcl_pose (%.3f, %.3f), ground truth (%.3f, %.3f): %.3f m\n", x, y, truth->x,
              truth->y, error_m);
  EXPECT_LT(error_m, 0.2) << echo.output;
  EXPECT_GT(truth->x - truth0.x, 0.3) << "the robot drove";
  // map -> odom keeps coming.
  const std::size_t tf_before = probe.map_to_odom.size();
  ASSERT_TRUE(probe.spinUntil([&] { return probe.map_to_odom.size() > tf_before + 3; }, 10s))
      << output();
}

TEST(MappingSim, SlamPairsEachScanWithItsScanPointsCloud) {
  Probe probe;  // first: it chooses the domain the children inherit
  amr::test::SimGraphOptions graph_options;
  graph_options.sim_args = {"--rate", "2"};
  graph_options.localization = false;
  graph_options.mapping_args = {"--param", "diagnostics_period_s:=0.5"};
  amr::test::SimGraph graph(graph_options);
  const auto output = [&] { return graph.output(); };
  ASSERT_TRUE(probe.spinUntil(
      [&] { return probe.counter("input /scan_points", "scans_with_points") >= 20; }, 40s))
      << output();
  const Status* pts = probe.status("input /scan_points");
  ASSERT_NE(pts, nullptr);
  const long long with = pts->counter("scans_with_points");
  const long long without = pts->counter("scans_without_points");
  std::printf("scans with their cloud %lld, without %lld\n", with, without);
  EXPECT_EQ(pts->level, 0) << pts->message;
  // Only scans before the first cloud may go alone.
  EXPECT_LE(without, 3);
  EXPECT_EQ(pts->counter("dropped_malformed"), 0);
  EXPECT_EQ(pts->counter("dropped_not_base_frame"), 0);
  EXPECT_GT(pts->counter("points_in_band"), 0);
  EXPECT_GT(probe.counter("slam", "scans"), 0);
  EXPECT_GT(probe.maps, 0U);
}

}  // namespace
