// A navigation run as recorded from the graph (map, every plan, the true trajectory and obstacles,
// the tracks, simulator events, the navigator's outcome), its summary (docs/navigation.md, The
// demo's run report) and the summary as JSON. All poses are in the map frame, times in seconds
// of the graph's clock. No DDS, no clock.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/maps/occupancy_grid.hpp"

namespace amr::report {

struct TimedPose {
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

enum class ObstacleShape : std::uint8_t { kBox, kCircle };

// A true obstacle (simulator ground truth). kCircle: cylinders and spheres, size_x_m is the
// diameter.
struct ObstacleState {
  std::string name;
  ObstacleShape shape = ObstacleShape::kBox;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double size_x_m = 0.0;
  double size_y_m = 0.0;
};

struct ObstacleSnapshot {
  double t_s = 0.0;
  std::vector<ObstacleState> obstacles;
};

// One track at one time, already in the map frame.
struct TrackPoint {
  double t_s = 0.0;
  std::uint32_t id = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 0.0;
  bool moving = false;
};

struct PlanSnapshot {
  double t_s = 0.0;
  std::vector<Eigen::Vector2d> points;
};

struct Collision {
  double t_s = 0.0;
  std::string detail;  // "wall" or the obstacle's name
  double x_m = 0.0;
  double y_m = 0.0;
};

struct RunRecord {
  std::optional<maps::OccupancyGrid> map;
  std::vector<PlanSnapshot> plans;          // every /plan message, in arrival order
  std::vector<TimedPose> truth;             // the true robot pose (base_footprint), in time order
  std::vector<ObstacleSnapshot> obstacles;  // true obstacles, in time order
  std::vector<TrackPoint> tracks;
  std::vector<Collision> collisions;
  std::optional<double> goal_reached_t_s;  // the simulator's first GOAL_REACHED event
  // The navigator's last goal: state name ("SUCCEEDED", "FAILED", ...; empty: no status seen),
  // reason, the goal's elapsed time and its target.
  std::string outcome;
  std::string reason;
  std::optional<double> elapsed_s;
  std::optional<Eigen::Vector2d> goal;
  std::optional<double> cpu_percent;  // navigation nodes together, % of one core
};

struct ClosestApproach {
  // Footprint to obstacle outline; +inf when no obstacle was ever seen, 0 on contact.
  double clearance_m = std::numeric_limits<double>::infinity();
  TimedPose robot;
  ObstacleState obstacle;
};

struct RunSummary {
  bool success = false;  // the navigator reported SUCCEEDED
  std::string outcome;
  std::string reason;
  double time_s = 0.0;            // the navigator's elapsed time, else the span of the truth
  double path_length_m = 0.0;     // driven: along the true trajectory
  double planned_length_m = 0.0;  // the first non-empty plan's length (0 without)
  ClosestApproach closest;
  std::size_t collisions = 0;
  std::size_t plans = 0;      // distinct consecutive non-empty plans
  std::size_t replans = 0;    // plans - 1 (0 without plans)
  bool goal_reached = false;  // the simulator's GOAL_REACHED event
  std::optional<double> cpu_percent;
};

// Distance between the robot's footprint (a convex polygon in base_footprint, counter-clockwise)
// at `robot` and the obstacle's outline; 0 when they touch or overlap.
double footprintClearance(const std::vector<Eigen::Vector2d>& footprint, const TimedPose& robot,
                          const ObstacleState& obstacle);

// The closest approach pairs each obstacle snapshot with the truth sample nearest in time
// (at most max_pairing_gap_s apart; others are skipped).
RunSummary summarize(const RunRecord& run, const std::vector<Eigen::Vector2d>& footprint,
                     double max_pairing_gap_s = 0.1);

// {"success": true, "outcome": "SUCCEEDED", ..., "min_clearance_m": 0.41, ...}; non-finite
// numbers are null.
std::string toJson(const RunSummary& summary);

}  // namespace amr::report
