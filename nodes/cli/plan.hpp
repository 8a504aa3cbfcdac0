#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace amr::cli {

// amr plan: one offline plan (or a file of them) on a map YAML, through the global planner's
// costmap (static layer + inflation) and amr_planning (docs/planning.md, `amr plan`).
struct PlanOptions {
  std::string map_file;
  std::vector<double> start;  // x y, map frame, m
  std::vector<double> goal;
  std::string queries_file;          // lines `sx sy gx gy`; one JSON object per line
  std::string algorithm = "dstar";   // dstar | astar
  double inflation_radius_m = 0.55;  // 0: lethal cells only, unknown counts as lethal
  bool json = false;
};

// Adds `plan` to the app; returns the subcommand (parsed() tells whether it ran).
CLI::App* addPlan(CLI::App& app, PlanOptions& options);
int runPlan(const PlanOptions& options);

}  // namespace amr::cli
