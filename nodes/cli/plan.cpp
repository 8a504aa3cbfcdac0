#include "plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "amr/costmap/costmap.hpp"
#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/static_layer.hpp"
#include "amr/maps/map_io.hpp"
#include "amr/planning/planner.hpp"
#include "amr/planning/smoothing.hpp"
#include "amr/robot_model/footprint.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/runtime/config_path.hpp"
#include "cli_validate.hpp"

namespace amr::cli {

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kRobotDescription = "config/robot/scout_mini.urdf";

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Bad input (map, robot description, queries file): exit code 2 with this message.
struct InputError {
  std::string message;
};

struct PlanCostmap {
  costmap::Costmap costmap;
  double inscribed_m = 0.0;  // 0 without inflation
  double build_ms = 0.0;     // map load excluded
};

// The global planner's costmap of a map: the static layer (occupied -> lethal, unknown ->
// unknown), then inflation with the robot's footprint radii; radius 0: lethal cells only, and
// unknown cells become lethal (nothing may be assumed about them without inflation's context).
PlanCostmap buildCostmap(const maps::OccupancyGrid& grid, double inflation_radius_m) {
  const auto t0 = Clock::now();
  PlanCostmap out;
  costmap::LayeredCostmap layered{costmap::LayeredCostmapParams{.track_unknown_space = true}};
  auto static_layer = std::make_shared<costmap::StaticLayer>();
  const costmap::MapStatus status = static_layer->setMap(grid);
  if (status != costmap::MapStatus::kAccepted) {
    throw InputError{"map: " + std::string(costmap::toString(status)) +
                     (status == costmap::MapStatus::kRotated
                          ? " (origin yaw must be 0: costmaps are axis-aligned with the map)"
                          : "")};
  }
  layered.addLayer(static_layer);
  if (inflation_radius_m > 0.0) {
    std::vector<Eigen::Vector2d> footprint;
    try {
      const auto model =
          robot_model::loadUrdfFile(resolveConfigPath(kRobotDescription, AMR_SOURCE_DIR));
      footprint = robot_model::footprintPolygon(model);
    } catch (const std::exception& e) {
      throw InputError{std::string("robot description: ") + e.what()};
    }
    auto inflation = std::make_shared<costmap::InflationLayer>(
        costmap::InflationLayerParams{.inflation_radius_m = inflation_radius_m}, footprint);
    out.inscribed_m = inflation->radii().inscribed_m;
    layered.addLayer(inflation);
  }
  layered.update(0.0, 0.0);
  out.costmap = layered.costmap();
  if (inflation_radius_m == 0.0) {
    for (std::uint8_t& c : out.costmap.data()) {
      if (c == costmap::kNoInformation) c = costmap::kLethalObstacle;
    }
  }
  out.build_ms = msSince(t0);
  return out;
}

std::string number(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string point(double x, double y) {
  return "(" + number(x, 3) + ", " + number(y, 3) + ")";
}

struct Query {
  double sx_m, sy_m, gx_m, gy_m;
};

struct Outcome {
  std::string status;  // ok | no_path | invalid
  std::string reason;  // why not ok
  planning::PlanResult result;
  std::vector<planning::PathPose> path;
  double length_m = 0.0;
  double smoothed_length_m = 0.0;
  double time_ms = 0.0;
};

// Why a start (may be inscribed or unknown: the robot can leave it) or goal (must be enterable)
// cannot be used; empty if it can.
std::string cellProblem(const costmap::Costmap& cm, const planning::GridGraph& graph,
                        const std::string& what, double x_m, double y_m, bool is_goal) {
  const auto cell = cm.worldToCell(x_m, y_m);
  const auto& g = cm.geometry();
  if (!cell) {
    const double x1 = g.origin_x_m + g.resolution_m * g.width;
    const double y1 = g.origin_y_m + g.resolution_m * g.height;
    return what + " " + point(x_m, y_m) + " is outside the map (x in [" + number(g.origin_x_m, 3) +
           ", " + number(x1, 3) + "), y in [" + number(g.origin_y_m, 3) + ", " + number(y1, 3) +
           "))";
  }
  const std::uint8_t cost = cm.cost(cell->x, cell->y);
  const std::string where = what + " " + point(x_m, y_m) + " (cell " + std::to_string(cell->x) +
                            ", " + std::to_string(cell->y) + ")";
  if (cost == costmap::kLethalObstacle) return where + " is in a lethal cell";
  if (is_goal && !graph.enterableCost(cost)) {
    return where + (cost == costmap::kInscribedInflatedObstacle
                        ? " is in an inscribed cell (the robot would touch an obstacle)"
                        : " is in an unknown cell");
  }
  return {};
}

Outcome planQuery(planning::Planner& planner, const costmap::Costmap& cm, const Query& q) {
  Outcome out;
  const planning::GridGraph& graph = planner.graph();
  std::string problem = cellProblem(cm, graph, "start", q.sx_m, q.sy_m, false);
  if (problem.empty()) problem = cellProblem(cm, graph, "goal", q.gx_m, q.gy_m, true);
  if (!problem.empty()) {
    out.status = "invalid";
    out.reason = std::move(problem);
    return out;
  }
  const grid::Cell start = *cm.worldToCell(q.sx_m, q.sy_m);
  const grid::Cell goal = *cm.worldToCell(q.gx_m, q.gy_m);
  const auto t0 = Clock::now();
  out.result = planner.plan(start, goal);
  out.time_ms = msSince(t0);
  switch (out.result.status) {
    case planning::PlanStatus::kOk:
      out.status = "ok";
      break;
    case planning::PlanStatus::kNoPath:
      out.status = "no_path";
      out.reason = "no path from " + point(q.sx_m, q.sy_m) + " to " + point(q.gx_m, q.gy_m);
      return out;
    default:
      out.status = "invalid";
      out.reason = std::string(planning::toString(out.result.status));
      return out;
  }
  const auto& cells = out.result.cells;
  for (std::size_t i = 1; i < cells.size(); ++i) {
    const bool diagonal = cells[i].x != cells[i - 1].x && cells[i].y != cells[i - 1].y;
    out.length_m += (diagonal ? std::sqrt(2.0) : 1.0) * cm.resolution();
  }
  out.path = planning::smoothPath(graph, cells);
  for (std::size_t i = 1; i < out.path.size(); ++i) {
    out.smoothed_length_m +=
        std::hypot(out.path[i].x_m - out.path[i - 1].x_m, out.path[i].y_m - out.path[i - 1].y_m);
  }
  return out;
}

// Exactly the fields of the issue: status, length_m, smoothed_length_m, cost (null without a
// path: JSON has no infinity), expansions, time_ms, cells, path.
std::string toJson(const Outcome& o) {
  std::string s = "{\"status\":\"" + o.status + "\",\"length_m\":" + number(o.length_m, 6) +
                  ",\"smoothed_length_m\":" + number(o.smoothed_length_m, 6) + ",\"cost\":" +
                  (o.status == "ok" ? number(o.result.cost, 6) : std::string("null")) +
                  ",\"expansions\":" + std::to_string(o.result.expansions) +
                  ",\"time_ms\":" + number(o.time_ms, 3) + ",\"cells\":[";
  for (std::size_t i = 0; i < o.result.cells.size(); ++i) {
    const auto& c = o.result.cells[i];
    s += (i == 0 ? "[" : ",[") + std::to_string(c.x) + "," + std::to_string(c.y) + "]";
  }
  s += "],\"path\":[";
  for (std::size_t i = 0; i < o.path.size(); ++i) {
    s += (i == 0 ? "[" : ",[") + number(o.path[i].x_m, 4) + "," + number(o.path[i].y_m, 4) + "]";
  }
  return s + "]}";
}

void printHuman(const Outcome& o, const PlanOptions& opts, const PlanCostmap& pc) {
  const auto& g = pc.costmap.geometry();
  std::cout << "costmap: " << g.width << "x" << g.height << " cells at " << g.resolution_m
            << " m, ";
  if (opts.inflation_radius_m > 0.0) {
    std::cout << "inflation " << number(opts.inflation_radius_m, 3) << " m, inscribed "
              << number(pc.inscribed_m, 3) << " m";
  } else {
    std::cout << "lethal cells only (unknown = lethal)";
  }
  std::cout << " (built in " << number(pc.build_ms, 1) << " ms)\n";
  std::cout << "status: " << o.status << " (" << opts.algorithm << ")\n";
  std::cout << "expansions: " << o.result.expansions << "\n";
  std::cout << "time: " << number(o.time_ms, 3) << " ms (search)\n";
  if (o.status != "ok") return;
  std::cout << "length: " << number(o.length_m, 3) << " m (cell path, " << o.result.cells.size()
            << " cells), smoothed " << number(o.smoothed_length_m, 3) << " m\n";
  std::cout << "cost: " << number(o.result.cost, 3)
            << " (cells, each step weighted by its inflation cost)\n";
  std::cout << "path: " << o.path.size() << " poses (x m, y m, yaw rad; map frame)\n";
  for (const auto& p : o.path) {
    std::cout << "  " << number(p.x_m, 3) << " " << number(p.y_m, 3) << " " << number(p.yaw_rad, 3)
              << "\n";
  }
}

// Lines `sx sy gx gy` (4 finite numbers); blank lines and lines starting with '#' are skipped.
std::vector<std::pair<int, Query>> readQueries(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError{"queries: cannot read " + file};
  std::vector<std::pair<int, Query>> queries;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string w; words >> w;)
      tokens.push_back(w);
    if (tokens.empty() || tokens.front().front() == '#') continue;
    double v[4] = {};
    bool good = tokens.size() == 4;
    for (std::size_t i = 0; good && i < 4; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(tokens[i].c_str(), &end);
      good = end != tokens[i].c_str() && *end == '\0' && std::isfinite(v[i]);
    }
    if (!good) {
      throw InputError{"queries: " + file + ":" + std::to_string(line_no) +
                       ": expected 'sx sy gx gy' (4 numbers), got '" + line + "'"};
    }
    queries.emplace_back(line_no, Query{v[0], v[1], v[2], v[3]});
  }
  if (in.bad()) throw InputError{"queries: cannot read " + file};
  if (queries.empty()) throw InputError{"queries: " + file + " holds no query"};
  return queries;
}

int exitCode(const std::string& status) {
  if (status == "ok") return 0;
  if (status == "no_path") return 1;
  return 2;
}

}  // namespace

CLI::App* addPlan(CLI::App& app, PlanOptions& options) {
  auto* plan = app.add_subcommand("plan", "plan a path offline on a map file (D* Lite or A*)");
  plan->add_option("--map", options.map_file, "map YAML (Nav2 map_server format)")->required();
  auto* start = plan->add_option("--start", options.start, "start X Y in the map frame (m)")
                    ->expected(2)
                    ->check(numberIn(-1e9, 1e9));
  auto* goal = plan->add_option("--goal", options.goal, "goal X Y in the map frame (m)")
                   ->expected(2)
                   ->check(numberIn(-1e9, 1e9));
  auto* queries =
      plan->add_option("--queries", options.queries_file,
                       "file of lines 'sx sy gx gy' (m; '#' comments): one JSON object per line, "
                       "one map load for all")
          ->excludes(start)
          ->excludes(goal);
  start->needs(goal);
  goal->needs(start);
  plan->add_option("--algorithm", options.algorithm, "dstar (D* Lite) or astar")
      ->check(CLI::IsMember({"dstar", "astar"}));
  plan->add_option("--inflation-radius", options.inflation_radius_m,
                   "inflation radius in m; default 0.55 (Nav2's inflation_radius), with the "
                   "inscribed radius of the footprint of config/robot/scout_mini.urdf and "
                   "cost_scaling_factor 3.0 (amr_costmap's default); 0: the map's lethal cells "
                   "only, unknown cells count as lethal")
      ->check(numberIn(0.0, 100.0));
  plan->add_flag("--json", options.json, "print one JSON object (implied by --queries)");
  plan->callback([start, queries] {
    if (start->count() == 0 && queries->count() == 0) {
      throw CLI::RequiredError("--start X Y --goal X Y or --queries FILE");
    }
  });
  return plan;
}

int runPlan(const PlanOptions& options) {
  try {
    std::vector<std::pair<int, Query>> queries;
    if (!options.queries_file.empty()) {
      queries = readQueries(options.queries_file);
    } else {
      queries.emplace_back(0, Query{options.start.at(0), options.start.at(1), options.goal.at(0),
                                    options.goal.at(1)});
    }
    maps::OccupancyGrid grid;
    try {
      grid = maps::loadMap(options.map_file);
    } catch (const std::exception& e) {
      throw InputError{std::string("map: ") + e.what()};
    }
    const PlanCostmap pc = buildCostmap(grid, options.inflation_radius_m);
    const auto planner =
        planning::makePlanner(options.algorithm == "astar" ? planning::Algorithm::kAStar
                                                           : planning::Algorithm::kDStarLite,
                              pc.costmap, planning::PlannerParams{});
    if (options.queries_file.empty()) {
      const Outcome o = planQuery(*planner, pc.costmap, queries.front().second);
      if (!o.reason.empty()) std::cerr << "amr plan: " << o.reason << "\n";
      if (options.json) {
        std::cout << toJson(o) << "\n";
      } else {
        printHuman(o, options, pc);
      }
      return exitCode(o.status);
    }
    int code = 0;
    for (const auto& [line_no, q] : queries) {
      const Outcome o = planQuery(*planner, pc.costmap, q);
      if (!o.reason.empty()) {
        std::cerr << "amr plan: " << options.queries_file << ":" << line_no << ": " << o.reason
                  << "\n";
      }
      std::cout << toJson(o) << "\n";
      code = std::max(code, exitCode(o.status));
    }
    return code;
  } catch (const InputError& e) {
    std::cerr << "amr plan: " << e.message << "\n";
    return 2;
  }
}

}  // namespace amr::cli
