// The run summary on a synthetic run: clearances by geometry, path length, replans, JSON text.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "amr/report/run_report.hpp"

namespace ar = amr::report;

namespace {

// A 0.6 x 0.4 m robot centred on base_footprint, counter-clockwise.
const std::vector<Eigen::Vector2d> kFootprint = {
    {-0.3, -0.2}, {0.3, -0.2}, {0.3, 0.2}, {-0.3, 0.2}};

ar::ObstacleState box(double x, double y, double size, double yaw = 0.0) {
  return {"box", ar::ObstacleShape::kBox, x, y, yaw, size, size};
}

// The robot drives +x at 1 m/s from (0, 0) for 10 s (truth at 10 Hz); a 0.5 m box drives -x
// from (10, 0.7) at 1 m/s, so they pass at t = 5 s at x = 5: lateral gap 0.7 - 0.2 - 0.25.
ar::RunRecord headOnRun() {
  ar::RunRecord run;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    run.truth.push_back({t, t, 0.0, 0.0});
    run.obstacles.push_back({t, {box(10.0 - t, 0.7, 0.5)}});
  }
  run.plans.push_back({0.0, {}});  // empty plans (a goal ended) are no plans
  run.plans.push_back({0.0, {{0.0, 0.0}, {10.0, 0.0}}});
  run.plans.push_back({0.5, {{0.0, 0.0}, {10.0, 0.0}}});  // the same again: not a replan
  run.plans.push_back({1.0, {{1.0, 0.0}, {5.0, -0.5}, {10.0, 0.0}}});
  run.plans.push_back({2.0, {{2.0, 0.0}, {10.0, 0.0}}});
  run.plans.push_back({10.2, {}});
  run.outcome = "SUCCEEDED";
  run.elapsed_s = 10.2;
  run.cpu_percent = 23.456;
  return run;
}

}  // namespace

TEST(FootprintClearance, BoxBesideTheRobot) {
  const ar::TimedPose robot{0.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(ar::footprintClearance(kFootprint, robot, box(1.3, 0.0, 1.0)), 0.5, 1e-12);
  EXPECT_NEAR(ar::footprintClearance(kFootprint, robot, box(0.0, -1.0, 1.0)), 0.3, 1e-12);
  // Corner to corner: (0.3, 0.2) to (0.8, 0.7).
  EXPECT_NEAR(ar::footprintClearance(kFootprint, robot, box(1.3, 1.2, 1.0)), std::hypot(0.5, 0.5),
              1e-12);
  // Overlap and containment are contact.
  EXPECT_EQ(ar::footprintClearance(kFootprint, robot, box(0.5, 0.0, 0.5)), 0.0);
  EXPECT_EQ(ar::footprintClearance(kFootprint, robot, box(0.0, 0.0, 0.1)), 0.0);
  EXPECT_EQ(ar::footprintClearance(kFootprint, robot, box(0.0, 0.0, 3.0)), 0.0);
}

TEST(FootprintClearance, TheRobotsYawAndTheBoxsYawCount) {
  // Turned by 90 degrees the robot is 0.2 m long in x: the box at x = 1 (half 0.25) is 0.55 away.
  const ar::TimedPose turned{0.0, 0.0, 0.0, M_PI / 2};
  EXPECT_NEAR(ar::footprintClearance(kFootprint, turned, box(1.0, 0.0, 0.5)), 0.55, 1e-12);
  // A 45-degree box puts its corner 0.5 / sqrt(2) towards the robot.
  const ar::TimedPose straight{0.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(ar::footprintClearance(kFootprint, straight, box(1.3, 0.0, 0.5, M_PI / 4)),
              1.0 - 0.25 * std::sqrt(2.0), 1e-12);
}

TEST(FootprintClearance, Cylinder) {
  const ar::TimedPose robot{0.0, 2.0, 1.0, 0.0};
  const ar::ObstacleState person{"person", ar::ObstacleShape::kCircle, 2.0, 2.0, 0.0, 0.4, 0.4};
  EXPECT_NEAR(ar::footprintClearance(kFootprint, robot, person), 1.0 - 0.2 - 0.2, 1e-12);
  const ar::ObstacleState inside{"in", ar::ObstacleShape::kCircle, 2.0, 1.0, 0.0, 0.1, 0.1};
  EXPECT_EQ(ar::footprintClearance(kFootprint, robot, inside), 0.0);
}

TEST(RunSummary, HeadOnPass) {
  const ar::RunSummary s = ar::summarize(headOnRun(), kFootprint);
  EXPECT_TRUE(s.success);
  EXPECT_EQ(s.outcome, "SUCCEEDED");
  EXPECT_DOUBLE_EQ(s.time_s, 10.2);  // the navigator's elapsed time, not the truth's span
  EXPECT_NEAR(s.path_length_m, 10.0, 1e-9);
  EXPECT_NEAR(s.planned_length_m, 10.0, 1e-12);
  EXPECT_EQ(s.plans, 3u);
  EXPECT_EQ(s.replans, 2u);
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_NEAR(s.closest.clearance_m, 0.7 - 0.2 - 0.25, 1e-9);
  // The sides face each other from t = 4.8 to 5.2 (x extents overlap): the first is kept.
  EXPECT_NEAR(s.closest.robot.t_s, 4.8, 1e-9);
  EXPECT_NEAR(s.closest.robot.x_m, 4.8, 1e-9);
  EXPECT_NEAR(s.closest.obstacle.x_m, 5.2, 1e-9);
}

TEST(RunSummary, PairsObstaclesWithTheNearestTruthInTime) {
  ar::RunRecord run;
  run.truth = {{0.0, 0.0, 0.0, 0.0}, {1.0, 5.0, 0.0, 0.0}};
  // At t = 0.9 the robot is at (5, 0) (truth at 1.0): the box 1.0 m ahead in x is 0.45 away.
  run.obstacles = {{0.9, {box(6.0, 0.0, 0.5)}}};
  EXPECT_NEAR(ar::summarize(run, kFootprint).closest.clearance_m, 0.45, 1e-12);
  // A snapshot further than the pairing gap from any truth sample is not used.
  run.obstacles = {{3.0, {box(6.0, 0.0, 0.5)}}};
  EXPECT_TRUE(std::isinf(ar::summarize(run, kFootprint).closest.clearance_m));
}

TEST(RunSummary, WithoutNavigatorStatusTimeIsTheTruthSpan) {
  ar::RunRecord run;
  run.truth = {{2.0, 0.0, 0.0, 0.0}, {3.0, 3.0, 4.0, 0.0}};
  run.goal_reached_t_s = 3.0;
  run.collisions.push_back({2.5, "wall", 1.0, 1.0});
  const ar::RunSummary s = ar::summarize(run, kFootprint);
  EXPECT_FALSE(s.success);
  EXPECT_TRUE(s.goal_reached);
  EXPECT_DOUBLE_EQ(s.time_s, 1.0);
  EXPECT_DOUBLE_EQ(s.path_length_m, 5.0);
  EXPECT_EQ(s.collisions, 1u);
  EXPECT_EQ(s.replans, 0u);
}

TEST(RunSummary, Json) {
  ar::RunRecord run = headOnRun();
  run.reason = "said \"done\"";
  const std::string json = ar::toJson(ar::summarize(run, kFootprint));
  EXPECT_EQ(json,
            "{\n"
            "  \"success\": true,\n"
            "  \"outcome\": \"SUCCEEDED\",\n"
            "  \"reason\": \"said \\\"done\\\"\",\n"
            "  \"goal_reached\": false,\n"
            "  \"time_s\": 10.200,\n"
            "  \"path_length_m\": 10.000,\n"
            "  \"planned_length_m\": 10.000,\n"
            "  \"min_clearance_m\": 0.250,\n"
            "  \"closest_approach\": {\"t_s\": 4.800, \"robot\": [4.800, 0.000], \"obstacle\": "
            "\"box\", \"obstacle_at\": [5.200, 0.700]},\n"
            "  \"collisions\": 0,\n"
            "  \"plans\": 3,\n"
            "  \"replans\": 2,\n"
            "  \"cpu_percent_one_core\": 23.456\n"
            "}\n");
  // Nothing seen: null, not inf.
  const std::string empty = ar::toJson(ar::summarize(ar::RunRecord{}, kFootprint));
  EXPECT_NE(empty.find("\"min_clearance_m\": null"), std::string::npos) << empty;
  EXPECT_NE(empty.find("\"closest_approach\": null"), std::string::npos) << empty;
  EXPECT_NE(empty.find("\"cpu_percent_one_core\": null"), std::string::npos) << empty;
}
