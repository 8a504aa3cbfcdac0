#pragma once

// The global planner's decisions, as a step API (PX4 style: no clock, no DDS; amr_planner feeds
// it, docs/planning.md "amr_planner node"). It owns a copy of the costmap and a Planner on it:
// - setCostmap(full grid): a new geometry rebuilds the planner (and replans the goal); the same
//   geometry queues the cells whose cost differs (a resync after lost updates).
// - applyUpdate(box): writes the box's costs and queues the changed cells.
// - setGoal(pose): validates the goal (outside the map, blocked: moved to the nearest free cell
//   within goal_tolerance_m, or rejected) and asks for a fresh plan.
// - update(now, robot pose): a fresh plan for a new goal; the queued cells through updateCells
//   and replan, at most max_rate_hz; a plan from scratch every full_replan_period_s. With path
//   switch hysteresis: the current path stays unless it became blocked or the new one costs
//   less than (1 - switch_margin_ratio) times the current path's remaining cost.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "amr/costmap/costmap.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/grid/grid_geometry.hpp"
#include "amr/planning/planner.hpp"
#include "amr/planning/smoothing.hpp"

namespace amr::planning {

struct GlobalPlannerParams {
  Algorithm algorithm = Algorithm::kDStarLite;
  PlannerParams planner;              // cost_weight, allow_unknown
  double max_rate_hz = 10.0;          // replans after costmap changes, at most this often
  double full_replan_period_s = 5.0;  // a plan from scratch this often; 0: never
  double goal_tolerance_m = 0.25;     // a blocked goal moves at most this far to a free cell
  double switch_margin_ratio = 0.1;   // a new path must be this much cheaper to replace the old
  bool smoothing = true;              // line-of-sight shortcutting; false: the cell path itself

  /// Readable problems; empty if fine.
  std::vector<std::string> validate() const;
};

enum class GoalStatus : std::uint8_t {
  kAccepted,
  kMoved,               // blocked goal cell: moved to the nearest free cell within tolerance
  kRejectedNoCostmap,   // before the first costmap
  kRejectedOutsideMap,  // not on the costmap (or not finite)
  kRejectedBlocked,     // blocked, and no free cell within goal_tolerance_m
};
std::string_view toString(GoalStatus status);

struct GoalCheck {
  GoalStatus status = GoalStatus::kRejectedNoCostmap;
  geometry::Pose2 goal;  // the goal used (the moved one for kMoved), costmap frame
  grid::Cell cell;
  std::string reason;  // empty for kAccepted
  bool accepted() const { return status == GoalStatus::kAccepted || status == GoalStatus::kMoved; }
};

enum class UpdateStatus : std::uint8_t {
  kApplied,
  kNoCostmap,    // before the first full costmap
  kOutOfBounds,  // the box does not lie on the costmap
  kBadSize,      // data holds not width x height values
};
std::string_view toString(UpdateStatus status);

enum class StepStatus : std::uint8_t {
  kOk,            // a path to the goal is current
  kNoCostmap,     // nothing to plan on yet
  kNoGoal,        // no goal (or cleared)
  kInvalidStart,  // the robot is outside the costmap or in a lethal cell
  kNoPath,        // no path to the goal (reason says which)
};
std::string_view toString(StepStatus status);

enum class Trigger : std::uint8_t {
  kNone,      // nothing to do (or rate limited)
  kNewGoal,   // a new goal, a moved goal or a rebuilt planner: a fresh plan
  kUpdate,    // changed cells: updateCells and replan
  kPeriodic,  // full_replan_period_s elapsed: a plan from scratch
  kRetry,     // the last search failed: tried again (rate limited)
};
std::string_view toString(Trigger trigger);

struct StepResult {
  StepStatus status = StepStatus::kNoGoal;
  std::string reason;  // why, when not kOk
  Trigger trigger = Trigger::kNone;
  bool searched = false;          // a search ran in this step
  bool new_path = false;          // the current path was replaced (cells and poses hold it)
  bool kept = false;              // a search found a path, hysteresis kept the current one
  std::vector<grid::Cell> cells;  // the new cell path (only with new_path)
  std::vector<PathPose> poses;    // the new smoothed path in metres (only with new_path)
  double cost = 0.0;              // the search's path cost (cells), when searched and found
  double current_cost = 0.0;      // the current path's remaining cost (cells)
  std::size_t expansions = 0;     // by this step's search
};

/// The costmap value of a nav_msgs/OccupancyGrid value of the costmap (the inverse of
/// costmap::toOccupancyValue up to its rounding: 0 -> 0, 1..98 -> the least cost mapped there,
/// 99 -> inscribed, 100 -> lethal, -1 and anything else -> unknown).
std::uint8_t costFromOccupancyValue(std::int8_t value);

class GlobalPlanner {
 public:
  /// Throws std::invalid_argument when params.validate() reports problems.
  explicit GlobalPlanner(const GlobalPlannerParams& params);

  const GlobalPlannerParams& params() const { return params_; }
  bool hasCostmap() const { return planner_ != nullptr; }
  const costmap::Costmap& costmap() const { return costmap_; }

  /// A whole costmap. Returns true when the planner was rebuilt (first or new geometry).
  bool setCostmap(const costmap::Costmap& costmap);
  /// A box of costs (row-major, width x height) at cell (x0, y0).
  UpdateStatus applyUpdate(std::int64_t x0, std::int64_t y0, std::uint32_t width,
                           std::uint32_t height, std::span<const std::uint8_t> costs);
  /// Cells changed and not yet given to the planner.
  std::size_t pendingCells() const { return pending_.size(); }

  /// A new goal in the costmap frame; accepted ones replace the current goal and path. A
  /// tolerance <= 0 is params().goal_tolerance_m.
  GoalCheck setGoal(const geometry::Pose2& goal, double tolerance_m = 0.0);
  void clearGoal();
  bool hasGoal() const { return has_goal_; }
  /// The goal in use (after a move), valid with hasGoal().
  const GoalCheck& goal() const { return goal_; }

  /// One decision at time now_s (any monotonic seconds) with the robot at `robot` (costmap
  /// frame).
  StepResult update(double now_s, const geometry::Pose2& robot);

  /// The current path (empty without one).
  const std::vector<grid::Cell>& pathCells() const { return path_cells_; }
  const std::vector<PathPose>& pathPoses() const { return path_poses_; }
  /// Remaining cost of the current path from the point nearest to `robot_cell` (plus the
  /// octile distance to it), on the costmap as the planner knows it; infinity when blocked.
  double remainingCost(const grid::Cell& robot_cell) const;

 private:
  GoalCheck checkGoal(const geometry::Pose2& goal, double tolerance_m) const;
  void flushPending();
  void adopt(const PlanResult& r, StepResult& out);
  StepResult fail(StepResult out, StepStatus status, std::string reason);

  GlobalPlannerParams params_;
  costmap::Costmap costmap_;
  std::unique_ptr<Planner> planner_;
  std::vector<grid::Cell> pending_;
  std::vector<std::uint8_t> pending_mark_;  // 1 per cell already in pending_

  bool has_goal_ = false;
  geometry::Pose2 requested_goal_;  // as given (re-validated when the costmap changes)
  double goal_tolerance_m_ = 0.0;
  GoalCheck goal_;
  bool fresh_plan_needed_ = false;
  bool last_failed_ = false;
  StepStatus last_status_ = StepStatus::kNoGoal;
  std::string last_reason_;
  bool have_planned_ = false;
  double last_search_s_ = 0.0;
  double last_full_s_ = 0.0;

  std::vector<grid::Cell> path_cells_;
  std::vector<PathPose> path_poses_;
};

}  // namespace amr::planning
