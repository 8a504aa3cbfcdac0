// Localization acceptance through the closed-loop harness on cim_lab (issue 12): the simulated
// wheel odometry and both lidars (merged into one base_footprint scan by amr::fusion::ScanMerger,
// as amr_scan_fusion does) feed the localizer; errors are against the World's ground truth at
// each scan's stamp. Tracking over a 2-minute drive down the corridor and back, recovery from a
// 5 m kidnap, and what a uniform belief does in the symmetric corridor (and what it reports).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "amr/fusion/scan_merger.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/harness/harness.hpp"
#include "amr/localization/monte_carlo_localizer.hpp"
#include "amr/robot_model/blocked_sectors.hpp"

namespace {

using amr::geometry::Pose2;
using amr::harness::Harness;
using amr::harness::HarnessConfig;
using amr::localization::LocalizerParams;
using amr::localization::MonteCarloLocalizer;
using amr::localization::Status;

constexpr double kPi = 3.14159265358979323846;

HarnessConfig emptyCimLab(std::uint64_t seed) {
  HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/tests/localization/cim_lab_empty.yaml";
  c.seed = seed;
  c.world.camera.enabled = false;  // the localizer uses the lidars only
  return c;
}

amr::fusion::ScanMergerParams lidarsFromModel(const Harness& h) {
  amr::fusion::ScanMergerParams p;
  for (const char* frame : {"lidar_front", "lidar_rear"}) {
    const auto mount = h.robotModel().fixedTransform("base_link", frame);
    EXPECT_TRUE(mount.has_value()) << frame;
    p.lidars.push_back({frame, amr::robot_model::lidarBlockedSectors(h.robotModel(), *mount)});
  }
  p.camera_frames.clear();
  return p;
}

struct Sample {
  double t_s = 0.0;
  double error_m = 0.0;
  double yaw_error_rad = 0.0;
  double std_m = 0.0;  // sqrt of the largest eigenvalue of the reported x-y covariance
  std::size_t particles = 0;
};

// The localization stage: odometry into predict() up to each merged scan's stamp (the pose at
// the stamp interpolated), then update(); one Sample per used scan.
class LocalizationStage : public amr::harness::Stage {
 public:
  LocalizationStage(const Harness& h, LocalizerParams params)
      : merger(lidarsFromModel(h)), localizer(params) {
    EXPECT_EQ(localizer.setMap(h.world().map()), Status::kOk);
  }
  std::string_view name() const override { return "localization"; }
  void onStep(const amr::harness::StepOutput& out, Harness& h) override {
    truth[out.time_ns] = h.world().truth().pose;
    for (const auto& o : out.odometry)
      odom.push_back(o);
    for (const auto& s : out.scans)
      merger.addScan(s);
    amr::fusion::MergeOutput merged;
    if (merger.merge(h.timeNs(), h.tf(), merged) != amr::fusion::MergeStatus::kOk) return;
    const std::int64_t t = merged.scan.stamp_ns;
    while (!odom.empty() && odom.front().stamp_ns <= t) {
      last = odom.front();
      odom.pop_front();
      EXPECT_EQ(localizer.predict(last->pose, last->stamp_ns), Status::kOk);
    }
    if (!last) return;
    if (!odom.empty() && last->stamp_ns < t) {
      const double r = static_cast<double>(t - last->stamp_ns) /
                       static_cast<double>(odom.front().stamp_ns - last->stamp_ns);
      EXPECT_EQ(localizer.predict(amr::geometry::interpolate(last->pose, odom.front().pose, r), t),
                Status::kOk);
    }
    const Status st = localizer.update(merged.scan, t);
    if (st != Status::kOk) return;
    const auto e = localizer.estimate();
    const Pose2 tr = truthAt(t);
    Sample s;
    s.t_s = static_cast<double>(t) * 1e-9;
    s.error_m = std::hypot(e.pose.x - tr.x, e.pose.y - tr.y);
    s.yaw_error_rad = std::abs(amr::geometry::angleDifference(e.pose.yaw, tr.yaw));
    s.std_m =
        std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(e.covariance.topLeftCorner<2, 2>())
                      .eigenvalues()
                      .maxCoeff());
    s.particles = localizer.particles().size();
    samples.push_back(s);
  }
  Pose2 truthAt(std::int64_t t) const {
    auto it = truth.lower_bound(t);
    if (it == truth.end()) return truth.rbegin()->second;
    if (it == truth.begin() || it->first == t) return it->second;
    const auto prev = std::prev(it);
    const double r =
        static_cast<double>(t - prev->first) / static_cast<double>(it->first - prev->first);
    return amr::geometry::interpolate(prev->second, it->second, r);
  }

  amr::fusion::ScanMerger merger;
  MonteCarloLocalizer localizer;
  std::map<std::int64_t, Pose2> truth;
  std::deque<amr::simulation::OdometryData> odom;
  std::optional<amr::simulation::OdometryData> last;
  std::vector<Sample> samples;
};

// A waypoint follower on the ground truth (the test drives; the localizer is what is tested):
// holonomic P control towards each point, facing along the way, 0.5 m/s.
class Route {
 public:
  explicit Route(std::vector<Pose2> points) : points_(std::move(points)) {}
  amr::geometry::Twist2 operator()(const Pose2& p) {
    if (i_ >= points_.size()) return {};
    const Pose2& g = points_[i_];
    const Eigen::Vector2d d(g.x - p.x, g.y - p.y);
    const double yaw_err = amr::geometry::angleDifference(g.yaw, p.yaw);
    if (d.norm() < 0.1 && std::abs(yaw_err) < 0.1) {
      ++i_;
      return {};
    }
    const Eigen::Vector2d body = Eigen::Rotation2Dd(-p.yaw) * d;
    const double v = std::min(0.5, 1.0 * d.norm());
    const Eigen::Vector2d vb =
        d.norm() > 1e-6 ? Eigen::Vector2d(body.normalized() * v) : Eigen::Vector2d::Zero();
    return {vb.x(), vb.y(), std::clamp(1.5 * yaw_err, -0.8, 0.8)};
  }
  bool done() const { return i_ >= points_.size(); }

 private:
  std::vector<Pose2> points_;
  std::size_t i_ = 0;
};

void drive(Harness& h, const std::shared_ptr<Route>& route) {
  h.setCommandSource(
      [route](double, const Harness& hh) { return (*route)(hh.world().truth().pose); });
}

Eigen::Matrix3d initialCovariance() {
  return Eigen::Vector3d(0.2 * 0.2, 0.2 * 0.2, 0.1 * 0.1).asDiagonal();
}

TEST(LocalizationSim, TracksTheCimLabCorridorDownAndBack) {
  Harness h(emptyCimLab(7));
  auto stage = std::make_shared<LocalizationStage>(h, LocalizerParams{});
  ASSERT_EQ(stage->localizer.setInitialPose({1.0, 0.0, 0.0}, initialCovariance()), Status::kOk);
  h.addStage(stage);
  auto route = std::make_shared<Route>(std::vector<Pose2>{
      {14.0, 0.2, 0.0}, {26.5, -0.2, 0.0}, {26.5, 0.0, kPi}, {14.0, 0.2, kPi}, {1.5, 0.0, kPi}});
  drive(h, route);
  h.runFor(120.0);
  ASSERT_GT(stage->samples.size(), 200U);
  double se = 0.0;
  double sy = 0.0;
  double max_e = 0.0;
  for (const auto& s : stage->samples) {
    se += s.error_m * s.error_m;
    sy += s.yaw_error_rad * s.yaw_error_rad;
    max_e = std::max(max_e, s.error_m);
  }
  const double n = static_cast<double>(stage->samples.size());
  const double rms = std::sqrt(se / n);
  const double rms_yaw_deg = std::sqrt(sy / n) * 180.0 / kPi;
  const Pose2 end = h.world().truth().pose;
  std::printf(
      "cim_lab tracking, 120 s, %zu updates, true path %.1f m, ends at (%.2f, %.2f): "
      "RMS %.3f m, %.2f deg, max %.3f m, %zu particles at the end\n",
      stage->samples.size(), h.metrics()["path_length_m"], end.x, end.y, rms, rms_yaw_deg, max_e,
      stage->samples.back().particles);
  EXPECT_GT(h.metrics()["path_length_m"], 45.0) << "the drive must go down and back";
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  EXPECT_LE(rms, 0.08);
  EXPECT_LE(rms_yaw_deg, 2.0);
}

TEST(LocalizationSim, RecoversFromAKidnapWithin20s) {
  Harness h(emptyCimLab(8));
  auto stage = std::make_shared<LocalizationStage>(h, LocalizerParams{});
  ASSERT_EQ(stage->localizer.setInitialPose({1.0, 0.0, 0.0}, initialCovariance()), Status::kOk);
  h.addStage(stage);
  auto route = std::make_shared<Route>(std::vector<Pose2>{{5.0, 0.0, 0.0}});
  drive(h, route);
  h.runFor(12.0);
  ASSERT_FALSE(stage->samples.empty());
  ASSERT_LT(stage->samples.back().error_m, 0.1) << "tracking before the kidnap";
  // 5 m north into the N1 lab, between its two tables; then a tour of the room.
  const Pose2 before = h.world().truth().pose;
  h.world().setRobotPose({before.x, before.y + 5.0, before.yaw});
  const double t_kidnap = h.timeS();
  auto room = std::make_shared<Route>(std::vector<Pose2>{
      {5.0, 5.8, 1.0}, {8.8, 5.9, 0.0}, {8.8, 5.9, kPi}, {1.2, 5.9, kPi}, {1.2, 2.2, -1.5}});
  drive(h, room);
  h.runFor(30.0);
  double recovered_after_s = -1.0;
  double worst_after_recovery = 0.0;
  for (const auto& s : stage->samples) {
    if (s.t_s <= t_kidnap) continue;
    if (recovered_after_s < 0.0 && s.error_m < 0.3) recovered_after_s = s.t_s - t_kidnap;
    if (recovered_after_s >= 0.0 && s.t_s - t_kidnap > recovered_after_s + 2.0)
      worst_after_recovery = std::max(worst_after_recovery, s.error_m);
  }
  std::printf(
      "kidnap (5 m, corridor -> N1 lab): error < 0.3 m after %.1f s; worst error from 2 s "
      "after that to the end (30 s): %.3f m; final %.3f m, %zu particles\n",
      recovered_after_s, worst_after_recovery, stage->samples.back().error_m,
      stage->samples.back().particles);
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  ASSERT_GE(recovered_after_s, 0.0) << "never recovered";
  EXPECT_LE(recovered_after_s, 20.0);
  EXPECT_LT(worst_after_recovery, 0.3) << "the recovery held";
}

// A uniform belief over the whole free space of cim_lab (rooms and corridor) while driving the
// corridor: the corridor looks alike along its axis and mirrored, so the filter may need long or
// settle late; what it must never do is report a small covariance while it is wrong.
TEST(LocalizationSim, UniformBeliefInTheSymmetricCorridorNeverClaimsFalseConfidence) {
  Harness h(emptyCimLab(9));
  // With the default (no information cap) the filter picks one mirrored hypothesis within
  // seconds and reports centimetres of spread while 20 m wrong; the cap keeps both.
  LocalizerParams params;
  params.ess_floor_ratio = 0.5;
  auto stage = std::make_shared<LocalizationStage>(h, params);
  ASSERT_EQ(stage->localizer.setUniform(), Status::kOk);
  h.addStage(stage);
  auto route = std::make_shared<Route>(std::vector<Pose2>{{26.5, 0.0, 0.0}});
  drive(h, route);
  h.runFor(70.0);
  ASSERT_GT(stage->samples.size(), 100U);
  double converged_s = -1.0;
  std::size_t overconfident = 0;
  for (const auto& s : stage->samples) {
    if (converged_s < 0.0 && s.error_m < 0.3) converged_s = s.t_s;
    if (converged_s >= 0.0 && s.error_m >= 0.3) converged_s = -1.0;  // must stay converged
    // Honest: a wrong estimate comes with a spread of at least a third of its error.
    if (s.error_m > 0.3 && 3.0 * s.std_m < s.error_m) ++overconfident;
  }
  std::printf("uniform belief on cim_lab:\n  t_s   error_m  reported_std_m  particles\n");
  for (std::size_t k = 0; k < stage->samples.size(); k += stage->samples.size() / 12) {
    const auto& s = stage->samples[k];
    std::printf("  %5.1f %8.3f %10.3f %10zu\n", s.t_s, s.error_m, s.std_m, s.particles);
  }
  const auto& last = stage->samples.back();
  std::printf(
      "  end: error %.3f m, std %.3f m; converged for good after %.1f s; %zu of %zu "
      "updates overconfident\n",
      last.error_m, last.std_m, converged_s, overconfident, stage->samples.size());
  EXPECT_EQ(overconfident, 0U);
}

}  // namespace
