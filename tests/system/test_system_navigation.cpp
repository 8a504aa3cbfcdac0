// Issue 15's process test: the whole navigation graph as processes over DDS on loopback, as
// config/launch/sim.yaml runs it without the navigator: amr_simulator (corridor_static, sensor
// noise on, cameras off, odom tf off), amr_robot_state_publisher, amr_odom_fusion, amr_scan_fusion,
// amr_mapping (localization on cim_lab), amr_costmap (global and local), amr_obstacle_tracker,
// amr_planner and amr_controller, all on sim time. One /goal_pose at the corridor's far end (27, 0)
// must give the World's goal-reached event on sim/events with no collision event, within the
// scenario's time limit (sim time), and the controller must have driven (FOLLOWING cycles,
// /cmd_vel above 0.3 m/s).
// Then the clean exit issue 16 asks for: SIGINT to every node at once (Ctrl-C), each
// exits 0 within 5 s, no process is left, and discovery shows no participant of theirs within 1 s
// (less than the 2 s lease: each node deleted its own).
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clean_exit.hpp"
#include "sim_graph.hpp"
#include "system_probe.hpp"

namespace {

using namespace amr::test::system;
using SimEvent = amr::msg::SimEventConstants;

constexpr double kGoalX = 27.0, kGoalY = 0.0;
constexpr double kTimeLimitS = 120.0;  // corridor_static's time_limit_s (sim time)
// Twice real time: the graph used half of one core at x2 (31 s CPU over a 62 s run, 10 nodes),
// and the simulator kept x2.00 with the machine's load at 5 on 2 cores.
constexpr double kRate = 2.0;

double cpuOfChildren() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

TEST(SystemNavigation, CorridorStaticGoalPoseReachedWithoutCollisionThenCleanExit) {
  Probe probe;  // first: it chooses the domain the children inherit
  amr::test::ParticipantWatch participants(*probe.node);
  amr::test::SimGraphOptions o;
  o.sim_params = "config/params/demo.yaml";  // odom -> base_footprint from the odometry fusion
  o.scenario_file = amr::test::sourceDir() + "/config/scenarios/corridor_static.yaml";
  o.sim_args = {"--param", "rate:=" + std::to_string(kRate)};
  o.odom_fusion = true;
  o.global_costmap = true;
  o.local_costmap = true;
  o.obstacle_tracker = true;
  o.planner = true;
  o.controller = true;
  const auto wall_start = Clock::now();
  const double cpu_before = cpuOfChildren();
  amr::test::SimGraph graph(o);
  const auto output = [&] { return graph.output(); };
  const std::size_t nodes = graph.processes().size();

  ASSERT_TRUE(probe.spinUntil([&] { return probe.truths > 0 && probe.sim_ns > 0; }, 30s))
      << output();
  ASSERT_TRUE(probe.goalMatched(20s)) << output();

  // The goal, repeated each second until a /plan comes (tf may not hold map -> base_footprint
  // at first, and the global costmap may not be there yet).
  auto last_send = Clock::now() - 10s;
  ASSERT_TRUE(probe.spinUntil([&] { return probe.plans > 0; }, 30s,
                              [&] {
                                if (Clock::now() - last_send < 1s) return;
                                last_send = Clock::now();
                                probe.sendGoalPose(kGoalX, kGoalY, 0.0);
                              }))
      << output();
  const double goal_sent_s = probe.simSeconds();

  // Until the goal is reached, or a collision, or the time limit (sim time). The wall guard
  // (150 s at x2, under the ctest timeout) only ends a simulator the CPU slowed below x0.8; the
  // first line printed then shows the factor it kept.
  const auto wall_limit =
      std::chrono::milliseconds(static_cast<long long>(1000.0 * (kTimeLimitS / kRate * 2.5)));
  probe.spinUntil(
      [&] {
        return probe.firstEvent(SimEvent::GOAL_REACHED) != nullptr ||
               probe.firstEvent(SimEvent::COLLISION) != nullptr ||
               probe.simSeconds() > kTimeLimitS || graph.simulator().wait(0ms).has_value();
      },
      wall_limit);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();

  // CPU per node, read while they still run.
  double cpu_total_s = 0.0;
  std::string cpu_line;
  for (const auto& p : graph.processes()) {
    const double s = amr::test::cpuSeconds(p.process->pid());
    cpu_total_s += std::isfinite(s) ? s : 0.0;
    char part[96];
    std::snprintf(part, sizeof part, " %s %.1f", p.name.c_str(), s);
    cpu_line += part;
  }
  const auto seen = participants.remote();

  std::string states;
  for (const auto& [name, n] : probe.controller_states)
    states += " " + name + "=" + std::to_string(n);
  std::string reasons;
  for (const auto& [name, n] : probe.monitor_reasons)
    reasons += " " + name + "=" + std::to_string(n);
  const auto* goal = probe.firstEvent(SimEvent::GOAL_REACHED);
  const auto* collision = probe.firstEvent(SimEvent::COLLISION);
  std::printf(
      "goal %s at sim %.1f s (%.1f s after the goal was sent), robot at (%.2f, %.2f), %.1f m "
      "travelled; wall %.1f s at rate %.1f (sim %.1f s over it: the CPU kept x%.2f)\n",
      goal != nullptr ? "reached" : "NOT reached", goal != nullptr ? goal->t_s : probe.simSeconds(),
      (goal != nullptr ? goal->t_s : probe.simSeconds()) - goal_sent_s, probe.truth_x,
      probe.truth_y, probe.travelled_m, wall_s, kRate, probe.simSeconds(),
      probe.simSeconds() / wall_s);
  std::printf("closest approach (controller, footprint to the nearest point): %.3f m\n",
              probe.min_clearance_m);
  std::printf(
      "controller cycles:%s; monitor:%s; /cmd_vel %zu (%zu moving, max %.2f m/s); %zu "
      "/plan\n",
      states.c_str(), reasons.c_str(), probe.cmds, probe.moving_cmds, probe.max_cmd_speed_mps,
      probe.plans);
  std::printf("CPU s per node:%s; total %.1f s over %.1f s wall = %.0f%% of one core\n",
              cpu_line.c_str(), cpu_total_s, wall_s, 100.0 * cpu_total_s / wall_s);

  if (collision != nullptr)
    ADD_FAILURE() << "collision with " << collision->detail << " at sim " << collision->t_s
                  << " s, robot at (" << collision->x << ", " << collision->y << ")\n"
                  << output();
  EXPECT_NE(goal, nullptr) << "the robot stopped at (" << probe.truth_x << ", " << probe.truth_y
                           << ") at sim " << probe.simSeconds()
                           << " s; the controller's last status: " << probe.last_status_text << "\n"
                           << output();
  if (goal != nullptr) {
    EXPECT_LE(goal->t_s, kTimeLimitS);
  }
  EXPECT_GT(probe.controller_states["following"], 100U) << states;
  EXPECT_GT(probe.max_cmd_speed_mps, 0.3) << "the controller never drove at speed";
  EXPECT_GT(probe.moving_cmds, 100U);
  // Every node was discovered (one participant each), so the check after the stop can fail.
  EXPECT_GE(seen.size(), nodes);

  // Clean exit.
  const auto reports = amr::test::expectCleanStop(graph, participants, output());
  std::printf("stopped: %zu nodes exited; CPU of all children %.1f s\n", reports.size(),
              cpuOfChildren() - cpu_before);
}

}  // namespace
