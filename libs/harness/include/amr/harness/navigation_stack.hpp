// The whole navigation stack in the closed-loop harness, as the real graph runs it on simulated
// time (docs/control.md, Closed-loop acceptance): odometry fusion (OdomFusionStage) -> scan
// fusion (both lidars) -> Monte Carlo localization on the scenario's map (map -> odom, post-dated
// as amr_mapping) -> the global costmap (static + obstacle + inflation, as amr_costmap global)
// -> D* Lite (amr_planner's step API, replanning on costmap updates) -> the tracker's rolling
// window and perception::ObstacleTracker (amr_obstacle_tracker) -> the controller and the
// collision monitor (amr_controller, 20 Hz) -> the World's command. Sensor data goes the nodes'
// ways: every cloud at its stamp, every frame through harness.tf().
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/control/collision_monitor.hpp"
#include "amr/control/factory.hpp"
#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/costmap/static_layer.hpp"
#include "amr/fusion/odom_fusion.hpp"
#include "amr/fusion/scan_merger.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/harness/harness.hpp"
#include "amr/localization/monte_carlo_localizer.hpp"
#include "amr/perception/obstacle_tracker.hpp"
#include "amr/planning/global_planner.hpp"

namespace amr::harness {

class OdomFusionStage;

// Every library's parameters, as the nodes are configured. shippedNavigationConfig() fills them
// from config/params/*.yaml (mirrored; tests/navigation_sim checks them against the files).
struct NavigationStackConfig {
  fusion::OdomFusionParams odom_fusion;  // odom_fusion.yaml
  // scan_fusion.yaml; lidars and blocked sectors come from the URDF (as amr_scan_fusion).
  fusion::ScanMergerParams scan_fusion;
  // mapping.yaml, localization mode: the filter's defaults, the start pose with this spread.
  localization::LocalizerParams localizer;
  double transform_tolerance_s = 0.5;  // map -> odom post-dated by this
  double initial_std_xy_m = 0.25;
  double initial_std_yaw_rad = 0.26;
  // Debugging only (separates localization from the rest): map -> odom from the World's truth at
  // each scan's stamp instead of the localizer's estimate (the localizer still runs).
  bool map_to_odom_from_truth = false;
  // global_costmap.yaml (the inflation's footprint is the URDF's).
  costmap::LayeredCostmapParams global_costmap;
  costmap::StaticLayerParams static_layer;
  costmap::ObstacleLayerParams global_obstacles;
  costmap::InflationLayerParams global_inflation;
  planning::GlobalPlannerParams planner;  // planner.yaml
  // obstacle_tracker.yaml: its own window (latest cloud only), the window's time half a
  // revolution before the cloud's stamp.
  costmap::LayeredCostmapParams tracker_window;
  costmap::ObstacleLayerParams tracker_window_layer;
  bool tracker_latest_cloud_only = true;
  double tracker_scan_time_s = 0.143;
  perception::ObstacleTrackerParams tracker;
  // controller.yaml (footprints are the URDF's).
  control::ControllerConfig controller;
  control::CollisionMonitorParams monitor;
  double controller_rate_hz = 20.0;
  double odom_timeout_s = 0.5;
  // Debugging: a line every trace_period_s of simulated time (truth, status, command, monitor).
  std::function<void(const std::string&)> trace;
  double trace_period_s = 0.5;

  std::vector<std::string> validate() const;
};

// The values of the shipped config/params/*.yaml, one place (each file named where it applies).
NavigationStackConfig shippedNavigationConfig();

// The HarnessConfig the stack needs: odometry fusion owns odom -> base_footprint (no wheel tf),
// the IMU on; the depth cameras off (the stack fuses the lidars only, and rendering them is the
// most expensive part of a step).
HarnessConfig navigationHarnessConfig(const std::filesystem::path& scenario_file,
                                      std::uint64_t seed);

struct RunResult {
  bool success = false;                                // the World reported the goal reached
  int collisions = 0;                                  // World collision events
  std::vector<simulation::SimEvent> collision_events;  // when, with what ("wall" or a name)
  // True footprint (the World's collision rectangle at the true pose) to the map's occupied
  // cells and the obstacles' true shapes, 2D, every step; capped at 5 m.
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double time_to_goal_s = std::numeric_limits<double>::quiet_NaN();  // NaN: not reached
  double duration_s = 0.0;                                           // simulated time run
  double path_length_m = 0.0;                                        // true path
  int replans = 0;              // planner searches (the node's replans counter)
  int escape_starts = 0;        // controller entered kEscaping
  int stuck_cycles = 0;         // controller cycles in kStuck
  int monitor_stop_cycles = 0;  // cycles the monitor stopped a command (with a path, fresh odom)
  int monitor_slow_cycles = 0;
  int localization_updates = 0;
  double max_localization_error_m = 0.0;  // at the updates, vs the truth at the scan's stamp
};

// Distance between the robot's rectangle (half extents, centred on `pose`) and the occupied
// cells of `map` and `obstacles` (2D shapes; obstacles entirely above height_m are left out).
// 0 when touching or overlapping; at most cap_m.
class ClearanceMeter {
 public:
  ClearanceMeter(const maps::OccupancyGrid& map, double half_length_m, double half_width_m,
                 double robot_height_m, double cap_m = 5.0);
  double clearance(const geometry::Pose2& pose,
                   std::span<const simulation::ObstacleTruth> obstacles) const;

 private:
  double half_length_m_;
  double half_width_m_;
  double robot_height_m_;
  double cap_m_;
  double resolution_m_;
  // Occupied cells with a free (or outside) 4-neighbour, their centres bucketed by 1 m squares.
  double origin_x_m_ = 0.0;
  double origin_y_m_ = 0.0;
  std::int64_t buckets_x_ = 0;
  std::int64_t buckets_y_ = 0;
  std::vector<std::vector<Eigen::Vector2d>> buckets_;
};

class NavigationStack {
 public:
  // Adds the odometry fusion and the stack's stage to `harness` (which must have been built
  // with wheel_odom_tf false, see navigationHarnessConfig) and sets its command source. The
  // localizer starts at the scenario's start pose. Throws std::invalid_argument for a bad config.
  NavigationStack(Harness& harness, NavigationStackConfig config);
  ~NavigationStack();
  NavigationStack(const NavigationStack&) = delete;
  NavigationStack& operator=(const NavigationStack&) = delete;

  // A goal in map (as /goal_pose to amr_planner).
  planning::GoalCheck setGoal(const geometry::Pose2& goal_map);
  // Steps until the World reports the goal reached, or time_limit_s of simulated time passed.
  RunResult run(double time_limit_s);
  const RunResult& result() const;

  const NavigationStackConfig& config() const;
  const planning::GlobalPlanner& planner() const;
  const control::ControlOutput& lastControl() const;

 private:
  class Impl;
  std::shared_ptr<Impl> impl_;  // also the harness's stage
  Harness& harness_;
};

// One run: a harness on `scenario_file` with `seed`, the stack, the scenario's first goal, until
// the World reports it reached or the scenario's time_limit_s passed.
RunResult runScenario(const std::filesystem::path& scenario_file, std::uint64_t seed,
                      const NavigationStackConfig& config);

// config/scenarios/moving_headon.yaml with the box at `box_speed_mps` on the same keyframe path
// (x 20 -> 6 -> 20 on the corridor line), written into `dir`; returns the file.
std::filesystem::path writeHeadonScenario(double box_speed_mps, const std::filesystem::path& dir);

// The shipped scenario file config/scenarios/<name>.yaml.
std::filesystem::path shippedScenario(const std::string& name);

// A table: seed, success, collisions, min clearance, time to goal, path length (and the
// replans, escapes, monitor stops), one row per run, then the totals.
std::string formatRuns(const std::string& title, std::span<const std::uint64_t> seeds,
                       std::span<const RunResult> runs);

}  // namespace amr::harness
