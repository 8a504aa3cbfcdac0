#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace amr::cli {

// amr goal X Y [YAW]: a navigation goal through the goal protocol (docs/navigation-protocol.md,
// docs/navigation.md): acknowledged by the navigator, then, with --wait, followed to its end.
struct GoalOptions {
  std::vector<double> pose;  // x y [yaw], frame units (m, rad)
  std::string frame = "map";
  bool wait = false;
  double timeout_s = 0.0;          // --wait: cancel and exit 3 after this (0: never)
  double ack_timeout_s = 5.0;      // no ACCEPTED / REJECTED within this: "no navigator", exit 1
  double xy_tolerance_m = 0.0;     // 0: the navigator's default
  double yaw_tolerance_rad = 0.0;  // 0: the navigator's default; without YAW: any heading
  double goal_timeout_s = 0.0;     // the navigator fails the goal after this (0: its default)
};

// amr cancel [GOAL_ID]: cancels a goal (no id: the goal of the latest status).
struct CancelOptions {
  std::string goal_id;
  double timeout_s = 5.0;  // for the status, the match and the CANCELED answer
};

CLI::App* addGoal(CLI::App& app, GoalOptions& options);
int runGoal(const GoalOptions& options);
CLI::App* addCancel(CLI::App& app, CancelOptions& options);
int runCancel(const CancelOptions& options);

}  // namespace amr::cli
