// SLAM acceptance (issue 12) on the office map: office_tour (a trolley in the main corridor), a
// scripted drive from the west end of the main corridor through the doors of four rooms (N1, the
// S2 meeting room round its table, the N2 open-plan office between its desk rows, the S4 lab
// beside its shelving) and back to the start. The drive follows waypoints on the true pose; the
// SLAM sees only the merged scans (and their returns) and the simulated wheel odometry.
// AMR_WRITE_DOC_IMAGES=1 writes docs/img/slam_office.png (truth above the SLAM map).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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
using amr::slam_test::kPi;

struct Waypoint {
  double x;
  double y;
};

// Door centres from tests/maps/office_layout.hpp; every leg through a door is perpendicular to
// its wall. The trolley (x 6.7 .. 7.3, y 9.25 .. 9.75) is passed on the south side (y 8.6).
const std::vector<Waypoint> kRoute = {
    {4.0, 9.0},   {4.0, 11.6},  {6.5, 14.0},  {3.0, 16.5},  {4.0, 11.6},  {4.0, 9.0},    // N1
    {6.0, 8.6},   {8.0, 8.6},   {9.5, 8.8},   {9.5, 7.0},   {12.0, 7.0},  {12.0, 4.7},   // S2
    {7.1, 4.7},   {7.1, 7.0},   {9.5, 7.0},   {9.5, 8.8},                                //
    {10.5, 9.0},  {10.5, 11.1}, {14.8, 11.1}, {14.8, 14.1}, {11.8, 14.1}, {14.8, 14.1},  // N2
    {14.8, 11.1}, {16.0, 11.1}, {16.0, 9.0},                                             //
    {19.5, 9.0},  {19.5, 6.8},  {19.6, 1.5},  {19.5, 6.8},  {19.5, 9.0},                 // S4
    {8.0, 8.6},   {6.0, 8.6},   {1.0, 9.0},                                              // home
};

// Holonomic waypoint follower on the true pose: turn towards the next waypoint first (so the
// 0.61 x 0.58 m body passes a 1 m door square), then drive straight at it, facing it.
struct Follower {
  std::size_t next = 0;
  bool done() const { return next >= kRoute.size(); }
  Twist2 operator()(const Pose2& p) {
    if (done()) return {};
    const Waypoint& w = kRoute[next];
    const double dx = w.x - p.x;
    const double dy = w.y - p.y;
    const double dist = std::hypot(dx, dy);
    if (dist < 0.05) {
      ++next;
      return (*this)(p);
    }
    const double heading = std::atan2(dy, dx);
    const double yaw_err = amr::geometry::angleDifference(heading, p.yaw);
    const double wz = std::clamp(2.0 * yaw_err, -0.8, 0.8);
    const double speed = std::abs(yaw_err) > 0.15 ? 0.0 : std::min(0.5, 1.5 * dist + 0.05);
    // World velocity towards the waypoint, in the body frame.
    const double vx_w = speed * dx / dist;
    const double vy_w = speed * dy / dist;
    const double c = std::cos(p.yaw);
    const double s = std::sin(p.yaw);
    return {c * vx_w + s * vy_w, -s * vx_w + c * vy_w, wz};
  }
};

// Inner faces of the main corridor's end walls (occupied cells within 0.5 m of its centre line
// y = 9, x -1 .. 1 and 27 .. 29).
double mainCorridorLength(const OccupancyGrid& g) {
  double west = -1e9;
  double east = 1e9;
  for (std::uint32_t y = 0; y < g.height; ++y) {
    for (std::uint32_t x = 0; x < g.width; ++x) {
      if (g.at(x, y) != OccupancyGrid::kOccupied) continue;
      const auto c = g.cellToWorld(x, y);
      if (std::abs(c.y - 9.0) > 0.5) continue;
      if (c.x > -1.0 && c.x < 1.0) west = std::max(west, c.x + 0.5 * g.resolution_m);
      if (c.x > 27.0 && c.x < 29.0) east = std::min(east, c.x - 0.5 * g.resolution_m);
    }
  }
  return east - west;
}

struct Extent {
  double x0 = 1e9;
  double x1 = -1e9;
  double y0 = 1e9;
  double y1 = -1e9;
};

// Bounding box of the occupied cells (outer faces).
Extent occupiedExtent(const OccupancyGrid& g) {
  Extent e;
  const double h = 0.5 * g.resolution_m;
  for (std::uint32_t y = 0; y < g.height; ++y) {
    for (std::uint32_t x = 0; x < g.width; ++x) {
      if (g.at(x, y) != OccupancyGrid::kOccupied) continue;
      const auto c = g.cellToWorld(x, y);
      e.x0 = std::min(e.x0, c.x - h);
      e.x1 = std::max(e.x1, c.x + h);
      e.y0 = std::min(e.y0, c.y - h);
      e.y1 = std::max(e.y1, c.y + h);
    }
  }
  return e;
}

TEST(SlamOffice, TourThroughFourRoomsMatchesTheGroundTruth) {
  HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/office_tour.yaml";
  c.world.camera.enabled = false;  // the lidars map
  Harness h(c);

  amr::slam::SlamParams sp;
  sp.initial_pose = h.world().truth().pose;  // the map frame is the ground truth's
  auto stage = std::make_shared<amr::slam_test::SlamStage>(h, sp);
  h.addStage(stage);
  auto follower = std::make_shared<Follower>();
  // Standing still until the first scan: the map frame is the base at that scan
  // (initial_pose), so the ground truth's frame only if the robot has not moved yet.
  h.setCommandSource([follower, stage](double, const Harness& hh) {
    return stage->slam.initialized() ? (*follower)(hh.world().truth().pose) : Twist2{};
  });
  while (!follower->done() && h.timeS() < 400.0)
    h.runFor(1.0);
  h.runFor(2.0);  // stopped: the last scans see the robot at rest
  ASSERT_TRUE(follower->done()) << "the scripted drive stopped at waypoint " << follower->next;
  EXPECT_EQ(h.metrics()["collisions"], 0.0);

  const OccupancyGrid truth = amr::slam_test::truthWithObstacles(h);
  const OccupancyGrid mapped = stage->slam.map();
  const auto visible = amr::slam_test::visibleOccupied(truth, stage->lidars, stage->true_scans);
  const amr::slam_test::MapFigures f = amr::slam_test::compareMaps(truth, visible, mapped);
  const Pose2 est = stage->slam.pose();
  const Pose2 tru = h.world().truth().pose;
  const double pos_err = std::hypot(est.x - tru.x, est.y - tru.y);
  const double yaw_err = std::abs(amr::geometry::angleDifference(est.yaw, tru.yaw));
  double worst = 0.0;
  for (std::size_t k = 0; k < stage->estimate.size(); ++k)
    worst = std::max(worst, std::hypot(stage->estimate[k].x - stage->truth[k].x,
                                       stage->estimate[k].y - stage->truth[k].y));
  const auto odom = h.tf().lookup("odom", "base_footprint", amr::tf::kLatestTime);
  const Pose2 odom_pose = sp.initial_pose * amr::slam_test::toPose2(odom->transform);
  // The true extent is that of the walls the lidars saw.
  OccupancyGrid seen = truth;
  for (std::size_t i = 0; i < seen.data.size(); ++i)
    seen.data[i] = visible[i] != 0 ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
  const Extent te = occupiedExtent(seen);
  const Extent me = occupiedExtent(mapped);
  const double true_len = mainCorridorLength(truth);
  const double mapped_len = mainCorridorLength(mapped);
  std::printf(
      "SLAM office tour (%.0f s, %.1f m driven, %zu scans: %zu matched, %zu odometry only, %llu "
      "map updates)\n"
      "  true occupied cells: %zu, visible from the true trajectory: %zu, with a mapped occupied "
      "cell within 1 cell: %.1f %%\n"
      "  mapped occupied cells: %zu, more than 2 cells from a true one: %.2f %%\n"
      "  final pose error: %.3f m, %.2f deg (wheel odometry alone: %.3f m, %.2f deg); worst "
      "on the way %.3f m\n"
      "  extent: mapped x %.2f .. %.2f, y %.2f .. %.2f m (%.2f x %.2f m); true (seen walls) x "
      "%.2f .. %.2f, y %.2f .. %.2f m (%.2f x %.2f m)\n"
      "  main corridor length: mapped %.3f m, true %.3f m (%.2f %%)\n",
      h.timeS(), h.metrics()["path_length_m"], stage->estimate.size(), stage->matched,
      stage->odometry_only, static_cast<unsigned long long>(stage->slam.counters().map_updates),
      f.true_occupied, f.visible, 100.0 * f.recall(), f.mapped_occupied, 100.0 * f.falseFraction(),
      pos_err, yaw_err * 180.0 / kPi, std::hypot(odom_pose.x - tru.x, odom_pose.y - tru.y),
      std::abs(amr::geometry::angleDifference(odom_pose.yaw, tru.yaw)) * 180.0 / kPi, worst, me.x0,
      me.x1, me.y0, me.y1, me.x1 - me.x0, me.y1 - me.y0, te.x0, te.x1, te.y0, te.y1, te.x1 - te.x0,
      te.y1 - te.y0, mapped_len, true_len, 100.0 * std::abs(mapped_len - true_len) / true_len);

  if (amr::slam_test::writeDocImages())
    amr::slam_test::writeDocImage(truth, mapped, stage->truth, stage->estimate,
                                  std::string(AMR_SOURCE_DIR) + "/docs/img/slam_office.png");

  EXPECT_GE(f.recall(), 0.90);
  EXPECT_LT(f.falseFraction(), 0.05);
  EXPECT_LE(pos_err, 0.10);
  EXPECT_LE(yaw_err, 2.0 * kPi / 180.0);
  // The extent: within 1 % of the seen walls' on each axis.
  EXPECT_NEAR(me.x1 - me.x0, te.x1 - te.x0, 0.01 * (te.x1 - te.x0));
  EXPECT_NEAR(me.y1 - me.y0, te.y1 - te.y0, 0.01 * (te.y1 - te.y0));
}

}  // namespace
