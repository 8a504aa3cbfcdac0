// The process test: amr_planner beside amr_simulator (cameras off, odom tf off),
// amr_robot_state_publisher, amr_odom_fusion (odom -> base_footprint), amr_scan_fusion,
// amr_mapping (localization on cim_lab) and amr_costmap (global), all on sim time, as
// config/launch/sim.yaml runs them. The robot stands at (1, 0) in the corridor.
//  1. A /goal_pose at (5, 0) gives a /plan that starts within 0.25 m of the true pose, ends at
//     the goal (within one cell), and has no pose in a lethal cell of the costmap.
//  2. At sim time kAppearS a 0.4 m box jumps onto that path at (3, 0) (it waited out of the
//     lidars' range). Within 0.5 s a new /plan arrives that keeps 0.1 m clear of its footprint.
//     The latency is measured on sim time: the /plan header stamp (the planner's sim clock when
//     it published) minus kAppearS. It includes the lidar revolution that first sees the box,
//     scan fusion, the costmap update and the planner's tick. The wall time from the costmap
//     update that first marked the box to that /plan is printed too.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "planner_probe.hpp"
#include "sim_graph.hpp"

namespace {

using namespace amr::test::planner;

std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

constexpr double kGoalX = 5.0, kGoalY = 0.0;
constexpr double kBoxX = 3.0, kBoxY = 0.0, kHalf = 0.2;
constexpr double kAppearS = 12.0;  // sim time: the first plan must come before it
constexpr double kClearM = 0.1;    // a replanned path keeps this far out of the box

std::string writeScenario() {
  std::string path = "/tmp/" + amr::test::unique("planner_appearing") + ".yaml";
  std::ofstream f(path);
  f << "name: planner_appearing\n"
    << "description: a box appears on the planned path 2 m ahead of the robot\n"
    << "map: " << source("config/maps/cim_lab.yaml") << "\n"
    << "seed: 1\ntime_limit_s: 600.0\n"
    << "start: {x: 1.0, y: 0.0, yaw: 0.0}\n"
    << "goals:\n  - {x: " << kGoalX << ", y: " << kGoalY << ", yaw: 0.0}\n"
    << "obstacles:\n"
    << "  - name: box\n"
    << "    shape: {type: box, size_x_m: 0.4, size_y_m: 0.4, height_m: 0.5}\n"
    << "    pose: {x: 28.0, y: 6.0}\n"
    << "    motion:\n"
    << "      type: keyframes\n"
    << "      loop: false\n"
    << "      keyframes:\n"
    << "        - {t_s: 0.0, x: 28.0, y: 6.0}\n"
    << "        - {t_s: " << kAppearS - 0.01 << ", x: 28.0, y: 6.0}\n"
    << "        - {t_s: " << kAppearS << ", x: " << kBoxX << ", y: " << kBoxY << "}\n";
  return path;
}

bool inBox(const Pose& p, double margin) {
  return std::abs(p.x - kBoxX) < kHalf + margin && std::abs(p.y - kBoxY) < kHalf + margin;
}

// The first pose of `plan` in a lethal cell of `g` (100), or -1.
int lethalPose(const Plan& plan, const Grid& g) {
  for (std::size_t i = 0; i < plan.poses.size(); ++i) {
    const auto cx = g.cellX(plan.poses[i].x);
    const auto cy = g.cellY(plan.poses[i].y);
    if (cx < 0 || cy < 0 || cx >= g.width || cy >= g.height || g.at(cx, cy) == 100)
      return static_cast<int>(i);
  }
  return -1;
}

TEST(PlannerSim, GoalPoseGivesAPlanAndAnObstacleAReplanWithinHalfASecond) {
  Probe probe;  // first: it chooses the domain the children inherit
  const std::string scenario = writeScenario();
  amr::test::SimGraphOptions graph_options;
  graph_options.sim_params = "config/params/demo.yaml";  // odom -> base_footprint from the fusion
  graph_options.scenario_file = scenario;
  graph_options.odom_fusion = true;
  graph_options.global_costmap = true;
  graph_options.planner = true;
  amr::test::SimGraph graph(graph_options);
  const auto output = [&] { return graph.output(); };
  const Grid& g = probe.global;
  ASSERT_TRUE(probe.spinUntil([&] { return g.fulls > 0 && probe.truths > 0; }, 30s)) << output();
  ASSERT_TRUE(probe.goalsMatched(10s)) << output();

  // 1. A goal: repeated each second until a /plan comes (goals are volatile, and tf may not
  // hold map -> base_footprint yet).
  auto last_send = Clock::now() - 10s;
  std::size_t goals_sent = 0;
  ASSERT_TRUE(probe.spinUntil([&] { return !probe.plans.empty(); }, 20s,
                              [&] {
                                if (Clock::now() - last_send < 1s) return;
                                last_send = Clock::now();
                                probe.sendGoalPose(kGoalX, kGoalY, 0.0);
                                ++goals_sent;
                              }))
      << output();
  const Plan first = probe.plans.back();
  ASSERT_LT(static_cast<double>(first.stamp_ns) * 1e-9, kAppearS - 0.5)
      << "the first plan came too late for the test: the box is already there";
  ASSERT_GE(first.poses.size(), 2U);
  EXPECT_EQ(first.frame, "map");
  const double start_error =
      std::hypot(first.poses.front().x - probe.truth.x, first.poses.front().y - probe.truth.y);
  EXPECT_LT(start_error, 0.25) << "true pose (" << probe.truth.x << ", " << probe.truth.y << ")";
  EXPECT_LT(std::hypot(first.poses.back().x - kGoalX, first.poses.back().y - kGoalY), 0.05);
  EXPECT_EQ(lethalPose(first, g), -1);
  bool crosses = false;
  for (const auto& p : first.poses)
    crosses = crosses || inBox(p, 0.0);
  ASSERT_TRUE(crosses) << "the box must appear on the first path";
  std::printf("first plan: %zu poses, starts %.3f m from the true pose, at t = %.3f s\n",
              first.poses.size(), start_error, static_cast<double>(first.stamp_ns) * 1e-9);

  // 2. The box appears: a new /plan clear of its footprint.
  const auto found = [&] {
    for (const auto& p : probe.plans) {
      if (static_cast<double>(p.stamp_ns) * 1e-9 < kAppearS) continue;
      bool clear = true;
      for (const auto& q : p.poses)
        clear = clear && !inBox(q, kClearM);
      if (clear) return &p;
    }
    return static_cast<const Plan*>(nullptr);
  };
  ASSERT_TRUE(probe.spinUntil(
      [&] { return found() != nullptr || graph.simulator().wait(0ms).has_value(); }, 40s))
      << output();
  ASSERT_NE(found(), nullptr) << probe.plans.size() << " plans\n" << output();
  const Plan around = *found();
  // Hysteresis: the costmap's updates before the box (lidar noise at the walls) and the full
  // replans every 5 s do not flip the path while the robot stands.
  std::size_t before_box = 0;
  for (const auto& p : probe.plans)
    before_box += static_cast<double>(p.stamp_ns) * 1e-9 < kAppearS ? 1 : 0;
  std::size_t updates_before_box = 0;
  for (const auto& u : g.updates)
    updates_before_box += static_cast<double>(u.stamp_ns) * 1e-9 < kAppearS ? 1 : 0;
  std::printf("%zu /plan for %zu goal(s) before the box, through %zu costmap updates\n", before_box,
              goals_sent, updates_before_box);
  EXPECT_GT(updates_before_box, 10U);
  EXPECT_LE(before_box, goals_sent) << "a path flipped without a reason";
  const double latency_s = static_cast<double>(around.stamp_ns) * 1e-9 - kAppearS;
  // The first costmap update that marked the box's face (lethal within 0.05 m of x = 2.8).
  double planner_wall_ms = NAN;
  for (std::size_t i = 0; i < g.updates.size(); ++i) {
    const auto& u = g.updates[i];
    if (static_cast<double>(u.stamp_ns) * 1e-9 < kAppearS) continue;
    bool marks = false;
    for (int k = -1; k <= 1; ++k) {
      const auto cx = g.cellX(kBoxX - kHalf + 0.05 * k);
      const auto cy = g.cellY(kBoxY);
      marks = marks || (u.covers(cx, cy) && u.at(cx, cy) == 100);
    }
    if (marks) {
      planner_wall_ms =
          std::chrono::duration<double, std::milli>(around.received - probe.update_received[i])
              .count();
      break;
    }
  }
  std::printf(
      "replan around the box: /plan stamped %.3f s after the box appeared (sim time); %.1f ms "
      "wall from the costmap update that marked it to the /plan; %zu poses\n",
      latency_s, planner_wall_ms, around.poses.size());
  EXPECT_GE(latency_s, 0.0);
  EXPECT_LE(latency_s, 0.5) << "the issue's bound";
  EXPECT_EQ(lethalPose(around, g), -1);
  EXPECT_LT(std::hypot(around.poses.back().x - kGoalX, around.poses.back().y - kGoalY), 0.05);
  EXPECT_LT(
      std::hypot(around.poses.front().x - probe.truth.x, around.poses.front().y - probe.truth.y),
      0.25);
  std::remove(scenario.c_str());
}

}  // namespace
