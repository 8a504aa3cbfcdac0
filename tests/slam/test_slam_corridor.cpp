// SLAM acceptance (issue 12) through the closed-loop harness: the whole cim_lab corridor down
// and back (corridor_static: weaving past its four obstacles), the lidars merged into
// base_footprint by the scan-fusion stage, the simulated wheel odometry (noise, slip, 2 % wheel
// scale errors on). The map is compared with the ground truth (the map plus the obstacles).
// AMR_WRITE_DOC_IMAGES=1 writes docs/img/slam_cim_lab.png (truth | SLAM map).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "amr/geometry/angles.hpp"
#include "amr/harness/harness.hpp"
#include "amr/slam/slam.hpp"
#include "slam_acceptance.hpp"

namespace {

using amr::geometry::Pose2;
using amr::geometry::Twist2;
using amr::harness::Harness;
using amr::harness::HarnessConfig;
using amr::maps::OccupancyGrid;
using amr::slam_test::compareMaps;
using amr::slam_test::kPi;
using amr::slam_test::MapFigures;
using amr::slam_test::SlamStage;
using amr::slam_test::toPose2;
using amr::slam_test::truthWithObstacles;
using amr::slam_test::visibleOccupied;

// Lateral reference along the corridor: past box_a (6, +0.45) on the south, cylinder_a
// (10, -0.45) on the north, box_b (15, +0.4) south, sphere_a (20, -0.5) north.
double lateralRef(double x) {
  struct Knot {
    double x;
    double y;
  };
  static const std::vector<Knot> knots = {{3.0, 0.0},   {4.5, -0.45},  {7.0, -0.45},  {8.5, 0.45},
                                          {11.5, 0.45}, {13.0, -0.45}, {16.5, -0.45}, {18.0, 0.45},
                                          {21.5, 0.45}, {23.0, 0.0}};
  if (x <= knots.front().x) return knots.front().y;
  for (std::size_t i = 1; i < knots.size(); ++i) {
    if (x <= knots[i].x) {
      const double t = (x - knots[i - 1].x) / (knots[i].x - knots[i - 1].x);
      return knots[i - 1].y + t * (knots[i].y - knots[i - 1].y);
    }
  }
  return knots.back().y;
}

// Scripted drive on the true pose: east at 0.5 m/s holding yaw 0, turn on the spot to pi, west
// back to the start, stop.
struct Driver {
  int phase = 0;  // 0 out, 1 turn, 2 back, 3 stopped
  Twist2 operator()(const Pose2& p) {
    const double speed = 0.5;
    double vx_w = 0.0;
    double vy_w = 0.0;
    double yaw_ref = phase >= 1 ? kPi : 0.0;
    if (phase == 0 && p.x >= 27.0) phase = 1;
    if (phase == 1 && std::abs(amr::geometry::angleDifference(kPi, p.yaw)) < 0.01) phase = 2;
    if (phase == 2 && p.x <= 1.0) phase = 3;
    if (phase == 0 || phase == 2) {
      const double dir = phase == 0 ? 1.0 : -1.0;
      vx_w = dir * speed;
      vy_w = std::clamp(1.5 * (lateralRef(p.x + dir * 0.4) - p.y), -0.35, 0.35);
    }
    if (phase == 3) return {};
    const double wz = std::clamp(2.0 * amr::geometry::angleDifference(yaw_ref, p.yaw), -0.8, 0.8);
    const double c = std::cos(p.yaw);
    const double s = std::sin(p.yaw);
    return {c * vx_w + s * vy_w, -s * vx_w + c * vy_w, wz};
  }
};

// Inner faces of the corridor's end walls (occupied cells within 0.5 m of its centre line,
// x -1 .. 1 for the west wall and 27 .. 29 for the east one): their distance.
double corridorLength(const OccupancyGrid& g) {
  double west = -1e9;
  double east = 1e9;
  for (std::uint32_t y = 0; y < g.height; ++y) {
    for (std::uint32_t x = 0; x < g.width; ++x) {
      if (g.at(x, y) != OccupancyGrid::kOccupied) continue;
      const auto c = g.cellToWorld(x, y);
      if (std::abs(c.y) > 0.5) continue;
      if (c.x > -1.0 && c.x < 1.0) west = std::max(west, c.x + 0.5 * g.resolution_m);
      if (c.x > 27.0 && c.x < 29.0) east = std::min(east, c.x - 0.5 * g.resolution_m);
    }
  }
  std::printf("  corridor end walls (inner faces): %.3f .. %.3f m\n", west, east);
  return east - west;
}

TEST(SlamCorridor, CimLabDownAndBackMatchesTheGroundTruth) {
  HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/corridor_static.yaml";
  c.world.camera.enabled = false;  // the lidars map; the depth cameras add nothing here
  Harness h(c);

  amr::slam::SlamParams sp;
  sp.initial_pose = h.world().truth().pose;  // the map frame is the ground truth's
  auto stage = std::make_shared<SlamStage>(h, sp);
  h.addStage(stage);
  auto driver = std::make_shared<Driver>();
  // Standing still until the first scan: the map frame is the base at that scan
  // (initial_pose), so the ground truth's frame only if the robot has not moved yet.
  h.setCommandSource([driver, stage](double, const Harness& hh) {
    return stage->slam.initialized() ? (*driver)(hh.world().truth().pose) : Twist2{};
  });
  while (driver->phase != 3 && h.timeS() < 200.0)
    h.runFor(1.0);
  h.runFor(2.0);  // stopped: the last scans see the robot at rest
  ASSERT_EQ(driver->phase, 3) << "the scripted drive did not finish";
  EXPECT_EQ(h.metrics()["collisions"], 0.0);

  const OccupancyGrid truth = truthWithObstacles(h);
  const OccupancyGrid mapped = stage->slam.map();

  const std::vector<std::uint8_t> visible =
      visibleOccupied(truth, stage->lidars, stage->true_scans);
  const MapFigures f = compareMaps(truth, visible, mapped);
  const double recall = f.recall();
  const double outliers = f.falseFraction();
  const Pose2 est = stage->slam.pose();
  const Pose2 tru = h.world().truth().pose;
  const double pos_err = std::hypot(est.x - tru.x, est.y - tru.y);
  const double yaw_err = std::abs(amr::geometry::angleDifference(est.yaw, tru.yaw));
  const double true_len = corridorLength(truth);
  const double mapped_len = corridorLength(mapped);
  double worst = 0.0;
  for (std::size_t k = 0; k < stage->estimate.size(); ++k)
    worst = std::max(worst, std::hypot(stage->estimate[k].x - stage->truth[k].x,
                                       stage->estimate[k].y - stage->truth[k].y));
  // The wheel odometry alone, for comparison.
  const auto odom = h.tf().lookup("odom", "base_footprint", amr::tf::kLatestTime);
  const Pose2 odom_pose = sp.initial_pose * toPose2(odom->transform);
  std::printf(
      "SLAM cim_lab corridor down and back (%.0f s, %zu scans: %zu matched, %zu odometry only, "
      "%llu map updates)\n"
      "  true occupied cells: %zu, visible from the true trajectory: %zu, with a mapped occupied "
      "cell within 1 cell: %.1f %%\n"
      "  mapped occupied cells: %zu, more than 2 cells from a true one: %.2f %%\n"
      "  final pose error: %.3f m, %.2f deg (wheel odometry alone: %.3f m, %.2f deg); worst "
      "on the way %.3f m\n"
      "  corridor length: mapped %.3f m, true %.3f m (%.2f %%)\n",
      h.timeS(), stage->estimate.size(), stage->matched, stage->odometry_only,
      static_cast<unsigned long long>(stage->slam.counters().map_updates), f.true_occupied,
      f.visible, 100.0 * recall, f.mapped_occupied, 100.0 * outliers, pos_err,
      yaw_err * 180.0 / kPi, std::hypot(odom_pose.x - tru.x, odom_pose.y - tru.y),
      std::abs(amr::geometry::angleDifference(odom_pose.yaw, tru.yaw)) * 180.0 / kPi, worst,
      mapped_len, true_len, 100.0 * std::abs(mapped_len - true_len) / true_len);

  if (amr::slam_test::writeDocImages())
    amr::slam_test::writeDocImage(truth, mapped, stage->truth, stage->estimate,
                                  std::string(AMR_SOURCE_DIR) + "/docs/img/slam_cim_lab.png");

  EXPECT_GE(recall, 0.90);
  EXPECT_LT(outliers, 0.05);
  EXPECT_LE(pos_err, 0.10);
  EXPECT_LE(yaw_err, 2.0 * kPi / 180.0);
  EXPECT_NEAR(mapped_len, true_len, 0.01 * true_len);
}

}  // namespace
