// ScanMerger on synthetic scans and images with a hand-filled transform buffer: classification
// of rays (return, +inf, no information), blocked sectors, de-skew, stamps, ages, bad input.
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "amr/fusion/scan_merger.hpp"
#include "amr/geometry/angles.hpp"

namespace {

using amr::fusion::AddStatus;
using amr::fusion::CameraIntrinsics;
using amr::fusion::DepthImageView;
using amr::fusion::InputStatus;
using amr::fusion::MergeOutput;
using amr::fusion::MergeStatus;
using amr::fusion::ScanMerger;
using amr::fusion::ScanMergerParams;
using amr::geometry::LaserScanData;
using amr::geometry::Transform3;

constexpr double kPi = std::numbers::pi;
constexpr std::int64_t kSecond = 1'000'000'000;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Transform3 planar(double x, double y, double yaw) {
  Transform3 t;
  t.translation = {x, y, 0.0};
  t.rotation = amr::geometry::quaternionFromYaw(yaw);
  return t;
}

void setStatic(amr::tf::TransformBuffer& tf, const std::string& parent, const std::string& child,
               const Transform3& t) {
  ASSERT_TRUE(
      amr::tf::isAccepted(tf.setTransform({parent, child, amr::tf::TimePoint(0), t}, true)));
}

void setOdom(amr::tf::TransformBuffer& tf, std::int64_t t_ns, const Transform3& t) {
  ASSERT_TRUE(amr::tf::isAccepted(
      tf.setTransform({"odom", "base_footprint", amr::tf::TimePoint(t_ns), t}, false)));
}

ScanMergerParams params() {
  ScanMergerParams p;
  p.lidars = {{"lidar_a", {}}, {"lidar_b", {}}};
  p.camera_frames = {"cam_optical"};
  p.bin_size_rad = amr::geometry::kPi / 180.0;  // 1 deg
  return p;
}

// 360 rays at 1 deg from -pi, all `range`, in `frame` at `stamp`.
LaserScanData ringScan(const std::string& frame, std::int64_t stamp_ns, float range,
                       double time_increment_s = 0.0) {
  LaserScanData s;
  s.frame_id = frame;
  s.stamp_ns = stamp_ns;
  s.angle_min_rad = -kPi;
  s.angle_increment_rad = kPi / 180.0;
  s.angle_max_rad = -kPi + 359 * s.angle_increment_rad;
  s.time_increment_s = time_increment_s;
  s.scan_time_s = 0.1;
  s.range_min_m = 0.15;
  s.range_max_m = 12.0;
  s.ranges_m.assign(360, range);
  return s;
}

class ScanMergerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    setStatic(tf, "base_footprint", "lidar_a", planar(0.0, 0.0, 0.0));
    setStatic(tf, "base_footprint", "lidar_b", planar(0.0, 0.0, kPi));
    // Optical frame looking along base +x, 0.3 m up: z forward, x right, y down.
    Transform3 cam;
    cam.translation = {0.0, 0.0, 0.3};
    Eigen::Matrix3d r;
    r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    cam.rotation = Eigen::Quaterniond(r);
    setStatic(tf, "base_footprint", "cam_optical", cam);
    for (std::int64_t t = 0; t <= 3 * kSecond; t += kSecond / 100)
      setOdom(tf, t, Transform3{});
  }
  amr::tf::TransformBuffer tf;
  MergeOutput out;
};

std::size_t binAt(const ScanMerger& m, double angle_rad) {
  const double inc = 2 * kPi / static_cast<double>(m.binCount());
  return static_cast<std::size_t>(std::floor((angle_rad + kPi) / inc)) % m.binCount();
}

// The output follows LaserScan's rule: ray b at angle_min + b * angle_increment is the centre of
// the bin its returns fell into, so a consumer places every return within half a bin.
TEST_F(ScanMergerTest, RayAnglesAreBinCentres) {
  ScanMerger m(params());
  ASSERT_EQ(m.addScan(ringScan("lidar_a", kSecond, 5.0F)), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(kSecond, tf, out), MergeStatus::kOk);
  const double inc = 2 * kPi / static_cast<double>(m.binCount());
  EXPECT_NEAR(out.scan.angle_increment_rad, inc, 1e-12);
  EXPECT_NEAR(out.scan.angle_min_rad, -kPi + inc / 2, 1e-12);
  EXPECT_NEAR(out.scan.angle_max_rad, kPi - inc / 2, 1e-9);
  // A return on any bearing is reported within half a bin of where it was seen.
  for (const double bearing : {-kPi + 1e-6, -1.0, 0.0, 0.3, 0.9 * inc, kPi - 1e-6}) {
    const std::size_t b = binAt(m, bearing);
    const double reported = out.scan.angle_min_rad + static_cast<double>(b) * inc;
    EXPECT_LE(std::abs(bearing - reported), inc / 2 + 1e-9) << bearing;
  }
}

TEST_F(ScanMergerTest, NearestReturnPerBinInBaseFrame) {
  ScanMerger m(params());
  auto a = ringScan("lidar_a", kSecond, 5.0F);
  a.ranges_m[180] = 2.0F;  // ray at 0 rad of lidar_a: base +x
  auto b = ringScan("lidar_b", kSecond, 3.0F);
  ASSERT_EQ(m.addScan(a), AddStatus::kAccepted);
  ASSERT_EQ(m.addScan(b), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(kSecond, tf, out), MergeStatus::kOk);
  EXPECT_EQ(out.scan.frame_id, "base_footprint");
  ASSERT_EQ(out.scan.ranges_m.size(), 360U);
  EXPECT_NEAR(out.scan.ranges_m[binAt(m, 0.0005)], 2.0, 1e-5);
  EXPECT_NEAR(out.scan.ranges_m[binAt(m, 1.0)], 3.0, 1e-4);  // lidar_b is nearer elsewhere
  EXPECT_EQ(out.points.size(), 720U);
  EXPECT_EQ(out.inputs[0].status, InputStatus::kUsed);
  EXPECT_EQ(out.inputs[1].status, InputStatus::kUsed);
  EXPECT_EQ(out.inputs[2].status, InputStatus::kMissing);
  // One output per completed revolution: nothing new, nothing out.
  EXPECT_EQ(m.merge(kSecond, tf, out), MergeStatus::kNoInput);
}

TEST_F(ScanMergerTest, FreeRayStaysDistinctFromNoInformation) {
  auto p = params();
  p.lidars = {{"lidar_a", {{0.5, 1.0}}}};  // blocked
  ScanMerger m(p);
  auto a = ringScan("lidar_a", kSecond, kNaN);
  a.ranges_m[180] = kInf;       // 0 rad: nothing within range_max -> may clear
  a.ranges_m[90] = -kInf;       // -pi/2: closer than range_min -> no information
  a.ranges_m[100] = 0.05F;      // below range_min -> out of bounds
  a.ranges_m[110] = 20.0F;      // above range_max -> out of bounds
  a.ranges_m[180 + 43] = kInf;  // 43 deg = 0.75 rad: blocked, even if "+inf"
  a.ranges_m[180 + 90] = 4.0F;  // pi/2: a real return
  ASSERT_EQ(m.addScan(a), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(kSecond, tf, out), MergeStatus::kOk);
  const auto& r = out.scan.ranges_m;
  EXPECT_TRUE(std::isinf(r[binAt(m, 0.0005)]) && r[binAt(m, 0.0005)] > 0);
  EXPECT_TRUE(std::isnan(r[binAt(m, 0.7505)])) << "blocked +inf must not clear";
  EXPECT_TRUE(std::isnan(r[binAt(m, -kPi / 2 + 0.0005)])) << "-inf must not clear";
  EXPECT_TRUE(std::isnan(r[binAt(m, 1.0)])) << "NaN must not clear";
  EXPECT_NEAR(r[binAt(m, kPi / 2 + 0.0005)], 4.0, 1e-4);
  ASSERT_EQ(out.points.size(), 1U) << "only real returns are points";
  const auto& c = m.inputCounters()[0];
  EXPECT_EQ(c.rays_free, 1U);
  EXPECT_EQ(c.rays_too_close, 1U);
  EXPECT_EQ(c.rays_out_of_bounds, 2U);
  EXPECT_EQ(c.rays_blocked, 29U);  // 0.5 .. 1.0 rad at 1 deg: 29 rays (29..57 deg)
  EXPECT_EQ(c.rays_nan, 360U - 1 - 1 - 2 - 29 - 1);
}

TEST_F(ScanMergerTest, BlockedSectorDropsEveryReading) {
  auto p = params();
  p.lidars = {{"lidar_a", {{-kPi, -kPi / 2}}}};
  ScanMerger m(p);
  ASSERT_EQ(m.addScan(ringScan("lidar_a", kSecond, 1.0F)), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(kSecond, tf, out), MergeStatus::kOk);
  for (const auto& q : out.points) {
    const double a = std::atan2(q.y, q.x);
    EXPECT_FALSE(a > -kPi + 1e-6 && a < -kPi / 2 - 1e-6) << a;
  }
  for (std::size_t b = 1; b < 89; ++b)
    EXPECT_TRUE(std::isnan(out.scan.ranges_m[b])) << b;
}

TEST_F(ScanMergerTest, DeskewPlacesEachRayWithThePoseAtItsTime) {
  // The robot turns at 1 rad/s: odom -> base yaw = t - 1 (t in s, from 1 s on).
  amr::tf::TransformBuffer moving;
  setStatic(moving, "base_footprint", "lidar_a", planar(0.0, 0.0, 0.0));
  for (std::int64_t t = kSecond; t <= 2 * kSecond; t += kSecond / 50)
    setOdom(moving, t, planar(0.0, 0.0, static_cast<double>(t - kSecond) / kSecond));
  auto p = params();
  p.lidars = {{"lidar_a", {}}};
  p.camera_frames.clear();
  for (const double increment : {0.1 / 360.0, -0.1 / 360.0}) {
    ScanMerger m(p);
    // A point fixed in odom at (2, 0): ray i is measured at t_i with yaw t_i - 1, so it is seen
    // at bearing -(t_i - 1); put one return where the rotation says it must be.
    LaserScanData s = ringScan("lidar_a", kSecond + kSecond / 2, kNaN, increment);
    const std::size_t i = increment > 0 ? 300 : 60;
    const double t_i = 1.5 + static_cast<double>(i) * increment;
    const double bearing = -(t_i - 1.0);
    const double ray_angle = s.angle_min_rad + static_cast<double>(i) * s.angle_increment_rad;
    s.angle_min_rad += bearing - ray_angle;  // shift the fan so ray i points at the bearing
    s.ranges_m[i] = 2.0F;
    ASSERT_EQ(m.addScan(s), AddStatus::kAccepted);
    ASSERT_EQ(m.merge(2 * kSecond, moving, out), MergeStatus::kOk);
    const std::int64_t end_ns =
        increment > 0 ? s.stamp_ns + std::llround(359 * increment * 1e9) : s.stamp_ns;
    EXPECT_EQ(out.scan.stamp_ns, end_ns) << "stamp: the newest ray";
    const double yaw_out = static_cast<double>(end_ns - kSecond) / kSecond;
    ASSERT_EQ(out.points.size(), 1U);
    // In base at t_out the odom point (2, 0) lies at bearing -yaw_out.
    EXPECT_NEAR(out.points[0].x, 2.0 * std::cos(-yaw_out), 1e-4) << increment;
    EXPECT_NEAR(out.points[0].y, 2.0 * std::sin(-yaw_out), 1e-4) << increment;
    // Without de-skew the ray is placed with the pose at the scan end: off by the turn since.
    auto q = p;
    q.deskew = false;
    ScanMerger skewed(q);
    ASSERT_EQ(skewed.addScan(s), AddStatus::kAccepted);
    ASSERT_EQ(skewed.merge(2 * kSecond, moving, out), MergeStatus::kOk);
    const double miss = std::hypot(out.points[0].x - 2.0 * std::cos(-yaw_out),
                                   out.points[0].y - 2.0 * std::sin(-yaw_out));
    EXPECT_GT(miss, 0.02) << increment;
  }
}

TEST_F(ScanMergerTest, WaitsForOdometryThenClamps) {
  auto p = params();
  p.transform_wait_s = 0.1;
  ScanMerger m(p);
  const std::int64_t late = 3 * kSecond + kSecond / 20;  // odometry ends at 3 s
  ASSERT_EQ(m.addScan(ringScan("lidar_a", late, 1.0F)), AddStatus::kAccepted);
  EXPECT_EQ(m.merge(late + kSecond / 100, tf, out), MergeStatus::kNotReady);
  EXPECT_EQ(m.counters().not_ready, 1U);
  EXPECT_EQ(m.merge(late + kSecond / 5, tf, out), MergeStatus::kOk);
  EXPECT_EQ(m.counters().motion_clamped, 1U);
  EXPECT_TRUE(out.deskewed);
}

// Odometry at 50 Hz up to 2 s, the robot driving 0.5 m/s along odom x while turning at 1 rad/s
// (translation and yaw linear in time, so extrapolating at the newest velocity is exact); a
// scan whose last ray is `past_ns` after the newest odometry, one return from a point fixed in
// odom at (3, 1) seen by a ray `ray_before_end_s` before the last one.
class ScanMergerExtrapolationTest : public ::testing::Test {
 protected:
  static constexpr double kIncrementS = 0.1 / 360.0;
  void SetUp() override {
    setStatic(moving, "base_footprint", "lidar_a", planar(0.0, 0.0, 0.0));
    for (std::int64_t t = kSecond; t <= 2 * kSecond; t += kSecond / 50)
      setOdom(moving, t, pose(t));
    p.lidars = {{"lidar_a", {}}};
    p.camera_frames.clear();
    p.transform_wait_s = 0.1;
    p.max_extrapolation_s = 0.03;
  }
  static Transform3 pose(std::int64_t t_ns) {
    const double t_s = static_cast<double>(t_ns - kSecond) / kSecond;
    return planar(0.5 * t_s, 0.0, t_s);
  }
  // The point (3, 1) of odom in base at t.
  static Eigen::Vector3d seen(std::int64_t t_ns) {
    return pose(t_ns).inverse().toIsometry() * Eigen::Vector3d(3.0, 1.0, 0.0);
  }
  LaserScanData scan(std::int64_t end_ns, std::size_t ray) const {
    const std::int64_t stamp_ns = end_ns - std::llround(359 * kIncrementS * 1e9);
    LaserScanData s = ringScan("lidar_a", stamp_ns, kNaN, kIncrementS);
    const std::int64_t t_ray =
        stamp_ns + std::llround(static_cast<double>(ray) * kIncrementS * 1e9);
    const Eigen::Vector3d q = seen(t_ray);
    const double ray_angle = s.angle_min_rad + static_cast<double>(ray) * s.angle_increment_rad;
    s.angle_min_rad += std::atan2(q.y(), q.x()) - ray_angle;
    s.ranges_m[ray] = static_cast<float>(std::hypot(q.x(), q.y()));
    return s;
  }
  amr::tf::TransformBuffer moving;
  ScanMergerParams p = params();
  MergeOutput out;
};

TEST_F(ScanMergerExtrapolationTest, AScanShortlyPastTheNewestOdometryIsMergedAtOnce) {
  const std::int64_t end_ns = 2 * kSecond + kSecond / 50;  // 20 ms past the newest odometry
  const std::size_t ray = 323;  // 10 ms before the last ray: 10 ms past the newest odometry
  ScanMerger m(p);
  ASSERT_EQ(m.addScan(scan(end_ns, ray)), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(end_ns + kSecond / 1000, moving, out), MergeStatus::kOk);
  EXPECT_EQ(m.counters().motion_extrapolated, 1U);
  EXPECT_EQ(m.counters().not_ready, 0U);
  EXPECT_EQ(m.counters().motion_clamped, 0U);
  EXPECT_TRUE(out.deskewed);
  EXPECT_EQ(out.scan.stamp_ns, end_ns);
  ASSERT_EQ(out.points.size(), 1U);
  const Eigen::Vector3d expected = seen(end_ns);
  EXPECT_NEAR(out.points[0].x, expected.x(), 1e-3);
  EXPECT_NEAR(out.points[0].y, expected.y(), 1e-3);

  // With the newest pose instead (no extrapolation, no wait: clamped) the point is off by the
  // motion of the last 20 ms.
  auto q = p;
  q.max_extrapolation_s = 0.0;
  q.transform_wait_s = 0.0;
  ScanMerger clamped(q);
  ASSERT_EQ(clamped.addScan(scan(end_ns, ray)), AddStatus::kAccepted);
  ASSERT_EQ(clamped.merge(end_ns + kSecond / 1000, moving, out), MergeStatus::kOk);
  EXPECT_EQ(clamped.counters().motion_clamped, 1U);
  ASSERT_EQ(out.points.size(), 1U);
  EXPECT_GT(std::hypot(out.points[0].x - expected.x(), out.points[0].y - expected.y()), 0.01);
}

TEST_F(ScanMergerExtrapolationTest, AScanFartherPastTheNewestOdometryWaitsAsBefore) {
  const std::int64_t end_ns = 2 * kSecond + kSecond / 20;  // 50 ms past, the bound is 30 ms
  ScanMerger m(p);
  ASSERT_EQ(m.addScan(scan(end_ns, 300)), AddStatus::kAccepted);
  EXPECT_EQ(m.merge(end_ns + kSecond / 1000, moving, out), MergeStatus::kNotReady);
  EXPECT_EQ(m.counters().not_ready, 1U);
  EXPECT_EQ(m.counters().motion_extrapolated, 0U);
  // Odometry arrives: merged with measured poses only.
  for (std::int64_t t = 2 * kSecond + kSecond / 50; t <= 2 * kSecond + kSecond / 10;
       t += kSecond / 50)
    setOdom(moving, t, pose(t));
  ASSERT_EQ(m.merge(end_ns + kSecond / 100, moving, out), MergeStatus::kOk);
  EXPECT_EQ(m.counters().motion_extrapolated, 0U);
  EXPECT_EQ(m.counters().motion_clamped, 0U);
  ASSERT_EQ(out.points.size(), 1U);
  const Eigen::Vector3d expected = seen(end_ns);
  EXPECT_NEAR(out.points[0].x, expected.x(), 1e-3);
  EXPECT_NEAR(out.points[0].y, expected.y(), 1e-3);
}

TEST_F(ScanMergerExtrapolationTest, OneOdometrySampleGivesNoVelocityAndWaits) {
  amr::tf::TransformBuffer single;
  setStatic(single, "base_footprint", "lidar_a", planar(0.0, 0.0, 0.0));
  setOdom(single, 2 * kSecond, pose(2 * kSecond));
  const std::int64_t end_ns = 2 * kSecond + kSecond / 100;
  ScanMerger m(p);
  ASSERT_EQ(m.addScan(scan(end_ns, 300)), AddStatus::kAccepted);
  EXPECT_EQ(m.merge(end_ns + kSecond / 1000, single, out), MergeStatus::kNotReady);
  EXPECT_EQ(m.counters().motion_extrapolated, 0U);
}

TEST_F(ScanMergerTest, StaleAndMissingInputsAreLeftOutAndReported) {
  ScanMerger m(params());
  ASSERT_EQ(m.addScan(ringScan("lidar_a", kSecond, 1.0F)), AddStatus::kAccepted);
  ASSERT_EQ(m.addScan(ringScan("lidar_b", 2 * kSecond, 2.0F)), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(2 * kSecond, tf, out), MergeStatus::kOk);
  EXPECT_EQ(out.inputs[0].status, InputStatus::kStale);
  EXPECT_NEAR(out.inputs[0].age_s, 1.0, 1e-9);
  EXPECT_EQ(out.inputs[1].status, InputStatus::kUsed);
  EXPECT_EQ(out.inputs[2].status, InputStatus::kMissing);
  EXPECT_EQ(out.points.size(), 360U);
  EXPECT_EQ(m.inputCounters()[0].stale, 1U);
}

TEST_F(ScanMergerTest, NoTransformForAMountIsReported) {
  auto p = params();
  p.lidars.push_back({"lidar_unmounted", {}});
  ScanMerger m(p);
  ASSERT_EQ(m.addScan(ringScan("lidar_unmounted", kSecond, 1.0F)), AddStatus::kAccepted);
  ASSERT_EQ(m.addScan(ringScan("lidar_a", kSecond, 1.0F)), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(kSecond, tf, out), MergeStatus::kOk);
  EXPECT_EQ(out.inputs[2].status, InputStatus::kNoTransform);
  EXPECT_FALSE(out.inputs[2].detail.empty());
  EXPECT_EQ(out.points.size(), 360U);
}

TEST_F(ScanMergerTest, BadScansAreDroppedAndCounted) {
  ScanMerger m(params());
  EXPECT_EQ(m.addScan(ringScan("laser", kSecond, 1.0F)), AddStatus::kWrongFrame);
  EXPECT_EQ(m.counters().wrong_frame, 1U);
  auto empty = ringScan("lidar_a", kSecond, 1.0F);
  empty.ranges_m.clear();
  EXPECT_EQ(m.addScan(empty), AddStatus::kEmpty);
  auto bad = ringScan("lidar_a", kSecond, 1.0F);
  bad.angle_increment_rad = std::nan("");
  EXPECT_EQ(m.addScan(bad), AddStatus::kMalformed);
  bad = ringScan("lidar_a", kSecond, 1.0F);
  bad.range_max_m = 0.1;
  EXPECT_EQ(m.addScan(bad), AddStatus::kMalformed);
  EXPECT_EQ(m.addScan(ringScan("lidar_a", 2 * kSecond, kNaN)), AddStatus::kAccepted);
  EXPECT_EQ(m.addScan(ringScan("lidar_a", kSecond, 1.0F)), AddStatus::kOutOfOrder);
  const auto& c = m.inputCounters()[0];
  EXPECT_EQ(c.empty, 1U);
  EXPECT_EQ(c.malformed, 2U);
  EXPECT_EQ(c.out_of_order, 1U);
  EXPECT_EQ(c.rays_nan, 360U);
  // An all-NaN scan merges into "no information" everywhere.
  ASSERT_EQ(m.merge(2 * kSecond, tf, out), MergeStatus::kOk);
  for (float r : out.scan.ranges_m)
    EXPECT_TRUE(std::isnan(r));
  EXPECT_TRUE(out.points.empty());
}

TEST_F(ScanMergerTest, DepthFindsALowBoxAndDropsTheFloor) {
  auto p = params();
  p.depth_decimation = 1;
  p.depth_min_height_m = 0.05;
  ScanMerger m(p);
  // 41 x 31 image, f = 20 px: the floor 0.3 m below the camera in the lower rows, a box face
  // 0.1 m high at 1.5 m in the rows that see below 0.1 m height... built from the geometry.
  const int w = 41;
  const int h = 31;
  CameraIntrinsics k{w, h, 20.0, 20.0, 20.0, 15.0};
  std::vector<std::uint16_t> depth(static_cast<std::size_t>(w * h), 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double ry = (v - k.cy) / k.fy;  // down per unit depth
      double z = 0.0;
      if (ry > 0.0) {
        const double floor_z = 0.3 / ry;   // depth where the ray meets the floor
        const double box_top = 0.3 - 0.1;  // the box face spans height 0 .. 0.1 m
        const double face_z = 1.5;
        z = (ry * face_z >= box_top && face_z < floor_z) ? face_z : floor_z;
      }
      if (z > 0.0 && z < 60.0)
        depth[static_cast<std::size_t>(v * w + u)] =
            static_cast<std::uint16_t>(std::lround(z * 1000));
    }
  }
  DepthImageView image{"cam_optical", kSecond, w, h, depth};
  ASSERT_EQ(m.addDepth(image, k), AddStatus::kAccepted);
  ASSERT_EQ(m.addScan(ringScan("lidar_a", kSecond, kInf)), AddStatus::kAccepted);
  ASSERT_EQ(m.merge(kSecond, tf, out), MergeStatus::kOk);
  EXPECT_EQ(out.inputs[2].status, InputStatus::kUsed);
  EXPECT_NEAR(out.scan.ranges_m[binAt(m, 0.0005)], 1.5, 1e-3);
  for (const auto& q : out.points) {
    EXPECT_GE(q.z, 0.05F - 1e-4F);
    EXPECT_LE(q.z, 0.1F + 1e-3F);
  }
  EXPECT_GT(m.inputCounters()[2].pixels_out_of_band, 0U);  // floor and far pixels
  EXPECT_GT(m.inputCounters()[2].pixels_no_data, 0U);      // upper rows
}

TEST_F(ScanMergerTest, BadDepthIsDroppedAndCounted) {
  ScanMerger m(params());
  std::vector<std::uint16_t> depth(160 * 120, 1000);
  CameraIntrinsics k{160, 120, 80.0, 80.0, 79.5, 59.5};
  EXPECT_EQ(m.addDepth({"other_optical", kSecond, 160, 120, depth}, k), AddStatus::kWrongFrame);
  EXPECT_EQ(m.addDepth({"cam_optical", kSecond, 160, 120, {}}, k), AddStatus::kEmpty);
  EXPECT_EQ(m.addDepth({"cam_optical", kSecond, 160, 100, depth}, k), AddStatus::kMalformed);
  CameraIntrinsics other{320, 240, 160.0, 160.0, 159.5, 119.5};
  EXPECT_EQ(m.addDepth({"cam_optical", kSecond, 160, 120, depth}, other),
            AddStatus::kCameraInfoMismatch);
  CameraIntrinsics zero{160, 120, 0.0, 0.0, 79.5, 59.5};
  EXPECT_EQ(m.addDepth({"cam_optical", kSecond, 160, 120, depth}, zero),
            AddStatus::kCameraInfoMismatch);
  const auto& c = m.inputCounters()[2];
  EXPECT_EQ(c.empty, 1U);
  EXPECT_EQ(c.malformed, 1U);
  EXPECT_EQ(c.camera_info_mismatch, 2U);
  EXPECT_EQ(m.addDepth({"cam_optical", kSecond, 160, 120, depth}, k), AddStatus::kAccepted);
}

TEST(ScanMergerParams, ValidateNamesEveryProblem) {
  ScanMergerParams p;
  EXPECT_FALSE(p.validate().empty());  // no sensor
  p.lidars = {{"a", {{1.0, 0.5}}}};
  p.bin_size_rad = 0.0;
  p.max_age_s = -1.0;
  p.depth_decimation = 0;
  EXPECT_EQ(p.validate().size(), 4U);
  p.max_extrapolation_s = -0.01;
  EXPECT_EQ(p.validate().size(), 5U);
  EXPECT_THROW(ScanMerger{p}, std::invalid_argument);
}

}  // namespace
