// The run picture on a synthetic run: map cells, plans, trajectory, obstacle, tracks, collision
// and closest approach at their pixels, in their colours.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "amr/report/draw.hpp"

namespace ar = amr::report;
namespace col = amr::report::colour;

namespace {

const std::vector<Eigen::Vector2d> kFootprint = {
    {-0.3, -0.2}, {0.3, -0.2}, {0.3, 0.2}, {-0.3, 0.2}};

// 20 x 10 m at 5 cm from (-2, -2): free, a wall in row 20 (y in [-1, -0.95)), the last ten
// columns unknown. The robot drives (0, 1) -> (10, 1) in 10 s; a 0.5 m box drives (10, 2) ->
// (0, 2), so the closest approach is at t = 4.8 (robot (4.8, 1), box (5.2, 2)): 0.55 m.
ar::RunRecord syntheticRun() {
  ar::RunRecord run;
  amr::maps::OccupancyGrid map;
  map.resolution_m = 0.05;
  map.origin = {-2.0, -2.0, 0.0};
  map.width = 400;
  map.height = 200;
  map.data.assign(map.width * map.height, amr::maps::OccupancyGrid::kFree);
  for (std::uint32_t x = 0; x < map.width; ++x)
    map.at(x, 20) = amr::maps::OccupancyGrid::kOccupied;
  for (std::uint32_t y = 0; y < map.height; ++y)
    for (std::uint32_t x = 390; x < map.width; ++x)
      map.at(x, y) = amr::maps::OccupancyGrid::kUnknown;
  run.map = map;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    run.truth.push_back({t, t, 1.0, 0.0});
    run.obstacles.push_back({t, {{"box", ar::ObstacleShape::kBox, 10.0 - t, 2.0, 0.0, 0.5, 0.5}}});
  }
  run.plans.push_back({0.0, {{0.0, 0.5}, {10.0, 0.5}}});
  run.plans.push_back({1.0, {{0.0, 1.5}, {10.0, 1.5}}});
  run.plans.push_back({10.0, {}});  // the goal ended: not the last replan's colour
  run.tracks.push_back({1.0, 7, 9.0, 3.0, 0.3, true});
  run.tracks.push_back({5.0, 7, 6.0, 3.5, 0.3, false});  // not moving: not drawn
  run.tracks.push_back({9.0, 7, 3.0, 3.0, 0.3, true});
  run.collisions.push_back({6.0, "wall", 12.0, 3.0});
  run.outcome = "SUCCEEDED";
  return run;
}

cv::Vec3b at(const cv::Mat& img, const ar::PictureFrame& f, double x_m, double y_m) {
  const cv::Point p = f.toPixel(x_m, y_m);
  return img.at<cv::Vec3b>(p.y, p.x);
}

}  // namespace

TEST(DrawRun, EveryLayerAtItsPixels) {
  const ar::RunRecord run = syntheticRun();
  const ar::RunSummary summary = ar::summarize(run, kFootprint);
  ASSERT_NEAR(summary.closest.clearance_m, 0.55, 1e-9);
  const ar::DrawParams params;
  const cv::Mat img = ar::drawRun(run, summary, kFootprint, params);
  const ar::PictureFrame f(run, params);
  ASSERT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.cols, 800);  // 400 cells x 2 px
  EXPECT_EQ(img.rows, 400);
  EXPECT_EQ(f.toPixel(-2.0, 8.0), cv::Point(0, 0));  // the map's top-left corner

  EXPECT_EQ(at(img, f, 15.0, 4.0), col::kFree);
  EXPECT_EQ(at(img, f, 15.0, -0.975), col::kOccupied);
  EXPECT_EQ(at(img, f, 15.0, -0.925), col::kFree);  // the row above the wall
  EXPECT_EQ(at(img, f, 17.8, 4.0), col::kUnknown);
  EXPECT_EQ(at(img, f, 2.0, 0.5), col::kFirstPlan);
  EXPECT_EQ(at(img, f, 2.0, 1.5), col::kLastReplan);
  EXPECT_EQ(at(img, f, 2.0, 1.0), col::kTrajectory);
  EXPECT_EQ(at(img, f, 8.5, 2.0), col::kObstacleTruth);   // the box's path
  EXPECT_EQ(at(img, f, 0.0, 2.25), col::kObstacleTruth);  // its outline at the end, (0, 2)
  EXPECT_EQ(at(img, f, 9.0, 3.0), col::kOldTrack);
  EXPECT_EQ(at(img, f, 3.0, 3.0), col::kTrack);
  EXPECT_EQ(at(img, f, 6.0, 3.5), col::kFree);            // a static track is not drawn
  EXPECT_EQ(at(img, f, 12.0, 3.0), col::kObstacleTruth);  // the collision's cross
  // The closest approach: the footprint's top edge at t = 4.8 and the box's bottom edge.
  EXPECT_EQ(at(img, f, 4.8, 1.2), col::kClosest);
  EXPECT_EQ(at(img, f, 5.2, 1.75), col::kClosest);
  // Nothing drawn where nothing happened.
  EXPECT_EQ(at(img, f, 15.0, 1.0), col::kFree);
}

TEST(DrawRun, WithoutMapTheRunsExtentIsDrawn) {
  ar::RunRecord run = syntheticRun();
  run.map.reset();
  const ar::DrawParams params;
  const cv::Mat img = ar::drawRun(run, ar::summarize(run, kFootprint), kFootprint, params);
  const ar::PictureFrame f(run, params);
  // Truth, plans and obstacles span x 0 .. 10, y 0.5 .. 2; with 1 m around: 12 x 3.5 m at
  // 40 px/m.
  EXPECT_EQ(img.cols, 480);
  EXPECT_EQ(img.rows, 140);
  EXPECT_EQ(at(img, f, 2.0, 1.0), col::kTrajectory);
}

TEST(DrawRun, WritesAPngThatReadsBack) {
  const ar::RunRecord run = syntheticRun();
  const cv::Mat img = ar::drawRun(run, ar::summarize(run, kFootprint), kFootprint);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("amr_report_" + std::to_string(::getpid()) + ".png"))
                               .string();
  std::string error;
  ASSERT_TRUE(ar::writePng(path, img, &error)) << error;
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);  // PNG is lossless
  EXPECT_FALSE(ar::writePng("/nonexistent_dir/x.png", img, &error));
  EXPECT_FALSE(error.empty());
}

TEST(DrawParams, Validate) {
  EXPECT_TRUE(ar::DrawParams{}.validate().empty());
  EXPECT_EQ(ar::DrawParams{.pixels_per_cell = 0}.validate().size(), 1u);
  const ar::DrawParams negative_margin{.pixels_per_cell = 2, .margin_m = -1.0};
  EXPECT_EQ(negative_margin.validate().size(), 1u);
}
