// Localization acceptance through the closed-loop harness on both shipped maps (issue 12): the
// simulated wheel odometry and both lidars (merged into one base_footprint scan by
// amr::fusion::ScanMerger, as amr_scan_fusion does) feed the localizer, always with the default
// LocalizerParams (only the seed varies); errors are against the World's ground truth at each
// scan's stamp. Per map: tracking over a 2-minute drive, recovery from a 5 m kidnap; on office
// convergence from a uniform belief, on cim_lab what a uniform belief does in the symmetric
// corridor (and what it reports); on narrow_passage tracking through (and standing in) the gap
// between two unmapped blocks. Cameras are off: the localizer uses the lidars only.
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

HarnessConfig scenario(const std::string& file_from_source_dir, std::uint64_t seed) {
  HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/" + file_from_source_dir;
  c.seed = seed;
  c.world.camera.enabled = false;  // the localizer uses the lidars only
  return c;
}
HarnessConfig emptyCimLab(std::uint64_t seed) {
  return scenario("tests/localization/cim_lab_empty.yaml", seed);
}
HarnessConfig officeTour(std::uint64_t seed) {
  return scenario("config/scenarios/office_tour.yaml", seed);
}
HarnessConfig officePerson(std::uint64_t seed) {
  return scenario("config/scenarios/office_person.yaml", seed);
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

// The shipped defaults: one parameter set for every map and case; only the seed is the run's.
LocalizerParams defaultsWithSeed(const Harness& h) {
  LocalizerParams p;
  p.seed = h.config().seed.value_or(1);
  return p;
}

Eigen::Matrix3d initialCovariance() {
  return Eigen::Vector3d(0.2 * 0.2, 0.2 * 0.2, 0.1 * 0.1).asDiagonal();
}

struct Rms {
  double position_m = 0.0;
  double yaw_deg = 0.0;
  double max_m = 0.0;
};
Rms rmsOf(const std::vector<Sample>& samples) {
  Rms r;
  double se = 0.0;
  double sy = 0.0;
  for (const auto& s : samples) {
    se += s.error_m * s.error_m;
    sy += s.yaw_error_rad * s.yaw_error_rad;
    r.max_m = std::max(r.max_m, s.error_m);
  }
  const double n = static_cast<double>(samples.size());
  r.position_m = std::sqrt(se / n);
  r.yaw_deg = std::sqrt(sy / n) * 180.0 / kPi;
  return r;
}

// Tracking from a start pose known to 0.2 m / 0.1 rad over a 120 s drive; prints the figures.
void expectTracking(const char* map_name, Harness& h, const Pose2& start,
                    std::vector<Pose2> route_points, double min_path_m) {
  auto stage = std::make_shared<LocalizationStage>(h, defaultsWithSeed(h));
  ASSERT_EQ(stage->localizer.setInitialPose(start, initialCovariance()), Status::kOk);
  h.addStage(stage);
  auto route = std::make_shared<Route>(std::move(route_points));
  drive(h, route);
  h.runFor(120.0);
  ASSERT_GT(stage->samples.size(), 200U);
  const Rms r = rmsOf(stage->samples);
  const Pose2 end = h.world().truth().pose;
  std::printf(
      "%s tracking, 120 s, %zu updates, true path %.1f m, ends at (%.2f, %.2f): "
      "RMS %.3f m, %.2f deg, max %.3f m, %zu particles at the end\n",
      map_name, stage->samples.size(), h.metrics()["path_length_m"], end.x, end.y, r.position_m,
      r.yaw_deg, r.max_m, stage->samples.back().particles);
  EXPECT_GT(h.metrics()["path_length_m"], min_path_m) << "the drive must cover the route";
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  EXPECT_LE(r.position_m, 0.08);
  EXPECT_LE(r.yaw_deg, 2.0);
}

// Tracks along `before` for `before_s`, teleports the robot by `jump` (map frame), then drives
// `after` for 30 s: recovered once the error is below 0.3 m, and it must stay below.
void expectKidnapRecovery(const char* map_name, Harness& h, const Pose2& start,
                          std::vector<Pose2> before, double before_s, const Eigen::Vector2d& jump,
                          std::vector<Pose2> after) {
  auto stage = std::make_shared<LocalizationStage>(h, defaultsWithSeed(h));
  ASSERT_EQ(stage->localizer.setInitialPose(start, initialCovariance()), Status::kOk);
  h.addStage(stage);
  drive(h, std::make_shared<Route>(std::move(before)));
  h.runFor(before_s);
  ASSERT_FALSE(stage->samples.empty());
  ASSERT_LT(stage->samples.back().error_m, 0.1) << "tracking before the kidnap";
  const Pose2 from = h.world().truth().pose;
  h.world().setRobotPose({from.x + jump.x(), from.y + jump.y(), from.yaw});
  const double t_kidnap = h.timeS();
  drive(h, std::make_shared<Route>(std::move(after)));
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
      "%s kidnap (%.1f m, (%.1f, %.1f) -> (%.1f, %.1f)): error < 0.3 m after %.1f s; worst "
      "error from 2 s after that to the end (30 s): %.3f m; final %.3f m, %zu particles\n",
      map_name, jump.norm(), from.x, from.y, from.x + jump.x(), from.y + jump.y(),
      recovered_after_s, worst_after_recovery, stage->samples.back().error_m,
      stage->samples.back().particles);
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  ASSERT_GE(recovered_after_s, 0.0) << "never recovered";
  EXPECT_LE(recovered_after_s, 20.0);
  EXPECT_LT(worst_after_recovery, 0.3) << "the recovery held";
}

// The office tour (config/scenarios/office_tour.yaml): N1, N2, S4, then the S3 kitchen, through
// the doors square on, in the corridor's south half past the trolley (y 9.25 .. 9.75).
std::vector<Pose2> officeTourRoute() {
  const double up = kPi / 2.0;
  return {{4.0, 8.7, 0.0},  {4.0, 8.7, up},    {4.0, 14.0, up},   // N1 and back
          {4.0, 8.7, up},   {4.0, 8.7, 0.0},   {10.5, 8.7, 0.0},  //
          {10.5, 8.7, up},  {10.5, 11.0, up},  {11.8, 11.0, up},  // N2, between the desks
          {11.8, 14.1, up}, {12.0, 14.1, 0.0}, {11.8, 14.1, up},  //
          {11.8, 11.0, up}, {10.5, 11.0, up},  {10.5, 8.7, up},   //
          {10.5, 8.7, 0.0}, {19.5, 8.7, 0.0},  {19.5, 8.7, -up},  // past the trolley to S4
          {19.5, 7.0, -up}, {17.2, 7.0, kPi},  {15.6, 7.0, kPi},  //
          {15.6, 5.5, kPi}, {14.0, 5.5, -up},  {14.0, 2.0, -up},  // the south corridor
          {14.0, 2.0, kPi}, {12.0, 2.0, kPi},  {9.0, 2.5, kPi}};  // the S3 kitchen
}

TEST(LocalizationSim, TracksTheCimLabCorridorDownAndBack) {
  Harness h(emptyCimLab(7));
  expectTracking(
      "cim_lab", h, {1.0, 0.0, 0.0},
      {{14.0, 0.2, 0.0}, {26.5, -0.2, 0.0}, {26.5, 0.0, kPi}, {14.0, 0.2, kPi}, {1.5, 0.0, kPi}},
      45.0);
}

TEST(LocalizationSim, TracksAnOfficeTourThroughFourRooms) {
  Harness h(officeTour(5));
  expectTracking("office", h, {1.0, 9.0, 0.0}, officeTourRoute(), 45.0);
}

TEST(LocalizationSim, CimLabRecoversFromAKidnapWithin20s) {
  // 5 m north from the corridor into the N1 lab, between its two tables; then a tour of the room.
  Harness h(emptyCimLab(8));
  expectKidnapRecovery(
      "cim_lab", h, {1.0, 0.0, 0.0}, {{5.0, 0.0, 0.0}}, 12.0, {0.0, 5.0},
      {{5.0, 5.8, 1.0}, {8.8, 5.9, 0.0}, {8.8, 5.9, kPi}, {1.2, 5.9, kPi}, {1.2, 2.2, -1.5}});
}

TEST(LocalizationSim, OfficeRecoversFromAKidnapWithin20s) {
  // office_person: a person walks the main corridor. The robot drives east in the corridor's
  // south half and is carried 5 m south, from the T junction into the south corridor; then it
  // drives down it into the S3 kitchen.
  Harness h(officePerson(6));
  expectKidnapRecovery("office", h, {1.0, 9.0, 0.0}, {{14.0, 8.6, 0.0}}, 30.0, {0.0, -5.0},
                       {{14.0, 3.6, -kPi / 2.0},
                        {14.0, 2.0, -kPi / 2.0},
                        {14.0, 2.0, kPi},
                        {11.0, 2.0, kPi},
                        {8.0, 2.5, kPi}});
}

// narrow_passage (config/scenarios/narrow_passage.yaml): two unmapped 1 x 0.58 m blocks leave a
// 0.80 m gap at x = 10 in the cim_lab corridor. Standing in the gap most beams end on the blocks,
// 0.6 m from any mapped wall, so they explain nothing about the map and must not pull the belief
// onto a pose where they would land on a wall, nor read as a kidnap. The robot drives into the
// gap, shuffles 0.2 m back and forth there, turning, for about 30 s (what a controller creeping
// through does), then drives on: the error must stay below 0.25 m throughout.
TEST(LocalizationSim, KeepsTrackInTheNarrowPassageBetweenUnmappedBlocks) {
  Harness h(scenario("config/scenarios/narrow_passage.yaml", 2));
  auto stage = std::make_shared<LocalizationStage>(h, defaultsWithSeed(h));
  ASSERT_EQ(stage->localizer.setInitialPose({1.0, 0.0, 0.0}, initialCovariance()), Status::kOk);
  h.addStage(stage);
  std::vector<Pose2> points{{9.0, 0.0, 0.0}, {10.0, 0.0, 0.0}};
  for (int k = 0; k < 16; ++k) {  // shuffle 0.2 m either way, turning 0.08 rad
    const double side = k % 2 == 0 ? 1.0 : -1.0;
    points.push_back({10.0 + 0.3 * side, 0.0, 0.08 * side});
  }
  points.push_back({19.0, 0.0, 0.0});
  drive(h, std::make_shared<Route>(std::move(points)));
  h.runFor(80.0);
  ASSERT_GT(stage->samples.size(), 100U);
  double in_gap_s = 0.0;  // time with the robot's centre between the blocks (x 9.5 .. 10.5)
  double last_t = -1.0;
  for (const auto& s : stage->samples) {
    const Pose2 t = stage->truthAt(static_cast<std::int64_t>(s.t_s * 1e9));
    if (last_t >= 0.0 && std::abs(t.x - 10.0) < 0.5) in_gap_s += s.t_s - last_t;
    last_t = s.t_s;
  }
  const Rms r = rmsOf(stage->samples);
  const Pose2 end = h.world().truth().pose;
  std::printf(
      "narrow_passage, 80 s, %zu updates, %.1f s in the gap, ends at (%.2f, %.2f): RMS %.3f m, "
      "%.2f deg, max %.3f m\n",
      stage->samples.size(), in_gap_s, end.x, end.y, r.position_m, r.yaw_deg, r.max_m);
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  EXPECT_GT(in_gap_s, 20.0) << "the robot must stay in the gap";
  EXPECT_GT(end.x, 18.0) << "and drive through it";
  EXPECT_LT(r.max_m, 0.25);
  EXPECT_LE(r.position_m, 0.1);
}

// What a run from a uniform belief did: when the error fell below 0.3 m for good, when the
// reported spread (std, see Sample) first fell below 0.3 m with the error staying below 0.3 m
// from then on, and how many updates were overconfident: wrong by more than 0.3 m with a
// reported std below a third of the error and below 1 m (honest: a wrong estimate says that it
// may be wrong, by about as much, or by metres).
struct GlobalRun {
  double converged_s = -1.0;
  double confident_s = -1.0;
  std::size_t overconfident = 0;
  std::size_t right = 0;
  std::size_t unsure = 0;  // reported std >= 1 m
};
GlobalRun summarize(const std::vector<Sample>& samples, double t0_s) {
  GlobalRun g;
  for (const auto& s : samples) {
    if (g.converged_s < 0.0 && s.error_m < 0.3) g.converged_s = s.t_s - t0_s;
    if (g.converged_s >= 0.0 && s.error_m >= 0.3) g.converged_s = -1.0;  // must stay converged
    if (g.confident_s < 0.0 && s.error_m < 0.3 && s.std_m < 0.3) g.confident_s = s.t_s - t0_s;
    if (s.error_m >= 0.3) g.confident_s = -1.0;
    if (s.error_m > 0.3 && s.std_m < std::min(s.error_m / 3.0, 1.0)) ++g.overconfident;
    if (s.error_m <= 0.3) ++g.right;
    if (s.std_m >= 1.0) ++g.unsure;
  }
  return g;
}
void printRun(const char* what, const std::vector<Sample>& samples, const GlobalRun& g) {
  std::printf("%s:\n  t_s   error_m  reported_std_m  particles\n", what);
  const std::size_t stride = std::max<std::size_t>(1, samples.size() / 10);
  for (std::size_t k = 0; k < samples.size(); k += stride) {
    const auto& s = samples[k];
    std::printf("  %5.1f %8.3f %10.3f %10zu\n", s.t_s, s.error_m, s.std_m, s.particles);
  }
  const auto& last = samples.back();
  std::printf(
      "  converged for good (error < 0.3 m) after %.1f s, and says so (std < 0.3 m) after "
      "%.1f s; end: error %.3f m, std %.3f m; of %zu updates %zu within 0.3 m, %zu with a "
      "reported std >= 1 m, %zu overconfident (wrong, std < min(error / 3, 1 m))\n",
      g.converged_s, g.confident_s, last.error_m, last.std_m, samples.size(), g.right, g.unsure,
      g.overconfident);
}

// From a uniform belief over all of office's free space, driving the tour from its start: the
// error must fall below 0.3 m within 15 s and stay there, and the reported spread with it.
TEST(LocalizationSim, OfficeConvergesFromAUniformBeliefWithin15s) {
  Harness h(officeTour(5));
  auto stage = std::make_shared<LocalizationStage>(h, defaultsWithSeed(h));
  ASSERT_EQ(stage->localizer.setUniform(), Status::kOk);
  h.addStage(stage);
  drive(h, std::make_shared<Route>(officeTourRoute()));
  h.runFor(40.0);
  ASSERT_GT(stage->samples.size(), 50U);
  const GlobalRun g = summarize(stage->samples, 0.0);
  printRun("office uniform belief, 40 s of the tour", stage->samples, g);
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  ASSERT_GE(g.converged_s, 0.0) << "never converged";
  EXPECT_LE(g.converged_s, 15.0);
  ASSERT_GE(g.confident_s, 0.0) << "never reported a small covariance";
  EXPECT_LE(g.confident_s, 15.0);
  EXPECT_EQ(g.overconfident, 0U);
}

// A uniform belief over the whole free space of cim_lab (rooms and corridor) while driving the
// corridor: it looks alike along its axis and mirrored (x -> 28 - x, yaw + pi) but for the door
// positions, so the filter may be right or unsure; what it must never do is report a small
// covariance while it is wrong. From the west end (the end wall and the N1 / S1 doors in view)
// and from the middle of the corridor, where less of the scan tells the two halves apart.
void expectHonestUniform(const char* what, std::uint64_t seed, const Pose2& start,
                         const Pose2& goal) {
  Harness h(emptyCimLab(seed));
  h.world().setRobotPose(start);
  auto stage = std::make_shared<LocalizationStage>(h, defaultsWithSeed(h));
  ASSERT_EQ(stage->localizer.setUniform(), Status::kOk);
  h.addStage(stage);
  drive(h, std::make_shared<Route>(std::vector<Pose2>{goal}));
  h.runFor(40.0);
  ASSERT_GT(stage->samples.size(), 100U);
  const GlobalRun g = summarize(stage->samples, 0.0);
  printRun(what, stage->samples, g);
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  EXPECT_EQ(g.overconfident, 0U) << "confident and wrong";
}

TEST(LocalizationSim, UniformBeliefInTheSymmetricCorridorNeverClaimsFalseConfidence) {
  expectHonestUniform("cim_lab uniform belief, from the west end (1, 0) driving east", 9,
                      {1.0, 0.0, 0.0}, {26.5, 0.0, 0.0});
  expectHonestUniform("cim_lab uniform belief, from mid-corridor (12, 0) driving east", 10,
                      {12.0, 0.0, 0.0}, {26.5, 0.0, 0.0});
}

}  // namespace
