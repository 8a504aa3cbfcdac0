// amr_slam on synthetic data: which rays clear, map growth, the matcher's covariance in a
// featureless corridor, the odometry carrying the estimate there, parameter checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/grid/raycast.hpp"
#include "amr/slam/slam.hpp"

namespace {

using amr::geometry::LaserScanData;
using amr::geometry::Pose2;
using amr::slam::LogOddsMap;
using amr::slam::LogOddsParams;
using amr::slam::ScanMatcher;
using amr::slam::Slam;
using amr::slam::SlamParams;
using amr::slam::UpdateStatus;

constexpr double kPi = 3.14159265358979323846;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

LaserScanData scan360(float value) {
  LaserScanData s;
  s.frame_id = "base_footprint";
  s.angle_min_rad = -kPi;
  s.angle_increment_rad = 2.0 * kPi / 360.0;
  s.range_max_m = 12.0;
  s.ranges_m.assign(360, value);
  return s;
}

float logOddsAt(const LogOddsMap& m, double x, double y) {
  const Eigen::Vector2d c = m.geometry().worldToCells({x, y});
  return m.logOdds(
      {static_cast<std::int64_t>(std::floor(c.x())), static_cast<std::int64_t>(std::floor(c.y()))});
}

TEST(SlamMap, NaNAndMinusInfNeverClearPlusInfClearsToRangeMax) {
  SlamParams p;
  Slam slam(p);
  auto s = scan360(kInf);
  // Ray 180 points along +x (angle 0): free to range_max. Rays around +y: NaN; around -y: -inf.
  for (int i = 240; i < 300; ++i)
    s.ranges_m[static_cast<std::size_t>(i)] = kNaN;  // +60..+120 deg
  for (int i = 60; i < 120; ++i)
    s.ranges_m[static_cast<std::size_t>(i)] = -kInf;  // -120..-60 deg
  ASSERT_EQ(slam.addScan(s, Pose2{}, Eigen::Matrix3d::Zero(), 0).status,
            UpdateStatus::kInitialized);
  const auto& m = slam.logOddsMap();
  EXPECT_LT(logOddsAt(m, 5.0, 0.0), 0.0F) << "+inf clears";
  EXPECT_LT(logOddsAt(m, 11.5, 0.0), 0.0F) << "+inf clears up to range_max";
  EXPECT_EQ(logOddsAt(m, 12.6, 0.0), 0.0F) << "not beyond range_max";
  EXPECT_EQ(logOddsAt(m, 0.0, 5.0), 0.0F) << "NaN never clears";
  EXPECT_EQ(logOddsAt(m, 0.0, -5.0), 0.0F) << "-inf never clears";
  EXPECT_EQ(slam.counters().rays_no_information, 120U);
  EXPECT_EQ(slam.counters().rays_free, 240U);
}

TEST(SlamMap, ReturnMarksItsCellAndClearsBefore) {
  Slam slam(SlamParams{});
  auto s = scan360(kNaN);
  s.ranges_m[180] = 3.0F;  // angle 0 (ray i at angle_min + i * increment)
  slam.addScan(s, Pose2{}, Eigen::Matrix3d::Zero(), 0);
  const auto& m = slam.logOddsMap();
  EXPECT_FLOAT_EQ(logOddsAt(m, 3.01, 0.0), 0.85F);
  EXPECT_FLOAT_EQ(logOddsAt(m, 1.5, 0.0), -0.4F);
  EXPECT_EQ(logOddsAt(m, 3.3, 0.0), 0.0F);
  const auto grid = slam.map();
  const auto c = grid.worldToCell(3.01, 0.0);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(grid.at(c->x, c->y), 100);
  const auto f = grid.worldToCell(1.5, 0.0);
  EXPECT_EQ(grid.at(f->x, f->y), -1) << "one pass (-0.4) is not yet free (< -0.6)";
}

// With the merge's returns: the bin (its nearest return, 3 m) clears up to the cell before its
// range; every return is a hit, also one the bin lost (5 m beside it, seen past a door jamb).
TEST(SlamMap, ReturnsAreHitsAndBinsOnlyClear) {
  Slam slam(SlamParams{});
  auto s = scan360(kNaN);
  s.ranges_m[180] = 3.0F;
  const std::vector<Eigen::Vector2d> returns = {{3.01, 0.0}, {5.01, 0.02}};
  slam.addScan(s, returns, Pose2{}, Eigen::Matrix3d::Zero(), 0);
  const auto& m = slam.logOddsMap();
  EXPECT_FLOAT_EQ(logOddsAt(m, 3.01, 0.0), 0.85F) << "a hit, no miss from its own bin";
  EXPECT_FLOAT_EQ(logOddsAt(m, 2.96, 0.0), -0.4F) << "the cell before it is cleared";
  EXPECT_FLOAT_EQ(logOddsAt(m, 1.5, 0.0), -0.4F);
  EXPECT_FLOAT_EQ(logOddsAt(m, 5.01, 0.02), 0.85F) << "the return the bin lost";
  EXPECT_EQ(logOddsAt(m, 4.0, 0.0), 0.0F) << "no bin reached past 3 m: not cleared";
  EXPECT_EQ(slam.counters().rays_no_information, 359U);
  // Non-finite returns are skipped.
  Slam other(SlamParams{});
  const std::vector<Eigen::Vector2d> bad = {{std::nan(""), 0.0}, {3.01, 0.0}};
  other.addScan(s, bad, Pose2{}, Eigen::Matrix3d::Zero(), 0);
  EXPECT_FLOAT_EQ(logOddsAt(other.logOddsMap(), 3.01, 0.0), 0.85F);
}

TEST(SlamMap, GrowsAndKeepsItsContents) {
  LogOddsParams p;
  p.initial_size_m = 4.0;
  LogOddsMap m(p);
  m.reset({0.0, 0.0});
  m.integrateRay({0.0, 0.0}, {1.0, 0.0}, true);
  const float before = logOddsAt(m, 1.01, 0.0);
  ASSERT_GT(before, 0.0F);
  m.ensureContains({-9.0, -1.0}, {1.0, 12.0});
  EXPECT_GE(m.geometry().size.height * p.resolution_m, 14.0);
  EXPECT_LE(m.geometry().origin_x_m, -9.0);
  EXPECT_FLOAT_EQ(logOddsAt(m, 1.01, 0.0), before);
  EXPECT_EQ(logOddsAt(m, 0.0, 11.0), 0.0F);
  // Bounded by max_side_m.
  p.max_side_m = 10.0;
  LogOddsMap small(p);
  small.ensureContains({-100.0, -100.0}, {100.0, 100.0});
  EXPECT_LE(small.geometry().size.width, 200);
}

// Two long parallel walls (y = +-1), nothing across: a corridor with no feature along x.
LogOddsMap corridorMap() {
  LogOddsParams p;
  p.initial_size_m = 40.0;
  LogOddsMap m(p);
  m.reset({0.0, 0.0});
  for (int k = 0; k < 5; ++k) {
    for (double x = -15.0; x <= 15.0; x += 0.02) {
      m.integrateRay({x, 0.0}, {x, 1.02}, true);
      m.integrateRay({x, 0.0}, {x, -1.02}, true);
    }
  }
  return m;
}

std::vector<Eigen::Vector2d> corridorPoints(double y_offset) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 360; ++i) {
    const double a = -kPi + i * 2.0 * kPi / 360.0;
    const double s = std::sin(a);
    if (std::abs(s) < 0.1) continue;  // along the corridor: nothing within range
    const double wall = s > 0 ? 1.02 - y_offset : -1.02 - y_offset;
    const double r = wall / s;
    if (r > 12.0) continue;
    pts.emplace_back(r * std::cos(a), r * s);
  }
  return pts;
}

TEST(ScanMatcher, CorridorIsUnconstrainedAlongItsAxisOnly) {
  const LogOddsMap m = corridorMap();
  ScanMatcher matcher(amr::slam::MatcherParams{});
  // The robot is at y = 0.1; predicted at (0.15, 0.0, 2 deg).
  const auto r = matcher.match(m, corridorPoints(0.1), Pose2{0.15, 0.0, 2.0 * kPi / 180.0});
  ASSERT_TRUE(r.ok) << r.score;
  std::printf("corridor match: y %.3f yaw %.2f deg, std x %.3f y %.4f m yaw %.3f deg\n", r.pose.y,
              r.pose.yaw * 180.0 / kPi, std::sqrt(r.covariance(0, 0)),
              std::sqrt(r.covariance(1, 1)), std::sqrt(r.covariance(2, 2)) * 180.0 / kPi);
  EXPECT_NEAR(r.pose.y, 0.1, 0.015);
  EXPECT_NEAR(r.pose.yaw, 0.0, 0.3 * kPi / 180.0);
  EXPECT_GE(r.covariance(0, 0), 1.0) << "along the axis the match says nothing";
  EXPECT_LE(std::sqrt(r.covariance(1, 1)), 0.03);
  EXPECT_LE(std::sqrt(r.covariance(2, 2)), 1.0 * kPi / 180.0);
}

TEST(Slam, OdometryCarriesTheEstimateAlongAFeaturelessCorridor) {
  // A map built from a corridor, then scans taken 0.05 m further each time: along x only the
  // odometry knows the motion; a match-only estimate would stay put (every x scores the same).
  SlamParams p;
  p.map.initial_size_m = 40.0;
  Slam slam(p);
  // 0.1 deg beams within 3 m: the walls come out continuous in the map (sparse far returns
  // would leave a dotted wall, which is a feature along x).
  auto make = [](double y_offset) {
    LaserScanData s;
    s.angle_min_rad = -kPi;
    s.angle_increment_rad = 2.0 * kPi / 3600.0;
    s.range_max_m = 12.0;
    s.ranges_m.assign(3600, kNaN);
    for (int i = 0; i < 3600; ++i) {
      const double a = -kPi + i * s.angle_increment_rad;
      const double sn = std::sin(a);
      if (std::abs(sn) < 0.1) continue;
      const double r = (sn > 0 ? 1.02 - y_offset : -1.02 - y_offset) / sn;
      if (r <= 3.0) s.ranges_m[static_cast<std::size_t>(i)] = static_cast<float>(r);
    }
    return s;
  };
  const auto scan = make(0.0);
  slam.addScan(scan, Pose2{}, Eigen::Matrix3d::Zero(), 0);
  std::size_t matched = 0;
  for (int k = 1; k <= 40; ++k) {
    // Odometry: 0.05 m per scan, with a yaw error of 0.1 deg per step the walls correct.
    const Pose2 odom{0.05 * k, 0.0, 0.1 * k * kPi / 180.0};
    const auto r = slam.addScan(scan, odom, Eigen::Matrix3d::Identity() * 1e-4 * k,
                                static_cast<std::int64_t>(k) * 100'000'000);
    if (r.status == UpdateStatus::kMatched) ++matched;
  }
  std::printf("after 2 m: x %.3f y %.3f yaw %.2f deg (%zu matched)\n", slam.pose().x, slam.pose().y,
              slam.pose().yaw * 180.0 / kPi, matched);
  EXPECT_EQ(matched, 40U);
  // A match-only estimate stays near 0; the odometry's 2 m come through (within 5 %: the
  // walls' cells still give the score a slight pull back, about 2 mm per scan).
  EXPECT_NEAR(slam.pose().x, 2.0, 0.1) << "the odometry carries x";
  EXPECT_NEAR(slam.pose().y, 0.0, 0.02);
  EXPECT_NEAR(slam.pose().yaw, 0.0, 0.5 * kPi / 180.0) << "the walls correct yaw (odom: 4 deg)";
  const Pose2 m2o = slam.mapToOdom();
  EXPECT_NEAR(std::abs(m2o.yaw), 4.0 * kPi / 180.0, 0.5 * kPi / 180.0);
}

TEST(Slam, BadInputIsRejectedAndCounted) {
  Slam slam(SlamParams{});
  const auto s = scan360(5.0F);
  EXPECT_EQ(slam.addScan(s, Pose2{}, Eigen::Matrix3d::Zero(), 100).status,
            UpdateStatus::kInitialized);
  EXPECT_EQ(slam.addScan(s, Pose2{}, Eigen::Matrix3d::Zero(), 50).status, UpdateStatus::kRejected)
      << "time backwards";
  EXPECT_EQ(slam.addScan(s, Pose2{std::nan(""), 0, 0}, Eigen::Matrix3d::Zero(), 200).status,
            UpdateStatus::kRejected);
  EXPECT_EQ(slam.addScan(LaserScanData{}, Pose2{}, Eigen::Matrix3d::Zero(), 200).status,
            UpdateStatus::kRejected);
  EXPECT_EQ(slam.counters().rejected, 3U);
}

TEST(SlamParams, ValidateNamesTheProblem) {
  SlamParams p;
  EXPECT_TRUE(p.validate().empty());
  p.map.resolution_m = 0.0;
  p.matcher.sigma_m = -1.0;
  p.min_travel_m = std::nan("");
  std::string all;
  for (const auto& m : p.validate())
    all += m + "\n";
  EXPECT_NE(all.find("map.resolution_m"), std::string::npos) << all;
  EXPECT_NE(all.find("matcher.sigma_m"), std::string::npos) << all;
  EXPECT_NE(all.find("min_travel_m"), std::string::npos) << all;
  EXPECT_THROW(Slam{p}, std::invalid_argument);
}

}  // namespace
