// MonteCarloLocalizer on synthetic maps: the distance field against brute force, parameter and
// input checks, uniform initialisation on free cells only, tracking and the KLD particle count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "amr/geometry/angles.hpp"
#include "amr/localization/monte_carlo_localizer.hpp"

namespace {

using amr::geometry::Pose2;
using amr::localization::LocalizerParams;
using amr::localization::MonteCarloLocalizer;
using amr::localization::Status;
using amr::maps::OccupancyGrid;

constexpr double kPi = 3.14159265358979323846;

// A closed 6 m x 4 m room at 0.05 m with an L-shaped block inside (not symmetric).
OccupancyGrid room() {
  OccupancyGrid g;
  g.resolution_m = 0.05;
  g.origin = {-1.0, -0.5, 0.0};
  g.width = 140;
  g.height = 100;
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, OccupancyGrid::kUnknown);
  for (std::uint32_t y = 10; y < 90; ++y)
    for (std::uint32_t x = 10; x < 130; ++x) {
      const bool wall = x < 13 || x >= 127 || y < 13 || y >= 87;
      const bool block =
          (x >= 80 && x < 90 && y >= 30 && y < 70) || (x >= 40 && x < 90 && y >= 30 && y < 36);
      g.at(x, y) = wall || block ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
    }
  return g;
}

// Ideal 360-beam scan from pose by marching through the grid (test-only ray caster).
std::vector<Eigen::Vector2d> scanAt(const OccupancyGrid& g, const Pose2& pose) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 360; ++i) {
    const double a = -kPi + i * kPi / 180.0;
    for (double r = 0.1; r < 10.0; r += 0.01) {
      const double wx = pose.x + r * std::cos(pose.yaw + a);
      const double wy = pose.y + r * std::sin(pose.yaw + a);
      const auto c = g.worldToCell(wx, wy);
      if (c && g.at(c->x, c->y) == OccupancyGrid::kOccupied) {
        pts.emplace_back(r * std::cos(a), r * std::sin(a));
        break;
      }
    }
  }
  return pts;
}

TEST(MonteCarloLocalizer, DistanceFieldIsExactEuclidean) {
  OccupancyGrid g;
  g.resolution_m = 0.1;
  g.width = 37;
  g.height = 23;
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, OccupancyGrid::kFree);
  std::mt19937 rng(3);
  std::vector<std::pair<int, int>> occ;
  for (int k = 0; k < 12; ++k) {
    const int x = static_cast<int>(rng() % g.width);
    const int y = static_cast<int>(rng() % g.height);
    g.at(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)) = OccupancyGrid::kOccupied;
    occ.emplace_back(x, y);
  }
  LocalizerParams p;
  p.max_obstacle_distance_m = 100.0;
  MonteCarloLocalizer loc(p);
  ASSERT_EQ(loc.setMap(g), Status::kOk);
  for (int y = 0; y < static_cast<int>(g.height); ++y)
    for (int x = 0; x < static_cast<int>(g.width); ++x) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& [ox, oy] : occ)
        best = std::min(best, std::hypot(x - ox, y - oy) * 0.1);
      const auto c = g.cellToWorld(x, y);
      ASSERT_NEAR(loc.distanceToObstacle({c.x, c.y}), best, 1e-5) << x << "," << y;
    }
  // Clamped, and the clamp outside the map.
  MonteCarloLocalizer clamped{LocalizerParams{}};
  ASSERT_EQ(clamped.setMap(g), Status::kOk);
  EXPECT_EQ(clamped.distanceToObstacle({-50.0, 0.0}), 2.0);
}

TEST(MonteCarloLocalizer, ParametersAndInputsAreChecked) {
  LocalizerParams bad;
  bad.sigma_hit_m = 0.0;
  bad.min_particles = 10;
  bad.max_particles = 5;
  bad.kld_z = 1.5;
  bad.hypothesis_evidence_cap_nats = -1.0;
  bad.global_yaw_samples = -1;
  bad.global_spread_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_GE(bad.validate().size(), 6U);
  EXPECT_THROW(MonteCarloLocalizer{bad}, std::invalid_argument);
  EXPECT_TRUE(LocalizerParams{}.validate().empty());

  MonteCarloLocalizer loc{LocalizerParams{}};
  EXPECT_EQ(loc.setUniform(), Status::kNoMap);
  EXPECT_EQ(loc.setInitialPose({}, Eigen::Matrix3d::Identity()), Status::kNoMap);
  ASSERT_EQ(loc.setMap(room()), Status::kOk);
  EXPECT_EQ(loc.update(std::vector<Eigen::Vector2d>{}, 0), Status::kNotInitialized);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(loc.setInitialPose({nan, 0.0, 0.0}, Eigen::Matrix3d::Identity()),
            Status::kInvalidInput);
  EXPECT_EQ(loc.setInitialPose({}, -Eigen::Matrix3d::Identity()), Status::kInvalidInput);
  ASSERT_EQ(loc.setInitialPose({1.0, 1.0, 0.0}, Eigen::Matrix3d::Identity() * 0.01), Status::kOk);
  EXPECT_EQ(loc.predict({0.0, 0.0, 0.0}, 100), Status::kOk);
  EXPECT_EQ(loc.predict({0.1, 0.0, 0.0}, 50), Status::kTimeWentBackwards);
  EXPECT_EQ(loc.predict({nan, 0.0, 0.0}, 200), Status::kInvalidInput);
  // Only NaN and inf beams: nothing to weigh with.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(loc.update({{nan, 1.0}, {inf, 0.0}, {1.0, inf}}, 200), Status::kTooFewBeams);
}

TEST(MonteCarloLocalizer, UniformBeliefIsOnFreeCellsOnly) {
  const auto g = room();
  LocalizerParams p;
  p.max_particles = 3000;
  MonteCarloLocalizer loc(p);
  ASSERT_EQ(loc.setMap(g), Status::kOk);
  ASSERT_EQ(loc.setUniform(), Status::kOk);
  ASSERT_EQ(loc.particles().size(), 3000U);
  for (const auto& q : loc.particles()) {
    const auto c = g.worldToCell(q.pose.x, q.pose.y);
    ASSERT_TRUE(c.has_value());
    ASSERT_EQ(g.at(c->x, c->y), OccupancyGrid::kFree);
  }
  // The belief says it knows nothing: metres of spread.
  const auto e = loc.estimate();
  EXPECT_GT(std::sqrt(e.covariance(0, 0)), 1.0);
  EXPECT_GT(std::sqrt(e.covariance(1, 1)), 0.7);
}

// Drive a square in the room with exact odometry and ideal scans; from a uniform belief the
// filter finds the pose (the room is not symmetric), and the KLD count shrinks as it does.
TEST(MonteCarloLocalizer, GlobalLocalizationInAnAsymmetricRoomAndKldShrinks) {
  const auto g = room();
  LocalizerParams p;
  p.seed = 11;
  MonteCarloLocalizer loc(p);
  ASSERT_EQ(loc.setMap(g), Status::kOk);
  ASSERT_EQ(loc.setUniform(), Status::kOk);
  const std::size_t n0 = loc.particles().size();
  Pose2 truth{0.5, 0.5, 0.3};
  const Pose2 odom0{10.0, -3.0, 1.0};  // odom frame is anywhere
  const Pose2 odom_from_map = odom0 * truth.inverse();
  std::int64_t t = 0;
  for (int k = 0; k < 120; ++k) {
    const double s = 0.02 * k;
    truth = {0.5 + 2.0 * std::sin(s), 0.5 + 0.3 * std::sin(2.0 * s), 0.3 + s};
    t += 100'000'000;
    ASSERT_EQ(loc.predict(odom_from_map * truth, t), Status::kOk);
    const auto st = loc.update(scanAt(g, truth), t);
    ASSERT_TRUE(st == Status::kOk || st == Status::kSkipped) << toString(st);
  }
  const auto e = loc.estimate();
  EXPECT_LT(std::hypot(e.pose.x - truth.x, e.pose.y - truth.y), 0.05);
  EXPECT_LT(std::abs(amr::geometry::angleDifference(e.pose.yaw, truth.yaw)), 0.03);
  EXPECT_LT(std::sqrt(e.covariance(0, 0) + e.covariance(1, 1)), 0.1);
  std::printf("uniform %zu particles -> %zu after converging\n", n0, loc.particles().size());
  EXPECT_LT(loc.particles().size(), n0 / 4);
  EXPECT_GE(loc.particles().size(), static_cast<std::size_t>(p.min_particles));
}

// The first scan after setUniform() draws each particle's heading from the scan: afterwards
// many distinct particles sit near the true pose with about the true heading, not copies of
// the few that a uniform heading put there by chance (global_yaw_samples 0).
TEST(MonteCarloLocalizer, FirstScanAfterSetUniformDrawsHeadings) {
  const auto g = room();
  const Pose2 truth{1.0, 2.5, 0.7};
  auto distinctNearTruth = [&](int yaw_samples, std::uint64_t seed) {
    LocalizerParams p;
    p.seed = seed;
    p.global_yaw_samples = yaw_samples;
    MonteCarloLocalizer loc(p);
    EXPECT_EQ(loc.setMap(g), Status::kOk);
    EXPECT_EQ(loc.setUniform(), Status::kOk);
    EXPECT_EQ(loc.predict({}, 0), Status::kOk);
    EXPECT_EQ(loc.update(scanAt(g, truth), 1), Status::kOk);
    std::set<std::tuple<double, double, double>> distinct;
    for (const auto& q : loc.particles()) {
      if (std::hypot(q.pose.x - truth.x, q.pose.y - truth.y) < 0.3 &&
          std::abs(amr::geometry::angleDifference(q.pose.yaw, truth.yaw)) < 0.2)
        distinct.insert({q.pose.x, q.pose.y, q.pose.yaw});
    }
    return distinct.size();
  };
  std::size_t drawn = 0;  // over three seeds
  std::size_t uniform = 0;
  for (const std::uint64_t seed : {5U, 6U, 7U}) {
    drawn += distinctNearTruth(36, seed);
    uniform += distinctNearTruth(0, seed);
  }
  std::printf(
      "distinct particles within 0.3 m / 0.2 rad of the truth after the first scan, "
      "three seeds: %zu with headings drawn, %zu without\n",
      drawn, uniform);
  EXPECT_GE(drawn, 30U);
  EXPECT_GE(drawn, 4 * uniform);
}

// Returns from unmapped obstacles, judged at the established pose: end points in free space
// away from the mapped walls with a clear line from the robot are left out; a return through
// a mapped wall (the L block) or outside the map is kept; when nearly all are unmapped, all
// are used.
TEST(MonteCarloLocalizer, LeavesOutReturnsFromUnmappedObstacles) {
  const OccupancyGrid g = room();
  const Pose2 truth{0.5, 0.6, 0.0};
  std::vector<Eigen::Vector2d> scan = scanAt(g, truth);
  const std::size_t mapped = scan.size();
  for (int k = 0; k < 5; ++k)  // a box at (1.5, 0.55 .. 0.65): 0.4 m from the wall and block
    scan.emplace_back(1.0, -0.05 + 0.025 * k);
  scan.emplace_back(1.5, 1.4);   // (2.0, 2.0) is free, but behind the L block: a contradiction
  scan.emplace_back(-1.5, 0.0);  // (-1.0, 0.6): outside the room (unknown)
  auto run = [&](const LocalizerParams& p, const std::vector<Eigen::Vector2d>& points) {
    MonteCarloLocalizer loc(p);
    EXPECT_EQ(loc.setMap(g), Status::kOk);
    EXPECT_EQ(loc.setInitialPose(truth, Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal()),
              Status::kOk);
    EXPECT_EQ(loc.predict(Pose2{}, 0), Status::kOk);
    amr::localization::UpdateReport report;
    EXPECT_EQ(loc.update(points, 0, &report), Status::kOk);
    return report.unmapped_beams;
  };
  LocalizerParams p;
  EXPECT_EQ(run(p, scan), 5U);
  // Nearly all unmapped (more than unmapped_max_fraction): the estimate is in doubt, all used.
  std::vector<Eigen::Vector2d> box_only(scan.begin() + static_cast<std::ptrdiff_t>(mapped),
                                        scan.begin() + static_cast<std::ptrdiff_t>(mapped) + 5);
  box_only.insert(box_only.end(), scan.begin(), scan.begin() + 3);
  EXPECT_EQ(run(p, box_only), 5U);  // 5 of 8: below 0.7
  p.unmapped_max_fraction = 0.6;
  EXPECT_EQ(run(p, box_only), 0U);
  p = LocalizerParams{};
  p.unmapped_min_distance_m = 0.0;  // off
  EXPECT_EQ(run(p, scan), 0U);
  p = LocalizerParams{};
  p.unmapped_min_distance_m = 0.5;  // the box is 0.4 m from the walls: mapped enough
  EXPECT_EQ(run(p, scan), 0U);
  p = LocalizerParams{};
  p.unmapped_max_fraction = 1.5;
  EXPECT_FALSE(p.validate().empty());
}

}  // namespace
