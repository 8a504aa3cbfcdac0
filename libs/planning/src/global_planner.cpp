#include "amr/planning/global_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

namespace amr::planning {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string xy(double x, double y) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", x, y);
  return buf;
}

std::string cellText(const grid::Cell& c) {
  return "cell (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ")";
}

std::string costText(std::uint8_t cost) {
  if (cost == costmap::kLethalObstacle) return "lethal";
  if (cost == costmap::kInscribedInflatedObstacle) return "inscribed";
  if (cost == costmap::kNoInformation) return "unknown";
  return "cost " + std::to_string(cost);
}

double octile(const grid::Cell& a, const grid::Cell& b) {
  const auto dx = static_cast<double>(std::abs(a.x - b.x));
  const auto dy = static_cast<double>(std::abs(a.y - b.y));
  return std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy);
}

}  // namespace

std::vector<std::string> GlobalPlannerParams::validate() const {
  std::vector<std::string> errors = planner.validate();
  if (!std::isfinite(max_rate_hz) || max_rate_hz <= 0.0 || max_rate_hz > 1000.0)
    errors.emplace_back("max_rate_hz must be in (0, 1000]");
  if (!std::isfinite(full_replan_period_s) || full_replan_period_s < 0.0)
    errors.emplace_back("full_replan_period_s must be >= 0 (0: never)");
  if (!std::isfinite(goal_tolerance_m) || goal_tolerance_m < 0.0 || goal_tolerance_m > 100.0)
    errors.emplace_back("goal_tolerance_m must be in [0, 100]");
  if (!std::isfinite(switch_margin_ratio) || switch_margin_ratio < 0.0 ||
      switch_margin_ratio >= 1.0)
    errors.emplace_back("switch_margin_ratio must be in [0, 1)");
  return errors;
}

std::string_view toString(GoalStatus status) {
  switch (status) {
    case GoalStatus::kAccepted:
      return "accepted";
    case GoalStatus::kMoved:
      return "moved";
    case GoalStatus::kRejectedNoCostmap:
      return "rejected_no_costmap";
    case GoalStatus::kRejectedOutsideMap:
      return "rejected_outside_map";
    case GoalStatus::kRejectedBlocked:
      return "rejected_blocked";
  }
  return "unknown";
}

std::string_view toString(UpdateStatus status) {
  switch (status) {
    case UpdateStatus::kApplied:
      return "applied";
    case UpdateStatus::kNoCostmap:
      return "no full costmap yet";
    case UpdateStatus::kOutOfBounds:
      return "box outside the costmap";
    case UpdateStatus::kBadSize:
      return "data size is not width x height";
  }
  return "unknown";
}

std::string_view toString(StepStatus status) {
  switch (status) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kNoCostmap:
      return "no_costmap";
    case StepStatus::kNoGoal:
      return "no_goal";
    case StepStatus::kInvalidStart:
      return "invalid_start";
    case StepStatus::kNoPath:
      return "no_path";
  }
  return "unknown";
}

std::string_view toString(Trigger trigger) {
  switch (trigger) {
    case Trigger::kNone:
      return "none";
    case Trigger::kNewGoal:
      return "new_goal";
    case Trigger::kUpdate:
      return "update";
    case Trigger::kPeriodic:
      return "periodic";
    case Trigger::kRetry:
      return "retry";
  }
  return "unknown";
}

std::uint8_t costFromOccupancyValue(std::int8_t value) {
  if (value == 0) return costmap::kFreeSpace;
  if (value == 99) return costmap::kInscribedInflatedObstacle;
  if (value == 100) return costmap::kLethalObstacle;
  if (value < 1 || value > 98) return costmap::kNoInformation;
  // The least cost c with 1 + 97 * (c - 1) / 251 == value.
  const int v = value - 1;
  return static_cast<std::uint8_t>(1 + (v * 251 + 96) / 97);
}

GlobalPlanner::GlobalPlanner(const GlobalPlannerParams& params) : params_(params) {
  const auto problems = params.validate();
  if (!problems.empty())
    throw std::invalid_argument("global planner parameters: " + problems.front());
}

bool GlobalPlanner::setCostmap(const costmap::Costmap& costmap) {
  if (planner_ != nullptr && costmap.geometry() == costmap_.geometry()) {
    // The same lattice: a resync, only the cells that differ go to the planner.
    const auto& in = costmap.data();
    auto& cells = costmap_.data();
    const std::uint32_t w = costmap_.width();
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (in[i] == cells[i]) continue;
      cells[i] = in[i];
      if (pending_mark_[i] == 0) {
        pending_mark_[i] = 1;
        pending_.push_back({static_cast<std::int64_t>(i % w), static_cast<std::int64_t>(i / w)});
      }
    }
    return false;
  }
  planner_.reset();  // it refers to costmap_
  costmap_ = costmap;
  planner_ = makePlanner(params_.algorithm, costmap_, params_.planner);
  pending_.clear();
  pending_mark_.assign(costmap_.data().size(), 0);
  path_cells_.clear();
  path_poses_.clear();
  have_planned_ = false;
  if (has_goal_) {
    goal_ = checkGoal(requested_goal_, goal_tolerance_m_);
    fresh_plan_needed_ = true;
  }
  return true;
}

UpdateStatus GlobalPlanner::applyUpdate(std::int64_t x0, std::int64_t y0, std::uint32_t width,
                                        std::uint32_t height, std::span<const std::uint8_t> costs) {
  if (planner_ == nullptr) return UpdateStatus::kNoCostmap;
  if (costs.size() != static_cast<std::size_t>(width) * height) return UpdateStatus::kBadSize;
  if (x0 < 0 || y0 < 0 || x0 + static_cast<std::int64_t>(width) > costmap_.width() ||
      y0 + static_cast<std::int64_t>(height) > costmap_.height())
    return UpdateStatus::kOutOfBounds;
  for (std::uint32_t j = 0; j < height; ++j) {
    for (std::uint32_t i = 0; i < width; ++i) {
      const std::int64_t x = x0 + i;
      const std::int64_t y = y0 + j;
      const std::uint8_t c = costs[static_cast<std::size_t>(j) * width + i];
      if (costmap_.cost(x, y) == c) continue;
      costmap_.setCost(x, y, c);
      const std::size_t k = costmap_.index(x, y);
      if (pending_mark_[k] == 0) {
        pending_mark_[k] = 1;
        pending_.push_back({x, y});
      }
    }
  }
  return UpdateStatus::kApplied;
}

GoalCheck GlobalPlanner::checkGoal(const geometry::Pose2& goal, double tolerance_m) const {
  GoalCheck out;
  out.goal = goal;
  if (planner_ == nullptr) {
    out.status = GoalStatus::kRejectedNoCostmap;
    out.reason = "no costmap yet";
    return out;
  }
  const auto& g = costmap_.geometry();
  const auto cell = goal.isFinite() ? costmap_.worldToCell(goal.x, goal.y) : std::nullopt;
  if (!cell) {
    out.status = GoalStatus::kRejectedOutsideMap;
    out.reason =
        "goal " + xy(goal.x, goal.y) + " is outside the costmap " + xy(g.origin_x_m, g.origin_y_m) +
        " to " +
        xy(g.origin_x_m + g.width * g.resolution_m, g.origin_y_m + g.height * g.resolution_m);
    return out;
  }
  out.cell = *cell;
  const GridGraph& graph = planner_->graph();
  const std::uint8_t cost = costmap_.cost(cell->x, cell->y);
  if (graph.enterableCost(cost)) {
    out.status = GoalStatus::kAccepted;
    return out;
  }
  // The nearest enterable cell centre within the tolerance.
  const double tol = tolerance_m;
  const auto r = static_cast<std::int64_t>(std::ceil(tol / g.resolution_m)) + 1;
  double best = kInf;
  grid::Cell best_cell{};
  for (std::int64_t y = cell->y - r; y <= cell->y + r; ++y) {
    for (std::int64_t x = cell->x - r; x <= cell->x + r; ++x) {
      if (!costmap_.inBounds(x, y) || !graph.enterableCost(costmap_.cost(x, y))) continue;
      const Eigen::Vector2d c = costmap_.cellCentre(x, y);
      const double d = std::hypot(c.x() - goal.x, c.y() - goal.y);
      // Ties (within rounding) go to the first cell in row-major order: deterministic.
      if (d <= tol + 1e-9 && d < best - 1e-9) {
        best = d;
        best_cell = {x, y};
      }
    }
  }
  if (best == kInf) {
    out.status = GoalStatus::kRejectedBlocked;
    char buf[160];
    std::snprintf(buf, sizeof buf, "goal %s is in a %s cell and no free cell is within %.2f m",
                  xy(goal.x, goal.y).c_str(), costText(cost).c_str(), tol);
    out.reason = buf;
    return out;
  }
  const Eigen::Vector2d c = costmap_.cellCentre(best_cell.x, best_cell.y);
  out.status = GoalStatus::kMoved;
  out.cell = best_cell;
  out.goal = {c.x(), c.y(), goal.yaw};
  char buf[160];
  std::snprintf(buf, sizeof buf, "goal %s is in a %s cell: moved %.2f m to %s",
                xy(goal.x, goal.y).c_str(), costText(cost).c_str(), best, xy(c.x(), c.y()).c_str());
  out.reason = buf;
  return out;
}

GoalCheck GlobalPlanner::setGoal(const geometry::Pose2& goal, double tolerance_m) {
  const double tol =
      std::isfinite(tolerance_m) && tolerance_m > 0.0 ? tolerance_m : params_.goal_tolerance_m;
  GoalCheck r = checkGoal(goal, tol);
  if (!r.accepted()) return r;  // a rejected goal leaves the current one as it is
  has_goal_ = true;
  requested_goal_ = goal;
  goal_tolerance_m_ = tol;
  goal_ = r;
  fresh_plan_needed_ = true;
  path_cells_.clear();
  path_poses_.clear();
  return r;
}

void GlobalPlanner::clearGoal() {
  has_goal_ = false;
  fresh_plan_needed_ = false;
  have_planned_ = false;
  last_failed_ = false;
  path_cells_.clear();
  path_poses_.clear();
}

void GlobalPlanner::flushPending() {
  if (pending_.empty()) return;
  planner_->updateCells(pending_);
  for (const auto& c : pending_)
    pending_mark_[costmap_.index(c.x, c.y)] = 0;
  pending_.clear();
}

double GlobalPlanner::remainingCost(const grid::Cell& robot_cell) const {
  if (path_cells_.empty() || planner_ == nullptr) return kInf;
  std::size_t nearest = 0;
  double best = kInf;
  for (std::size_t i = 0; i < path_cells_.size(); ++i) {
    const double dx = static_cast<double>(path_cells_[i].x - robot_cell.x);
    const double dy = static_cast<double>(path_cells_[i].y - robot_cell.y);
    const double d = dx * dx + dy * dy;
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  const std::span<const grid::Cell> rest(path_cells_.data() + nearest,
                                         path_cells_.size() - nearest);
  return octile(robot_cell, path_cells_[nearest]) + pathCost(planner_->graph(), rest);
}

StepResult GlobalPlanner::fail(StepResult out, StepStatus status, std::string reason) {
  out.status = status;
  out.reason = std::move(reason);
  if (out.searched) {
    last_failed_ = true;
    have_planned_ = false;
    path_cells_.clear();
    path_poses_.clear();
  }
  last_status_ = out.status;
  last_reason_ = out.reason;
  return out;
}

void GlobalPlanner::adopt(const PlanResult& r, StepResult& out) {
  path_cells_ = r.cells;
  path_poses_ = params_.smoothing ? smoothPath(planner_->graph(), path_cells_)
                                  : samplePath(costmap_, path_cells_);
  if (!path_poses_.empty()) path_poses_.back().yaw_rad = goal_.goal.yaw;  // arrive facing it
  out.new_path = true;
  out.cells = path_cells_;
  out.poses = path_poses_;
}

StepResult GlobalPlanner::update(double now_s, const geometry::Pose2& robot) {
  StepResult out;
  if (planner_ == nullptr) return fail(out, StepStatus::kNoCostmap, "no costmap yet");
  if (!has_goal_) return fail(out, StepStatus::kNoGoal, "no goal");
  const double min_interval_s = 1.0 / params_.max_rate_hz;
  const bool rate_ok =
      !have_planned_ && !last_failed_ ? true : now_s - last_search_s_ >= min_interval_s;
  if (fresh_plan_needed_)
    out.trigger = Trigger::kNewGoal;
  else if (!pending_.empty() && rate_ok)
    out.trigger = Trigger::kUpdate;
  else if (params_.full_replan_period_s > 0.0 &&
           now_s - last_full_s_ >= params_.full_replan_period_s)
    out.trigger = Trigger::kPeriodic;
  else if (last_failed_ && rate_ok)
    out.trigger = Trigger::kRetry;
  if (out.trigger == Trigger::kNone) {
    out.status = last_status_;
    out.reason = last_reason_;
    return out;
  }

  const auto start =
      robot.isFinite() ? costmap_.worldToCell(robot.x, robot.y) : std::optional<grid::Cell>{};
  if (!start) {
    fresh_plan_needed_ = false;
    out.searched = true;
    last_search_s_ = now_s;
    return fail(out, StepStatus::kInvalidStart,
                "robot " + xy(robot.x, robot.y) + " is outside the costmap");
  }

  // A goal cell that the costmap blocked since: moved again within the tolerance, or given up.
  if (!planner_->graph().enterableCost(costmap_.cost(goal_.cell.x, goal_.cell.y))) {
    const GoalCheck again = checkGoal(requested_goal_, goal_tolerance_m_);
    if (!again.accepted()) {
      fresh_plan_needed_ = false;
      out.searched = true;
      last_search_s_ = now_s;
      return fail(out, StepStatus::kNoPath, "goal blocked: " + again.reason);
    }
    goal_ = again;
    out.trigger = Trigger::kNewGoal;
  }

  PlanResult r;
  if (out.trigger == Trigger::kNewGoal || out.trigger == Trigger::kPeriodic || !have_planned_) {
    // plan() reads the whole costmap: the queued cells need not be fed one by one.
    for (const auto& c : pending_)
      pending_mark_[costmap_.index(c.x, c.y)] = 0;
    pending_.clear();
    r = planner_->plan(*start, goal_.cell);
    last_full_s_ = now_s;
  } else {
    flushPending();
    r = planner_->replan(*start);
  }
  const bool fresh = out.trigger == Trigger::kNewGoal;
  fresh_plan_needed_ = false;
  last_search_s_ = now_s;
  out.searched = true;
  out.expansions = r.expansions;
  switch (r.status) {
    case PlanStatus::kOk:
      break;
    case PlanStatus::kInvalidStart:
      return fail(out, StepStatus::kInvalidStart,
                  "robot " + xy(robot.x, robot.y) + " is in a " +
                      costText(costmap_.cost(start->x, start->y)) + " " + cellText(*start));
    case PlanStatus::kInvalidGoal:
      return fail(out, StepStatus::kNoPath, "goal " + cellText(goal_.cell) + " is blocked");
    case PlanStatus::kNoPath:
    case PlanStatus::kNoGoal:
      return fail(out, StepStatus::kNoPath,
                  "no path from " + xy(robot.x, robot.y) + " to " + xy(goal_.goal.x, goal_.goal.y));
  }
  have_planned_ = true;
  last_failed_ = false;
  out.cost = r.cost;
  out.status = StepStatus::kOk;
  last_status_ = StepStatus::kOk;
  last_reason_.clear();
  if (fresh || path_cells_.empty()) {
    adopt(r, out);
    return out;
  }
  // Hysteresis: the current path stays unless blocked or clearly dearer than the new one.
  out.current_cost = remainingCost(*start);
  if (!std::isfinite(out.current_cost) ||
      r.cost < (1.0 - params_.switch_margin_ratio) * out.current_cost) {
    adopt(r, out);
  } else {
    out.kept = true;
  }
  return out;
}

}  // namespace amr::planning
