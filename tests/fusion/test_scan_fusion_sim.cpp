// Scan fusion on simulated data, through the closed-loop harness (issue 11 merge acceptance):
// coverage and blocked sectors, a straight wall while turning at 1 rad/s (de-skew), the
// low_obstacle box from the depth camera, +inf kept apart from dropped rays, bad input counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "amr/fusion/scan_merger.hpp"
#include "amr/harness/harness.hpp"
#include "amr/robot_model/blocked_sectors.hpp"

namespace {

using amr::fusion::AddStatus;
using amr::fusion::MergeOutput;
using amr::fusion::MergeStatus;
using amr::fusion::ScanMerger;
using amr::fusion::ScanMergerParams;
using amr::harness::Harness;
using amr::harness::HarnessConfig;

constexpr double kPi = 3.14159265358979323846;

HarnessConfig scenario(const std::string& name, bool exact_lidar) {
  HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
  if (exact_lidar) {
    c.world.lidar.range_noise_std_m = 0.0;
    c.world.lidar.dropout_probability = 0.0;
  }
  return c;
}

// The fusion parameters a node derives from the URDF: both lidars with their chassis shadow,
// both depth cameras.
ScanMergerParams fromModel(const Harness& h, bool deskew = true,
                           const std::vector<std::string>& lidars = {"lidar_front", "lidar_rear"}) {
  ScanMergerParams p;
  for (const auto& frame : lidars) {
    const auto mount = h.robotModel().fixedTransform("base_link", frame);
    EXPECT_TRUE(mount.has_value()) << frame;
    p.lidars.push_back({frame, amr::robot_model::lidarBlockedSectors(h.robotModel(), *mount)});
  }
  p.camera_frames = {"camera_front_depth_optical_frame", "camera_rear_depth_optical_frame"};
  p.deskew = deskew;
  return p;
}

// The scan-fusion stage: every scan and image of a step into the merger, then one merge.
class FusionStage : public amr::harness::Stage {
 public:
  explicit FusionStage(ScanMergerParams params) : merger(std::move(params)) {}
  std::string_view name() const override { return "scan_fusion"; }
  void onStep(const amr::harness::StepOutput& step, Harness& h) override {
    for (const auto& s : step.scans) {
      auto scan = s;
      if (edit_scan) edit_scan(scan);
      merger.addScan(scan);
    }
    for (const auto& d : step.depth) {
      amr::fusion::CameraIntrinsics k{d.width, d.height, d.fx, d.fy, d.cx, d.cy};
      merger.addDepth({d.frame_id, d.stamp_ns, d.width, d.height, d.depth_mm}, k);
    }
    MergeOutput out;
    if (merger.merge(h.timeNs(), h.tf(), out) == MergeStatus::kOk) {
      outputs.push_back(std::move(out));
      truth.push_back(h.world().truth().pose);
    }
  }
  ScanMerger merger;
  std::function<void(amr::geometry::LaserScanData&)> edit_scan;
  std::vector<MergeOutput> outputs;
  std::vector<amr::geometry::Pose2> truth;  // at the step that produced each output
};

std::size_t countIf(const std::vector<float>& r, bool (*f)(float)) {
  return static_cast<std::size_t>(std::count_if(r.begin(), r.end(), f));
}

TEST(ScanFusionSim, CoversAllRoundAndBlockedSectorsNeverClear) {
  Harness h(scenario("low_obstacle", false));
  auto both = std::make_shared<FusionStage>(fromModel(h));
  // The front lidar alone, with and without its blocked sector.
  auto p_front = fromModel(h, true, {"lidar_front"});
  p_front.camera_frames.clear();
  auto front = std::make_shared<FusionStage>(p_front);
  auto p_naive = p_front;
  p_naive.lidars[0].blocked_sectors_rad.clear();
  auto naive = std::make_shared<FusionStage>(p_naive);
  for (auto& s : {both, front, naive})
    h.addStage(s);
  h.runFor(1.0);
  ASSERT_GE(both->outputs.size(), 10U);
  ASSERT_GE(front->outputs.size(), 5U);

  const auto& merged = both->outputs.back().scan.ranges_m;
  const std::size_t no_info = countIf(merged, [](float r) { return std::isnan(r); });
  std::printf("two lidars: %zu of %zu bins without information\n", no_info, merged.size());
  EXPECT_LE(no_info, merged.size() / 100) << "two lidars see all round";

  // The front lidar's shadow (bearings from base_footprint) is NaN, never +inf; the naive
  // merge turns the simulator's "+inf" there into free space.
  const auto& sectors = front->merger.params().lidars[0].blocked_sectors_rad;
  const auto mount = h.robotModel().fixedTransform("base_footprint", "lidar_front").value();
  std::size_t shadow_bins = 0;
  std::size_t naive_free = 0;
  const auto& fr = front->outputs.back().scan;
  const auto& nr = naive->outputs.back().scan;
  for (std::size_t b = 0; b < fr.ranges_m.size(); ++b) {
    const double a = fr.angle_min_rad + static_cast<double>(b) * fr.angle_increment_rad;
    // A far point on this bearing from the base, seen from the lidar.
    const Eigen::Vector3d in_lidar =
        mount.inverse() *
        Eigen::Vector3d(10.0 * std::cos(a), 10.0 * std::sin(a), mount.translation().z());
    const double bearing = std::atan2(in_lidar.y(), in_lidar.x());
    bool blocked = false;
    for (const auto& [from, to] : sectors)
      blocked = blocked || (bearing > from + 0.02 && bearing < to - 0.02);
    if (!blocked) continue;
    ++shadow_bins;
    EXPECT_FALSE(std::isinf(fr.ranges_m[b])) << "bin " << b << " in the shadow claims free";
    EXPECT_FALSE(std::isfinite(fr.ranges_m[b]) && fr.ranges_m[b] > 1.0F) << "bin " << b;
    if (std::isinf(nr.ranges_m[b])) ++naive_free;
  }
  std::printf("front lidar shadow: %zu bins; the naive merge calls %zu of them free\n", shadow_bins,
              naive_free);
  EXPECT_GT(shadow_bins, 60U);  // about 80 deg at 1 deg
  EXPECT_GT(naive_free, shadow_bins / 2) << "the test must be able to see the difference";
  EXPECT_GT(front->merger.inputCounters()[0].rays_blocked, 0U);
}

// RMS distance of points to their total-least-squares line.
double lineResidual(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts)
    mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : pts)
    cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  return std::sqrt(std::max(0.0, es.eigenvalues()(0)));
}

// The left corridor wall (map y = 1.0) between map x 1.5 and 12, in each output while turning.
double worstWallResidual(const FusionStage& stage, std::size_t from_output, std::size_t* used) {
  double worst = 0.0;
  *used = 0;
  for (std::size_t i = from_output; i < stage.outputs.size(); ++i) {
    const auto& pose = stage.truth[i];
    std::vector<Eigen::Vector2d> wall;
    for (const auto& q : stage.outputs[i].points) {
      const double c = std::cos(pose.yaw);
      const double s = std::sin(pose.yaw);
      const double mx = pose.x + c * q.x - s * q.y;
      const double my = pose.y + s * q.x + c * q.y;
      // Selection only (the fit is in base_footprint): the wall face, without the door gap
      // at map x 4.5 .. 5.5 and its jambs.
      const bool door = mx > 4.3 && mx < 5.7;
      if (mx > 1.5 && mx < 12.0 && !door && my > 0.9 && my < 1.1) wall.emplace_back(q.x, q.y);
    }
    if (wall.size() < 20) continue;
    ++*used;
    worst = std::max(worst, lineResidual(wall));
  }
  return worst;
}

TEST(ScanFusionSim, WallSeenWhileTurningIsStraight) {
  Harness h(scenario("low_obstacle", true));
  // Lidars only: the depth points' noise (5 mm at 1 m, growing as z^2) is not what is measured.
  auto p_deskewed = fromModel(h, true);
  p_deskewed.camera_frames.clear();
  auto p_skewed = p_deskewed;
  p_skewed.deskew = false;
  auto deskewed = std::make_shared<FusionStage>(p_deskewed);
  auto skewed = std::make_shared<FusionStage>(p_skewed);
  h.addStage(deskewed);
  h.addStage(skewed);
  h.setCommandSource([](double, const Harness&) { return amr::geometry::Twist2{0.0, 0.0, 1.0}; });
  h.runFor(1.0);  // spin up to 1 rad/s (2 rad/s^2)
  const std::size_t start_d = deskewed->outputs.size();
  const std::size_t start_s = skewed->outputs.size();
  h.runFor(6.3);  // a full turn at 1 rad/s
  std::size_t used_d = 0;
  std::size_t used_s = 0;
  const double with = worstWallResidual(*deskewed, start_d, &used_d);
  const double without = worstWallResidual(*skewed, start_s, &used_s);
  std::printf(
      "wall line-fit residual while turning at 1 rad/s (worst of %zu / %zu merges): "
      "%.2f cm with de-skew, %.2f cm without\n",
      used_d, used_s, 100.0 * with, 100.0 * without);
  ASSERT_GE(used_d, 5U);
  EXPECT_LE(with, 0.02);
  EXPECT_GT(without, 2.0 * with) << "de-skew must make the difference visible";
}

TEST(ScanFusionSim, LowBoxAppearsFromTheDepthCamera) {
  Harness h(scenario("low_obstacle", false));
  // In front of the box: its near face is at x = 7.8 m, the robot at 6.0 m -> 1.8 m.
  h.world().setRobotPose({6.0, 0.0, 0.0});
  auto fused = std::make_shared<FusionStage>(fromModel(h));
  auto p_lidar = fromModel(h);
  p_lidar.camera_frames.clear();
  auto lidar_only = std::make_shared<FusionStage>(p_lidar);
  h.addStage(fused);
  h.addStage(lidar_only);
  h.runFor(1.0);
  ASSERT_FALSE(fused->outputs.empty());
  const auto& scan = fused->outputs.back().scan;
  const auto& lidar_scan = lidar_only->outputs.back().scan;
  const auto bin0 = static_cast<std::size_t>(std::floor(kPi / scan.angle_increment_rad));
  std::vector<double> ahead;  // x of the nearest return per bin within +-8 deg
  for (std::size_t b = bin0 - 8; b <= bin0 + 8; ++b) {
    const double a = scan.angle_min_rad + static_cast<double>(b) * scan.angle_increment_rad;
    if (std::isfinite(scan.ranges_m[b])) ahead.push_back(scan.ranges_m[b] * std::cos(a));
  }
  ASSERT_GE(ahead.size(), 12U);
  std::sort(ahead.begin(), ahead.end());
  const double median = ahead[ahead.size() / 2];
  std::printf(
      "low box ahead: fused %.3f m (median of %zu bins, bin 0: %.3f m), lidar only %.3f m\n",
      median, ahead.size(), scan.ranges_m[bin0], lidar_scan.ranges_m[bin0]);
  EXPECT_NEAR(median, 1.8, 0.05);
  EXPECT_NEAR(scan.ranges_m[bin0], 1.8, 0.05);
  EXPECT_FALSE(lidar_scan.ranges_m[bin0] < 2.5F) << "the lidars must not see the low box";
}

TEST(ScanFusionSim, FreeRayStaysDistinctFromADroppedOne) {
  Harness h(scenario("low_obstacle", true));
  auto p = fromModel(h, true, {"lidar_front"});
  p.camera_frames.clear();
  auto edited = std::make_shared<FusionStage>(p);
  auto reference = std::make_shared<FusionStage>(p);
  // NaN in a sector the front lidar sees well (left, 60..90 deg of its own frame: the wall).
  edited->edit_scan = [](amr::geometry::LaserScanData& s) {
    for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
      const double a = s.angle_min_rad + static_cast<double>(i) * s.angle_increment_rad;
      if (a > 60.0 * kPi / 180.0 && a < 90.0 * kPi / 180.0)
        s.ranges_m[i] = std::numeric_limits<float>::quiet_NaN();
    }
  };
  h.addStage(edited);
  h.addStage(reference);
  h.runFor(1.0);
  ASSERT_FALSE(edited->outputs.empty());
  const auto& scan = edited->outputs.back().scan;
  const auto& ref = reference->outputs.back().scan;
  // Down the corridor (+x) nothing is within 12 m: +inf, "free to range_max".
  const auto bin0 = static_cast<std::size_t>(std::floor(kPi / scan.angle_increment_rad));
  EXPECT_TRUE(std::isinf(scan.ranges_m[bin0]) && scan.ranges_m[bin0] > 0) << scan.ranges_m[bin0];
  // Where the dropped rays were, no information: NaN, never +inf.
  std::size_t dropped_bins = 0;
  for (std::size_t b = bin0 + 30; b < bin0 + 90; ++b) {  // 30 .. 90 deg from the base
    EXPECT_FALSE(std::isinf(scan.ranges_m[b])) << "bin " << b;
    if (std::isnan(scan.ranges_m[b]) && std::isfinite(ref.ranges_m[b])) ++dropped_bins;
  }
  std::printf("+inf down the corridor; %zu bins without information where rays were NaN\n",
              dropped_bins);
  EXPECT_GT(dropped_bins, 5U);
  const auto& c = edited->merger.inputCounters()[0];
  EXPECT_GT(c.rays_free, 0U);
  EXPECT_GT(c.rays_nan, 0U);
}

TEST(ScanFusionSim, BadInputIsDroppedCountedAndTheOutputKeepsFlowing) {
  Harness h(scenario("low_obstacle", false));
  auto stage = std::make_shared<FusionStage>(fromModel(h));
  int n = 0;
  stage->edit_scan = [&n](amr::geometry::LaserScanData& s) {
    switch (n++ % 4) {
      case 0:
        s.ranges_m.assign(s.ranges_m.size(), std::numeric_limits<float>::quiet_NaN());
        break;
      case 1:
        s.ranges_m.clear();
        break;
      case 2:
        s.frame_id = "laser";
        break;
      default:
        break;
    }
  };
  h.addStage(stage);
  h.runFor(3.0);
  const auto& front = stage->merger.inputCounters()[0];
  const auto& rear = stage->merger.inputCounters()[1];
  EXPECT_GT(front.empty + rear.empty, 0U);
  EXPECT_GT(front.rays_nan + rear.rays_nan, 0U);
  EXPECT_GT(stage->merger.counters().wrong_frame, 0U);
  EXPECT_GE(stage->outputs.size(), 8U) << "the good quarter still produces output";
  // A CameraInfo for another image size is refused, the image is not used.
  const auto d = h.world().renderDepth(0);
  amr::fusion::CameraIntrinsics k{d.width * 2, d.height * 2, d.fx, d.fy, d.cx, d.cy};
  EXPECT_EQ(stage->merger.addDepth({d.frame_id, d.stamp_ns, d.width, d.height, d.depth_mm}, k),
            AddStatus::kCameraInfoMismatch);
  EXPECT_EQ(stage->merger.inputCounters()[2].camera_info_mismatch, 1U);
}

}  // namespace
