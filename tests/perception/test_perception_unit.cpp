// amr_perception on synthetic windows: sub-cell motion compensation, the blob filters and the
// silhouette measurement, the Kalman filter with uneven dt, association / confirmation / drop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "amr/costmap/costmap.hpp"
#include "amr/perception/background_subtractor.hpp"
#include "amr/perception/blob_detector.hpp"
#include "amr/perception/obstacle_tracker.hpp"
#include "amr/perception/track_filter.hpp"

namespace {

namespace cm = amr::costmap;
using amr::perception::BackgroundParams;
using amr::perception::BackgroundSubtractor;
using amr::perception::BlobDetector;
using amr::perception::BlobParams;
using amr::perception::Detection;
using amr::perception::FrameStatus;
using amr::perception::ObstacleTracker;
using amr::perception::ObstacleTrackerParams;
using amr::perception::TrackFilter;
using amr::perception::TrackFilterParams;

constexpr std::int64_t kMs = 1'000'000;

struct Disc {
  Eigen::Vector2d centre;
  double radius_m;
};

// A window of free cells with lethal cells where a cell's centre lies in a disc.
cm::Costmap window(double origin_x, double origin_y, std::uint32_t w, std::uint32_t h,
                   const std::vector<Disc>& discs, double res = 0.05) {
  cm::CostmapGeometry g;
  g.resolution_m = res;
  g.origin_x_m = origin_x;
  g.origin_y_m = origin_y;
  g.width = w;
  g.height = h;
  cm::Costmap c(g, cm::kFreeSpace);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      const Eigen::Vector2d p = c.cellCentre(x, y);
      for (const auto& d : discs)
        if ((p - d.centre).norm() <= d.radius_m) c.setCost(x, y, cm::kLethalObstacle);
    }
  }
  return c;
}

int count(const cv::Mat& m) {
  return cv::countNonZero(m);
}

TEST(BackgroundSubtractor, SubCellWindowMotionOfAStaticBlobGivesNoForeground) {
  // A static disc and a static wall segment; the (non-square) window moves 0.3 cells along x and
  // 0.2 cells along y per frame, at uneven frame intervals. Its cells are re-rasterised each
  // frame, so the disc's outline in window cells changes shape as well as place.
  BackgroundSubtractor bs;
  const double res = 0.05;
  const std::vector<Disc> scene = {{{1.23, 0.77}, 0.3}, {{2.0, 2.1}, 0.12}};
  int max_fg = 0;
  std::int64_t t = 0;
  for (int k = 0; k < 60; ++k) {
    const double ox = -0.5 + 0.3 * res * k;
    const double oy = -0.4 + 0.2 * res * k;
    t += (k % 3 == 0 ? 70 : 140) * kMs;
    const FrameStatus s = bs.update(window(ox, oy, 90, 70, scene), t);
    ASSERT_EQ(s, k == 0 ? FrameStatus::kFirst : FrameStatus::kOk);
    max_fg = std::max(max_fg, count(bs.foreground()));
  }
  EXPECT_EQ(max_fg, 0);
  // The window moved 18 cells: a model that was not moved with it would see the disc move.
  BackgroundSubtractor fixed;
  int fixed_fg = 0;
  for (int k = 0; k < 60; ++k) {
    cm::Costmap c = window(-0.5 + 0.3 * res * k, -0.4 + 0.2 * res * k, 90, 70, scene);
    cm::CostmapGeometry g = c.geometry();
    g.origin_x_m = -0.5;  // claims the window did not move
    g.origin_y_m = -0.4;
    cm::Costmap lie(g, cm::kFreeSpace);
    lie.data() = c.data();
    fixed.update(lie, (k + 1) * 100 * kMs);
    fixed_fg = std::max(fixed_fg, count(fixed.foreground()));
  }
  EXPECT_GT(fixed_fg, 10);
}

TEST(BackgroundSubtractor, AMovingBlobIsForegroundAndTheWindowEdgeIsNot) {
  BackgroundSubtractor bs;
  std::int64_t t = 0;
  int fg_last = 0;
  for (int k = 0; k < 30; ++k) {
    t += 100 * kMs;
    // The window moves a whole cell per frame (new cells enter at an edge); a disc moves 0.05 m
    // per frame through it.
    const double o = 0.05 * k;
    bs.update(window(o, 0.0, 80, 80, {{{1.0 + 0.05 * k, 2.0}, 0.2}, {{o + 3.95, 0.5}, 1.0}}), t);
    fg_last = count(bs.foreground());
  }
  EXPECT_GT(fg_last, 20);
  // Foreground only near the disc (at x 1.0 + 0.05 * 29 = 2.45, y 2.0).
  const auto& g = bs.geometry();
  for (int y = 0; y < bs.foreground().rows; ++y)
    for (int x = 0; x < bs.foreground().cols; ++x)
      if (bs.foreground().at<std::uint8_t>(y, x) != 0) {
        const double wx = g.origin_x_m + (x + 0.5) * g.resolution_m;
        const double wy = g.origin_y_m + (y + 0.5) * g.resolution_m;
        EXPECT_LT(std::hypot(wx - 2.45, wy - 2.0), 0.35) << x << "," << y;
      }
}

TEST(BackgroundSubtractor, UsesTheMeasuredTimeBetweenFrames) {
  // The same occupied-since history in seconds gives the same background, whatever the rate.
  const auto slowAfter = [](std::int64_t step_ms, double seconds) {
    BackgroundSubtractor bs;
    bs.update(window(0, 0, 20, 20, {}), 0);
    double v = 0.0;
    for (std::int64_t t = step_ms; t <= static_cast<std::int64_t>(seconds * 1000); t += step_ms) {
      bs.update(window(0, 0, 20, 20, {{{0.5, 0.5}, 0.1}}), t * kMs);
      v = bs.slowModel().at<float>(10, 10);
    }
    return v;
  };
  const double a = slowAfter(50, 2.0);
  const double b = slowAfter(200, 2.0);
  EXPECT_NEAR(a, 1.0 - std::exp(-2.0 / 4.0), 1e-4);
  EXPECT_NEAR(a, b, 1e-4);
}

TEST(BackgroundSubtractor, TimeGoingBackOrALongGapRestarts) {
  BackgroundSubtractor bs;
  EXPECT_EQ(bs.update(window(0, 0, 10, 10, {}), 1000 * kMs), FrameStatus::kFirst);
  EXPECT_EQ(bs.update(window(0, 0, 10, 10, {}), 1100 * kMs), FrameStatus::kOk);
  EXPECT_EQ(bs.update(window(0, 0, 10, 10, {}), 900 * kMs), FrameStatus::kRestarted);
  EXPECT_EQ(bs.update(window(0, 0, 10, 10, {}), 3000 * kMs), FrameStatus::kRestarted);
  EXPECT_EQ(bs.update(cm::Costmap(), 3100 * kMs), FrameStatus::kInvalid);
}

TEST(BackgroundSubtractor, CellsFirstSeenAreBackgroundWhenUnknownBefore) {
  // A wall revealed behind an obstacle was unknown (255), not free: it did not move in.
  BackgroundSubtractor bs;
  cm::Costmap c = window(0, 0, 40, 40, {});
  for (int y = 30; y < 40; ++y)
    for (int x = 0; x < 40; ++x)
      c.setCost(x, y, cm::kNoInformation);
  bs.update(c, 100 * kMs);
  for (int x = 0; x < 40; ++x)
    c.setCost(x, 35, cm::kLethalObstacle);
  bs.update(c, 200 * kMs);
  EXPECT_EQ(count(bs.foreground()), 0);
  // The same cells seen free before are foreground.
  BackgroundParams p;
  p.unknown_starts_as_background = false;
  BackgroundSubtractor all(p);
  cm::Costmap d = window(0, 0, 40, 40, {});
  all.update(d, 100 * kMs);
  for (int x = 10; x < 20; ++x)
    d.setCost(x, 35, cm::kLethalObstacle);
  all.update(d, 200 * kMs);
  EXPECT_GT(count(all.foreground()), 9);
}

TEST(BackgroundSubtractor, AStaticObjectHiddenLongerThanTheSlowTimeConstantStaysBackground) {
  // A box in view from the start (background), then unknown for 6 s (hidden, or in a blocked
  // sector while the robot turns), then seen again: unknown is no evidence of free, so the
  // background keeps it. Decaying unknown cells as free would make all of it foreground.
  const std::vector<Disc> box = {{{1.0, 1.0}, 0.25}};
  for (const bool hold : {true, false}) {
    BackgroundParams p;
    BackgroundSubtractor bs(p);
    std::int64_t t = 0;
    for (int k = 0; k < 20; ++k)
      bs.update(window(0, 0, 40, 40, box), t += 100 * kMs);
    cm::Costmap hidden = window(0, 0, 40, 40, {});
    for (int y = 10; y < 30; ++y)
      for (int x = 10; x < 30; ++x)
        hidden.setCost(x, y, cm::kNoInformation);
    for (int k = 0; k < 60; ++k) {
      // Without the hold the hidden cells would be learnt as free: mimic it with free frames.
      bs.update(hold ? hidden : window(0, 0, 40, 40, {}), t += 100 * kMs);
    }
    bs.update(window(0, 0, 40, 40, box), t + 100 * kMs);
    if (hold)
      EXPECT_EQ(count(bs.foreground()), 0);
    else
      EXPECT_GT(count(bs.foreground()), 20);  // the same box after 6 s seen free: foreground
  }
}

TEST(BackgroundParams, ValidateNamesTheProblem) {
  BackgroundParams p;
  EXPECT_TRUE(p.validate().empty());
  p.slow_time_constant_s = 0.01;
  ASSERT_EQ(p.validate().size(), 1U);
  EXPECT_NE(p.validate()[0].find("slow_time_constant_s"), std::string::npos);
  EXPECT_THROW(BackgroundSubtractor{p}, std::invalid_argument);
  ObstacleTrackerParams t;
  EXPECT_TRUE(t.validate().empty());
  t.tracks.confirm_hits = 0;
  t.blobs.min_area_m2 = 5.0;
  EXPECT_EQ(t.validate().size(), 2U);
  EXPECT_THROW(ObstacleTracker{t}, std::invalid_argument);
}

// Masks for the blob filters: shapes drawn into a 0/255 image of 0.05 m cells.
cm::CostmapGeometry maskGeometry() {
  cm::CostmapGeometry g;
  g.resolution_m = 0.05;
  g.width = 200;
  g.height = 100;
  return g;
}

std::vector<Detection> detect(const cv::Mat& mask, BlobParams p) {
  BlobDetector d(p);
  std::vector<Detection> out;
  d.detect(mask, mask, maskGeometry(), {5.0, -5.0}, out);
  return out;
}

bool has(const std::vector<Detection>& ds, double x, double y) {
  for (const auto& d : ds)
    if (std::hypot(d.centroid_m.x() - x, d.centroid_m.y() - y) < 0.15) return true;
  return false;
}

TEST(BlobDetector, EachFilterRemovesWhatItShould) {
  cv::Mat m(100, 200, CV_8U, cv::Scalar(0));
  cv::circle(m, {20, 50}, 6, 255, cv::FILLED);              // disc r 0.3 m at (1.0, 2.5)
  cv::rectangle(m, {50, 20}, {53, 80}, 255, cv::FILLED);    // bar 0.2 x 3.05 m at (2.6, 2.5)
  cv::rectangle(m, {80, 48}, {81, 49}, 255, cv::FILLED);    // 2 x 2 cells at (4.05, 2.45)
  cv::ellipse(m, {120, 50}, {10, 10}, 0, 40, 320, 255, 3);  // a C: arc, open to +x
  cv::rectangle(m, {150, 40}, {169, 59}, 255, cv::FILLED);  // square 1 m at (8.0, 2.5)
  BlobParams none;
  none.dilate_cells = 0;
  none.filter_by_area = false;
  none.filter_by_inertia = false;
  none.max_radius_m = 5.0;
  none.max_depth_ratio = 0.0;  // filled shapes, not lidar outlines
  auto all = detect(m, none);
  EXPECT_TRUE(has(all, 1.025, 2.525));
  EXPECT_TRUE(has(all, 2.6, 2.525));
  EXPECT_TRUE(has(all, 4.05, 2.45));
  EXPECT_TRUE(has(all, 8.0, 2.5));

  BlobParams area = none;
  area.filter_by_area = true;
  area.min_area_m2 = 0.05;  // 20 cells: the 2 x 2 goes
  area.max_area_m2 = 0.5;   // the 1 m square (1 m^2) goes
  auto a = detect(m, area);
  EXPECT_FALSE(has(a, 4.05, 2.45));
  EXPECT_FALSE(has(a, 8.0, 2.5));
  EXPECT_TRUE(has(a, 1.025, 2.525));

  BlobParams inertia = none;
  inertia.filter_by_inertia = true;
  inertia.min_inertia_ratio = 0.2;  // the bar (0.2 / 3 m) goes
  auto i = detect(m, inertia);
  EXPECT_FALSE(has(i, 2.6, 2.525));
  EXPECT_TRUE(has(i, 1.025, 2.525));
  EXPECT_TRUE(has(i, 8.0, 2.5));

  BlobParams circ = none;
  circ.filter_by_circularity = true;
  circ.min_circularity = 0.8;  // the disc stays; the square (0.785), the bar and the C go
  auto c = detect(m, circ);
  EXPECT_TRUE(has(c, 1.025, 2.525));
  EXPECT_FALSE(has(c, 8.0, 2.5));
  EXPECT_FALSE(has(c, 2.6, 2.525));
  EXPECT_EQ(c.size(), has(c, 4.05, 2.45) ? 2U : 1U);

  BlobParams conv = none;
  conv.filter_by_convexity = true;
  conv.min_convexity = 0.8;  // the C goes, the convex shapes stay
  auto v = detect(m, conv);
  EXPECT_TRUE(has(v, 1.025, 2.525));
  EXPECT_TRUE(has(v, 8.0, 2.5));
  EXPECT_EQ(v.size(), all.size() - 1);
}

TEST(BlobDetector, ASquareSeenFromOneSideIsMeasuredAtItsCentre) {
  // The two faces of a 0.5 m box that a sensor at (0, 0) sees, box centre (2.0, 1.0), yaw 0.3:
  // the outline's centroid is ~0.2 m in front of the centre, the silhouette's centre is not.
  cm::CostmapGeometry g = maskGeometry();
  g.origin_x_m = 0.0;
  g.origin_y_m = -1.0;
  cm::Costmap c(g, 0);
  const double yaw = 0.3;
  const Eigen::Vector2d centre(2.0, 1.0);
  const Eigen::Vector2d sensor(0.0, 0.0);
  for (double a = -0.25; a <= 0.25; a += 0.005) {
    for (const Eigen::Vector2d& local : {Eigen::Vector2d(-0.25, a), Eigen::Vector2d(a, -0.25)}) {
      const Eigen::Vector2d p =
          centre + Eigen::Vector2d(std::cos(yaw) * local.x() - std::sin(yaw) * local.y(),
                                   std::sin(yaw) * local.x() + std::cos(yaw) * local.y());
      const auto cell = c.worldToCell(p.x(), p.y());
      if (cell) c.setCost(cell->x, cell->y, 255);
    }
  }
  cv::Mat m(static_cast<int>(g.height), static_cast<int>(g.width), CV_8U, c.data().data());
  BlobParams p;
  BlobDetector d(p);
  std::vector<Detection> out;
  d.detect(m, m, g, sensor, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_GT((out[0].centroid_m - centre).norm(), 0.12);
  EXPECT_LT((out[0].position_m - centre).norm(), 0.05);
  EXPECT_NEAR(out[0].radius_m, 0.5 * 0.5 * (std::cos(0.3) + std::sin(0.3)) * 1.1, 0.06);
}

TEST(BlobDetector, AnOutlineDeepAlongTheLineOfSightIsAWallSeenAtAGrazingAngle) {
  // A 0.8 m line of cells seen from (0, 0): along the line of sight (a wall at a grazing angle)
  // it is refused, across it (a face seen head-on) it is kept.
  cm::CostmapGeometry g = maskGeometry();
  g.origin_x_m = 0.0;
  g.origin_y_m = -2.5;
  const Eigen::Vector2d sensor(0.0, 0.0);
  const auto detectLine = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double ratio) {
    cm::Costmap c(g, 0);
    for (double s = 0.0; s <= 1.0; s += 0.01) {
      const Eigen::Vector2d q = a + s * (b - a);
      const auto cell = c.worldToCell(q.x(), q.y());
      if (cell) c.setCost(cell->x, cell->y, 255);
    }
    cv::Mat m(static_cast<int>(g.height), static_cast<int>(g.width), CV_8U, c.data().data());
    BlobParams p;
    p.max_depth_ratio = ratio;
    BlobDetector d(p);
    std::vector<Detection> out;
    d.detect(m, m, g, sensor, out);
    return out;
  };
  const Eigen::Vector2d along0(2.0, 0.3);
  const Eigen::Vector2d along1(2.8, 0.4);  // ~7 degrees off the line of sight
  EXPECT_TRUE(detectLine(along0, along1, 1.0).empty());
  ASSERT_EQ(detectLine(along0, along1, 0.0).size(), 1U);  // the test off: detected
  const auto across = detectLine({2.5, -0.4}, {2.5, 0.4}, 1.0);
  ASSERT_EQ(across.size(), 1U);
  EXPECT_LT(across[0].depth_m, 0.5 * across[0].radius_m);
}

TEST(TrackFilter, ConvergesWithUnevenTimeStepsAndReportsItsCovariance) {
  TrackFilterParams p;
  p.measurement_std_m = 0.03;
  p.acceleration_std_mps2 = 0.3;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::uniform_real_distribution<double> dts(0.03, 0.3);
  const Eigen::Vector2d v(0.7, -0.4);
  Eigen::Vector2d x(1.0, 2.0);
  TrackFilter f(p, x);
  double t = 0.0;
  double prev_var = f.velocityCovariance().trace();
  for (int k = 0; k < 40; ++k) {
    const double dt = dts(rng);
    t += dt;
    x += v * dt;
    f.predict(dt);
    f.correct(x + Eigen::Vector2d(noise(rng), noise(rng)));
    if (k == 5) {
      EXPECT_LT(f.velocityCovariance().trace(), prev_var);
      prev_var = f.velocityCovariance().trace();
    }
  }
  EXPECT_LT((f.velocity() - v).norm(), 0.08);
  EXPECT_LT((f.position() - x).norm(), 0.05);
  // The reported covariance is the filter's: symmetric, positive, and consistent with the error.
  const Eigen::Matrix4d P = f.covariance();
  EXPECT_LT((P - P.transpose()).norm(), 1e-12);
  EXPECT_GT(P.llt().info() == Eigen::Success ? 1 : 0, 0);
  const Eigen::Vector2d ev = f.velocity() - v;
  EXPECT_LT(ev.dot(f.velocityCovariance().inverse() * ev), 13.8);
  EXPECT_LT(f.velocityCovariance().trace(), prev_var);
}

TEST(TrackFilter, AFixedDtWouldScaleTheSpeed) {
  // Frames at 10 Hz, then at 5 Hz: the measured dt keeps the speed; the fixed 0.1 s would double
  // it.
  TrackFilterParams p;
  TrackFilter f(p, {0.0, 0.0});
  double x = 0.0;
  for (int k = 0; k < 30; ++k) {
    const double dt = k < 10 ? 0.1 : 0.2;
    x += 0.5 * dt;
    f.predict(dt);
    f.correct({x, 0.0});
  }
  EXPECT_NEAR(f.velocity().x(), 0.5, 0.02);
}

ObstacleTrackerParams trackerParams() {
  ObstacleTrackerParams p;
  p.tracks.confirm_hits = 3;
  p.tracks.max_misses = 4;
  p.blobs.max_depth_ratio = 0.0;  // filled discs, not lidar outlines
  // The windows are drawn as seen from the robot's centre (no lidars off it).
  p.tracks.viewpoint_offset_m = 0.0;
  return p;
}

TEST(ObstacleTracker, AJumpNearTheRobotGivesLessFalseVelocityWithTheViewpointOffset) {
  // A static disc settled at range r; for three frames its centre is measured 0.1 m off (near
  // the robot, the faces a lidar off its centre sees differ from the centre's view). With
  // viewpoint_offset_m the filter weighs those frames less at 1 m (less false velocity), and
  // the same at 3 m.
  const auto falseSpeed = [](double range_m, double offset_m) {
    ObstacleTrackerParams p = trackerParams();
    p.tracks.viewpoint_offset_m = offset_m;
    ObstacleTracker tr(p);
    std::int64_t t = 0;
    const Eigen::Vector2d at(range_m, 0.0);
    std::vector<amr::perception::Track> out;
    for (int k = 0; k < 23; ++k) {
      const Eigen::Vector2d c = k < 20 ? at : at + Eigen::Vector2d(0.0, 0.1);
      out = tr.update(
          window(-4.0, -4.0, 160, 160, k == 0 ? std::vector<Disc>{} : std::vector<Disc>{{c, 0.25}}),
          {0.0, 0.0, 0.0}, t += 100 * kMs);
    }
    EXPECT_EQ(out.size(), 1U);
    return out.empty() ? 0.0 : out[0].velocity_mps.norm();
  };
  const double near_off = falseSpeed(1.0, 0.0);
  const double near_on = falseSpeed(1.0, 0.41);
  const double far_off = falseSpeed(3.0, 0.0);
  const double far_on = falseSpeed(3.0, 0.41);
  std::printf(
      "false speed after 3 frames 0.1 m off: at 1 m %.3f m/s (offset 0: %.3f), at 3 m "
      "%.3f (%.3f)\n",
      near_on, near_off, far_on, far_off);
  EXPECT_GT(near_off, 0.2);
  EXPECT_LT(near_on, 0.9 * near_off);
  EXPECT_GT(far_on, 0.98 * far_off);
}

TEST(ObstacleTracker, ConfirmsAfterNHitsKeepsTheIdAndDropsAfterMMisses) {
  ObstacleTracker tr(trackerParams());
  const amr::geometry::Pose2 robot{0.0, 0.0, 0.0};
  std::int64_t t = 0;
  std::vector<amr::perception::Track> out;
  std::uint64_t id = 0;
  int first_confirmed = -1;
  // Frames at uneven intervals; a disc of 0.25 m moving at (0.5, 0.3) m/s from (1, -1).
  Eigen::Vector2d pos(1.0, -1.0);
  for (int k = 0; k < 25; ++k) {
    const double dt = k % 2 == 0 ? 0.08 : 0.15;
    t += static_cast<std::int64_t>(dt * 1e9);
    pos += Eigen::Vector2d(0.5, 0.3) * dt;
    // Frame 0 is empty: the disc is first seen where it was seen free before.
    const std::vector<Disc> d = k == 0 ? std::vector<Disc>{} : std::vector<Disc>{{pos, 0.25}};
    out = tr.update(window(-3.0, -3.0, 120, 120, d), robot, t);
    if (!out.empty() && first_confirmed < 0) {
      first_confirmed = k;
      id = out[0].id;
    }
    if (first_confirmed >= 0) {
      ASSERT_EQ(out.size(), 1U) << k;
      EXPECT_EQ(out[0].id, id);
    }
  }
  // Foreground from frame 1, so hits at frames 1, 2, 3: confirmed at frame 3.
  EXPECT_EQ(first_confirmed, 3);
  EXPECT_NEAR(out[0].velocity_mps.x(), 0.5, 0.1);
  EXPECT_NEAR(out[0].velocity_mps.y(), 0.3, 0.1);
  EXPECT_LT((out[0].position_m - pos).norm(), 0.08);
  EXPECT_TRUE(out[0].moving) << out[0].velocity_mps.transpose() << "\n" << out[0].covariance;
  EXPECT_NEAR(out[0].radius_m, 0.25, 0.05);
  // The disc disappears: kept (coasting) for M - 1 frames, dropped at the M-th miss.
  for (int k = 0; k < 4; ++k) {
    t += 100 * kMs;
    out = tr.update(window(-3.0, -3.0, 120, 120, {}), robot, t);
    EXPECT_EQ(out.size(), k < 3 ? 1U : 0U) << k;
  }
  EXPECT_TRUE(tr.tracks().empty());
  EXPECT_EQ(tr.counters().tracks_confirmed, 1U);
}

TEST(ObstacleTracker, TwoDiscsKeepTheirIdsAndASingleFalseBlobIsNeverConfirmed) {
  ObstacleTracker tr(trackerParams());
  const amr::geometry::Pose2 robot{0.0, 0.0, 0.0};
  std::int64_t t = 0;
  std::uint64_t id_a = 0;
  std::uint64_t id_b = 0;
  for (int k = 0; k < 30; ++k) {
    t += 100 * kMs;
    const Eigen::Vector2d a(-1.5 + 0.05 * k, 0.6);
    const Eigen::Vector2d b(1.5 - 0.05 * k, -0.6);
    std::vector<Disc> d = {{a, 0.2}, {b, 0.2}};
    if (k == 12) d.push_back({{0.0, 2.0}, 0.15});  // one frame of clutter
    const auto out = tr.update(window(-3.0, -3.0, 120, 120, d), robot, t);
    if (k < 5) continue;
    ASSERT_EQ(out.size(), 2U) << k;
    for (const auto& tk : out) {
      const bool is_a = (tk.position_m - a).norm() < 0.15;
      const bool is_b = (tk.position_m - b).norm() < 0.15;
      ASSERT_TRUE(is_a || is_b) << k;
      std::uint64_t& id = is_a ? id_a : id_b;
      if (id == 0) id = tk.id;
      EXPECT_EQ(tk.id, id) << k;
    }
  }
  EXPECT_NE(id_a, id_b);
}

TEST(ObstacleTracker, ASilhouetteThatJumpsButDoesNotTravelIsNotMoving) {
  // A static object whose silhouette's centre jumps by 0.15 m (the faces in view change) and
  // back: its filter briefly shows a velocity, but the track has not travelled.
  for (const double min_travel : {0.25, 0.0}) {
    ObstacleTrackerParams p = trackerParams();
    p.tracks.min_moving_displacement_m = min_travel;
    ObstacleTracker tr(p);
    std::int64_t t = 0;
    bool any_moving = false;
    for (int k = 0; k < 30; ++k) {
      std::vector<Disc> d;
      const double x = (k / 6) % 2 == 0 ? 1.0 : 1.15;
      if (k > 0) d.push_back({{x, 1.0}, 0.2});
      for (const auto& tk :
           tr.update(window(-3.0, -3.0, 120, 120, d), {0.0, 0.0, 0.0}, t += 100 * kMs))
        any_moving = any_moving || tk.moving;
    }
    EXPECT_EQ(any_moving, min_travel == 0.0) << min_travel;
  }
}

TEST(ObstacleTracker, AConfirmedTrackTakesItsDetectionBeforeANearerTentativeOne) {
  // A disc tracked at 0.5 m/s is hidden for two frames while clutter appears 0.3 m ahead of
  // it (a tentative track). When the disc is seen again 0.15 m behind the clutter's track and
  // 0.2 m from its own prediction, its confirmed track keeps it: the identity survives.
  ObstacleTracker tr(trackerParams());
  std::int64_t t = 0;
  Eigen::Vector2d pos(-1.0, 0.5);
  std::uint64_t id = 0;
  for (int k = 0; k < 12; ++k) {
    pos.x() += 0.05;
    const auto out = tr.update(
        window(-3.0, -3.0, 120, 120, k == 0 ? std::vector<Disc>{} : std::vector<Disc>{{pos, 0.2}}),
        {0.0, 0.0, 0.0}, t += 100 * kMs);
    if (!out.empty()) id = out.front().id;
  }
  ASSERT_NE(id, 0U);
  // Hidden: the track coasts to pos + 0.1; clutter at pos + 0.45 (outside its gate).
  const Eigen::Vector2d clutter = pos + Eigen::Vector2d(0.45, 0.0);
  pos.x() += 0.05;
  tr.update(window(-3.0, -3.0, 120, 120, {{clutter, 0.2}}), {0.0, 0.0, 0.0}, t += 100 * kMs);
  pos.x() += 0.05;
  tr.update(window(-3.0, -3.0, 120, 120, {{clutter, 0.2}}), {0.0, 0.0, 0.0}, t += 100 * kMs);
  ASSERT_EQ(tr.tracks().size(), 2U);
  // Seen again at the predicted position + 0.2 m, 0.1 m from the clutter's track.
  pos.x() += 0.05;
  const Eigen::Vector2d seen = pos + Eigen::Vector2d(0.2, 0.0);
  const auto out =
      tr.update(window(-3.0, -3.0, 120, 120, {{seen, 0.2}}), {0.0, 0.0, 0.0}, t + 100 * kMs);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].id, id);
  EXPECT_EQ(tr.tracks().size(), 1U);  // the clutter's tentative track missed: dropped
}

TEST(ObstacleTracker, ANarrowSilhouetteOfAHiddenTrackIsGatedWithItsHiddenWidth) {
  // A disc (r 0.25) tracked at 0.5 m/s is hidden for two frames, then seen again 0.3 m beside
  // its prediction: as a sliver (r 0.1, the rest still hidden: which side is cut is unknown) it
  // keeps its track; a whole disc that far off is something else (a new tentative track).
  for (const bool narrow : {true, false}) {
    ObstacleTracker tr(trackerParams());
    std::int64_t t = 0;
    Eigen::Vector2d pos(-1.0, 1.5);
    std::uint64_t id = 0;
    for (int k = 0; k < 15; ++k) {
      pos.x() += 0.05;
      const auto out =
          tr.update(window(-3.0, -3.0, 120, 120,
                           k == 0 ? std::vector<Disc>{} : std::vector<Disc>{{pos, 0.25}}),
                    {0.0, 0.0, 0.0}, t += 100 * kMs);
      if (!out.empty()) id = out.front().id;
    }
    ASSERT_NE(id, 0U);
    for (int k = 0; k < 2; ++k)
      tr.update(window(-3.0, -3.0, 120, 120, {}), {0.0, 0.0, 0.0}, t += 100 * kMs);
    ASSERT_EQ(tr.tracks().size(), 1U);
    const Eigen::Vector2d predicted = tr.tracks()[0].position_m + 0.1 * tr.tracks()[0].velocity_mps;
    // The sliver's centre lies 0.15 m nearer the robot than the centre it measures (re-placed
    // with the track's radius behind its front).
    const Disc seen = narrow ? Disc{predicted + Eigen::Vector2d(0.3, -0.15), 0.1}
                             : Disc{predicted + Eigen::Vector2d(0.3, 0.0), 0.25};
    const auto out =
        tr.update(window(-3.0, -3.0, 120, 120, {seen}), {0.0, 0.0, 0.0}, t + 100 * kMs);
    ASSERT_EQ(out.size(), 1U) << narrow;
    EXPECT_EQ(out[0].id, id) << narrow;
    EXPECT_EQ(out[0].misses, narrow ? 0 : 3) << narrow;
    EXPECT_EQ(tr.tracks().size(), narrow ? 1U : 2U) << narrow;
  }
}

TEST(ObstacleTracker, AStaticBlobIsNotMovingAndInvalidFramesChangeNothing) {
  ObstacleTrackerParams p = trackerParams();
  ObstacleTracker tr(p);
  std::int64_t t = 0;
  bool any_moving = false;
  std::size_t confirmed = 0;
  // A box appears (seen free before: foreground) and stays, its outline jittering by a cell.
  for (int k = 0; k < 20; ++k) {
    t += 100 * kMs;
    std::vector<Disc> d;
    if (k > 0) d.push_back({{1.0 + (k % 2) * 0.03, 1.0 - (k % 3) * 0.02}, 0.25});
    const auto out = tr.update(window(-3.0, -3.0, 120, 120, d), {0.0, 0.0, 0.0}, t);
    confirmed = std::max(confirmed, out.size());
    for (const auto& tk : out)
      any_moving = any_moving || tk.moving;
  }
  EXPECT_EQ(confirmed, 1U);
  EXPECT_FALSE(any_moving);
  const auto before = tr.tracks();
  EXPECT_TRUE(tr.update(cm::Costmap(), {0.0, 0.0, 0.0}, t + 100 * kMs).empty());
  EXPECT_TRUE(tr.update(window(-3.0, -3.0, 120, 120, {}), {std::nan(""), 0.0, 0.0}, t).empty());
  EXPECT_EQ(tr.counters().invalid_frames, 2U);
  ASSERT_EQ(tr.tracks().size(), before.size());
}

}  // namespace
