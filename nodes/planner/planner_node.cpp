#include "planner_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "amr/geometry/conversions.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"

namespace amr::planner_node {

namespace {

using C = msg::PlannerStatusConstants;
constexpr double kRecentS = 5.0;              // a problem this recent makes its status WARN
constexpr std::size_t kMaxEarlyUpdates = 10;  // the catalogue's history of updates

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

planning::GlobalPlanner makePlanner(const planning::GlobalPlannerParams& p) {
  try {
    return planning::GlobalPlanner(p);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

std::string_view codeName(std::uint8_t code) {
  switch (code) {
    case C::IDLE:
      return "idle";
    case C::PLANNING:
      return "planning";
    case C::OK:
      return "ok";
    case C::NO_PATH:
      return "no_path";
    case C::INVALID_START:
      return "invalid_start";
    case C::REJECTED_OUTSIDE_MAP:
      return "rejected_outside_map";
    case C::REJECTED_BLOCKED:
      return "rejected_blocked";
    case C::REJECTED_INVALID:
      return "rejected_invalid";
    default:
      return "unknown";
  }
}

}  // namespace

std::vector<std::string> PlannerNode::Params::validate() const {
  std::vector<std::string> errors;
  if (global_frame.empty()) errors.emplace_back("global_frame must not be empty");
  if (robot_base_frame.empty()) errors.emplace_back("robot_base_frame must not be empty");
  if (!global_frame.empty() && global_frame == robot_base_frame)
    errors.emplace_back("global_frame and robot_base_frame must differ");
  for (const auto& e : planner.validate())
    errors.push_back(e);
  return errors;
}

void PlannerNode::declareParams(params::Registry& r, Params& p) {
  r.declare("global_frame", p.global_frame,
            {.description = "frame of the costmap, the plan and the goals (others via tf)"});
  r.declare("robot_base_frame", p.robot_base_frame,
            {.description = "the robot's frame: its origin is where plans start"});
  auto& g = p.planner;
  r.declareEnum(
      "algorithm", g.algorithm,
      {{"dstar", planning::Algorithm::kDStarLite}, {"astar", planning::Algorithm::kAStar}},
      {.description = "D* Lite (incremental replans) or A* (every plan from scratch)"});
  r.declare("cost_weight", g.planner.cost_weight,
            {.description = "edge cost = step x (1 + cost_weight x cost / 252)",
             .min = 0.0,
             .max = 1000.0});
  r.declare("allow_unknown", g.planner.allow_unknown,
            {.description = "unknown cells can be entered, as free space"});
  r.declare("max_rate_hz", g.max_rate_hz,
            {.description = "planning timer; replans after costmap changes at most this often",
             .unit = "Hz",
             .min = 0.1,
             .max = 100.0});
  r.declare("full_replan_period_s", g.full_replan_period_s,
            {.description = "a plan from scratch this often; 0: never",
             .unit = "s",
             .min = 0.0,
             .max = 3600.0});
  r.declare("goal_tolerance_m", g.goal_tolerance_m,
            {.description = "a goal in a lethal, inscribed or unknown cell moves at most this far "
                            "to the nearest free cell, else it is rejected",
             .unit = "m",
             .min = 0.0,
             .max = 10.0});
  r.declare("switch_margin_ratio", g.switch_margin_ratio,
            {.description = "hysteresis: a new path replaces the current one only if it costs "
                            "less than (1 - ratio) x the current path's remaining cost, or the "
                            "current one is blocked",
             .min = 0.0,
             .max = 0.99});
  r.declare("smoothing", g.smoothing,
            {.description = "line-of-sight shortcutting of the cell path (never through lethal or "
                            "inscribed cells); false: the cell centres"});
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
}

PlannerNode::PlannerNode(Node& node, const Params& p)
    : node_(node),
      p_(p),
      listener_(node, buffer_),
      planner_(makePlanner(p.planner)),
      frame_(p.global_frame),
      diagnostics_(node, p.diagnostics_period_s, "planner") {
  plan_pub_ = node.createPublisher(topics::kPlan);
  status_pub_ = node.createPublisher(topics::kPlannerStatus);
  costmap_sub_ = node.createSubscription(
      topics::kGlobalCostmap,
      [this](const msg::OccupancyGrid& m, const dds::SampleInfo&) { onCostmap(m); });
  // The catalogue keeps the last 10 updates (writer and reader): a late joiner gets them too.
  updates_sub_ = node.createSubscription(
      topics::kGlobalCostmapUpdates,
      [this](const msg::OccupancyGridUpdate& m, const dds::SampleInfo&) { onUpdate(m); });
  goal_pose_sub_ = node.createSubscription(
      topics::kGoalPose,
      [this](const msg::PoseStamped& m, const dds::SampleInfo&) { onGoalPose(m); });
  planner_goal_sub_ = node.createSubscription(
      topics::kPlannerGoal,
      [this](const msg::PlannerGoal& m, const dds::SampleInfo&) { onPlannerGoal(m); });
  node.createTimer(std::chrono::duration_cast<Duration>(
                       std::chrono::duration<double>(1.0 / p.planner.max_rate_hz)),
                   [this] { tick(); });
  diagnostics_.add("costmap " + node.resolveTopic(topics::kGlobalCostmap.name),
                   [this](DiagnosticStatusBuilder& s) { reportCostmap(s); });
  diagnostics_.add("goals", [this](DiagnosticStatusBuilder& s) { reportGoals(s); });
  diagnostics_.add("planning", [this](DiagnosticStatusBuilder& s) { reportPlanning(s); });
  publishStatus();  // IDLE, latched
}

void PlannerNode::onCostmap(const msg::OccupancyGrid& m) {
  ++costmaps_received_;
  const std::string why = fromMsg(m, p_.global_frame, scratch_);
  if (!why.empty()) {
    costmap_rejected_.note(node_.nowNs(), why);
    return;
  }
  ++costmaps_accepted_;
  full_stamp_ns_ = toNanoseconds(m.header.stamp);
  if (planner_.setCostmap(scratch_)) {
    ++rebuilds_;
    node_.log().info("costmap {} x {} cells at {} m: planner ({}) built", scratch_.width(),
                     scratch_.height(), scratch_.resolution(),
                     p_.planner.algorithm == planning::Algorithm::kAStar ? "A*" : "D* Lite");
  }
  // Updates that came before this costmap (the latched ones of a late joiner arrive in any
  // order with it): those stamped after it belong on top of it.
  for (const UpdateInput& u : early_) {
    if (u.stamp_ns >= full_stamp_ns_) applyUpdate(u);
  }
  early_.clear();
  tick();  // a rebuilt planner replans its goal, a resync its changed cells
}

void PlannerNode::applyUpdate(const UpdateInput& u) {
  const planning::UpdateStatus st = planner_.applyUpdate(u.x, u.y, u.width, u.height, u.costs);
  if (st != planning::UpdateStatus::kApplied) {
    update_rejected_.note(node_.nowNs(), "update " + std::to_string(u.width) + "x" +
                                             std::to_string(u.height) + " at (" +
                                             std::to_string(u.x) + ", " + std::to_string(u.y) +
                                             "): " + std::string(planning::toString(st)) +
                                             "; waiting for the next full costmap");
    return;
  }
  ++updates_applied_;
}

void PlannerNode::onUpdate(const msg::OccupancyGridUpdate& m) {
  ++updates_received_;
  fromMsg(m, update_);
  if (update_.frame_id != p_.global_frame) {
    update_rejected_.note(node_.nowNs(),
                          "frame '" + update_.frame_id + "', not '" + p_.global_frame + "'");
    return;
  }
  if (!planner_.hasCostmap()) {
    // Kept (a few) for the first full costmap, which may be on its way.
    ++updates_early_;
    if (early_.size() >= kMaxEarlyUpdates) early_.erase(early_.begin());
    early_.push_back(update_);
    return;
  }
  if (update_.stamp_ns < full_stamp_ns_) {
    ++updates_stale_;  // for an older geometry (latched, delivered after the full costmap)
    return;
  }
  applyUpdate(update_);
  tick();  // replan now if the rate limit allows, not at the next timer tick
}

void PlannerNode::onGoalPose(const msg::PoseStamped& m) {
  handleGoal("", fromMsg(m), 0.0);
}

void PlannerNode::onPlannerGoal(const msg::PlannerGoal& m) {
  const std::string id(dds::view(m.goal_id));
  const GoalInput in = fromMsg(m.target);
  if (m.cancel || in.frame_id.empty()) {
    ++goals_cleared_;
    planner_.clearGoal();
    status_ = Status{};
    status_.goal_id = id;
    setStatus(C::IDLE, "goal cleared", true);
    return;
  }
  handleGoal(id, in, m.tolerance_m);
}

void PlannerNode::rejectGoal(const std::string& goal_id, std::uint8_t code,
                             const std::string& reason) {
  goal_rejected_.note(node_.nowNs(), reason);
  node_.log().warn("goal rejected: {}", reason);
  // The sender replaced its goal: the robot must not keep driving to the previous one.
  planner_.clearGoal();
  status_ = Status{};
  status_.goal_id = goal_id;
  setStatus(code, reason, true);
}

void PlannerNode::handleGoal(const std::string& goal_id, const GoalInput& in, double tolerance_m) {
  ++goals_received_;
  if (!in.pose.isFinite()) {
    rejectGoal(goal_id, C::REJECTED_INVALID, "goal pose not finite");
    return;
  }
  if (in.frame_id.empty()) {
    rejectGoal(goal_id, C::REJECTED_INVALID, "goal has no frame_id");
    return;
  }
  geometry::Pose2 goal = in.pose;
  if (in.frame_id != p_.global_frame) {
    const auto t = buffer_.lookup(p_.global_frame, in.frame_id, tf::kLatestTime);
    if (!t.ok()) {
      rejectGoal(goal_id, C::REJECTED_INVALID,
                 "no transform from '" + in.frame_id + "' to '" + p_.global_frame +
                     "': " + t.error().message);
      return;
    }
    goal = geometry::toPose2(t.value().transform * geometry::toTransform3(in.pose));
  }
  const planning::GoalCheck check = planner_.setGoal(goal, tolerance_m);
  switch (check.status) {
    case planning::GoalStatus::kAccepted:
    case planning::GoalStatus::kMoved:
      break;
    case planning::GoalStatus::kRejectedNoCostmap:
      rejectGoal(goal_id, C::REJECTED_INVALID, check.reason);
      return;
    case planning::GoalStatus::kRejectedOutsideMap:
      rejectGoal(goal_id, C::REJECTED_OUTSIDE_MAP, check.reason);
      return;
    case planning::GoalStatus::kRejectedBlocked:
      rejectGoal(goal_id, C::REJECTED_BLOCKED, check.reason);
      return;
  }
  ++goals_accepted_;
  status_ = Status{};
  status_.goal_id = goal_id;
  status_.goal = check.goal;
  status_.goal_moved = check.status == planning::GoalStatus::kMoved;
  if (status_.goal_moved) ++goals_moved_;
  node_.log().info("goal '{}' at ({:.2f}, {:.2f}){}", goal_id, check.goal.x, check.goal.y,
                   status_.goal_moved ? ": " + check.reason : std::string());
  setStatus(C::PLANNING, check.reason, true);
  tick();  // plan now, not at the next timer tick
}

void PlannerNode::tick() {
  if (!planner_.hasGoal()) return;
  const auto base = buffer_.lookup(p_.global_frame, p_.robot_base_frame, tf::kLatestTime);
  if (!base.ok()) {
    pose_failed_.note(node_.nowNs(), base.error().message);
    setStatus(C::INVALID_START, "robot pose unknown: " + base.error().message, false);
    return;
  }
  const geometry::Pose2 robot = geometry::toPose2(base.value().transform);
  const auto t0 = std::chrono::steady_clock::now();
  const planning::StepResult r = planner_.update(steadySeconds(), robot);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (r.searched) {
    ++searches_;
    ++status_.replans;
    last_plan_ms_ = ms;
    max_plan_ms_ = std::max(max_plan_ms_, ms);
    last_expansions_ = r.expansions;
    last_trigger_ = r.trigger;
    status_.plan_time_ms = ms;
    status_.expansions = r.expansions;
    if (r.kept) ++kept_;
  }
  status_.goal = planner_.goal().goal;
  if (r.new_path) {
    publishPath(r.poses);
    status_.cost = r.cost;
    status_.length_m = planning::pathLength(r.poses);
  }
  std::uint8_t code = C::OK;
  switch (r.status) {
    case planning::StepStatus::kOk:
      break;
    case planning::StepStatus::kNoGoal:
      code = C::IDLE;
      break;
    case planning::StepStatus::kInvalidStart:
      code = C::INVALID_START;
      break;
    case planning::StepStatus::kNoCostmap:
    case planning::StepStatus::kNoPath:
      code = C::NO_PATH;
      break;
  }
  if (code != C::OK) {
    status_.cost = 0.0;
    status_.length_m = 0.0;
  }
  setStatus(code, r.reason, r.new_path);
}

void PlannerNode::setStatus(std::uint8_t code, const std::string& reason, bool force) {
  const bool changed = code != status_.code || reason != status_.reason;
  status_.code = code;
  status_.reason = reason;
  if (changed && (code == C::NO_PATH || code == C::INVALID_START))
    node_.log().warn("{}: {}", codeName(code), reason);  // once per change, not per retry
  if (changed || force) {
    publishStatus();
    diagnostics_.forceUpdate();
  }
}

void PlannerNode::publishStatus() {
  status_msg_ = msg::PlannerStatus{};
  status_msg_.header.stamp = toTimeMsg(node_.nowNs());
  dds::borrow(status_msg_.header.frame_id, frame_);
  dds::borrow(status_msg_.goal_id, status_.goal_id);
  status_msg_.status = status_.code;
  dds::borrow(status_msg_.reason, status_.reason);
  status_msg_.goal.header = status_msg_.header;
  toMsg(status_.goal, status_msg_.goal.pose);
  status_msg_.goal_moved = status_.goal_moved;
  status_msg_.cost = status_.cost;
  status_msg_.length_m = status_.length_m;
  status_msg_.plan_time_ms = status_.plan_time_ms;
  status_msg_.expansions = status_.expansions;
  status_msg_.replans = status_.replans;
  status_pub_->publish(status_msg_);
}

void PlannerNode::publishPath(const std::vector<planning::PathPose>& poses) {
  toMsg(poses, node_.nowNs(), frame_, path_poses_, path_msg_);
  plan_pub_->publish(path_msg_);
  ++paths_published_;
}

void PlannerNode::reportCostmap(DiagnosticStatusBuilder& s) {
  const std::int64_t now = node_.nowNs();
  s.add("received", costmaps_received_);
  s.add("accepted", costmaps_accepted_);
  s.add("rejected", costmap_rejected_.count);
  s.add("planner_rebuilds", rebuilds_);
  s.add("updates_received", updates_received_);
  s.add("updates_applied", updates_applied_);
  s.add("updates_rejected", update_rejected_.count);
  s.add("updates_before_costmap", updates_early_);
  s.add("updates_stale", updates_stale_);
  s.add("pending_cells", static_cast<std::uint64_t>(planner_.pendingCells()));
  if (!costmap_rejected_.detail.empty()) s.add("last_rejection", costmap_rejected_.detail);
  if (!update_rejected_.detail.empty()) s.add("last_update_rejection", update_rejected_.detail);
  if (planner_.hasCostmap()) {
    const auto& g = planner_.costmap().geometry();
    s.add("size", std::to_string(g.width) + "x" + std::to_string(g.height));
    s.add("resolution_m", g.resolution_m);
  }
  if (!planner_.hasCostmap()) {
    s.summary(costmap_rejected_.count > 0 ? DiagnosticLevel::Error : DiagnosticLevel::Stale,
              costmap_rejected_.count > 0
                  ? "no usable costmap: " + costmap_rejected_.detail
                  : "waiting for " + node_.resolveTopic(topics::kGlobalCostmap.name));
    return;
  }
  s.summary(DiagnosticLevel::Ok, "ok");
  if (costmap_rejected_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "costmap rejected: " + costmap_rejected_.detail);
  if (update_rejected_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "update rejected: " + update_rejected_.detail);
}

void PlannerNode::reportGoals(DiagnosticStatusBuilder& s) {
  s.add("received", goals_received_);
  s.add("accepted", goals_accepted_);
  s.add("moved", goals_moved_);
  s.add("rejected", goal_rejected_.count);
  s.add("cleared", goals_cleared_);
  if (!goal_rejected_.detail.empty()) s.add("last_rejection", goal_rejected_.detail);
  s.add("active", planner_.hasGoal());
  if (goal_rejected_.recent(node_.nowNs(), kRecentS))
    s.summary(DiagnosticLevel::Warn, "goal rejected: " + goal_rejected_.detail);
  else
    s.summary(DiagnosticLevel::Ok, planner_.hasGoal() ? "goal active" : "no goal");
}

void PlannerNode::reportPlanning(DiagnosticStatusBuilder& s) {
  s.add("status", std::string(codeName(status_.code)));
  s.add("algorithm",
        p_.planner.algorithm == planning::Algorithm::kAStar ? "astar" : std::string("dstar"));
  s.add("plan_time_ms", last_plan_ms_);
  s.add("max_plan_time_ms", max_plan_ms_);
  s.add("expansions", last_expansions_);
  s.add("last_trigger", std::string(planning::toString(last_trigger_)));
  s.add("searches", searches_);
  s.add("paths_published", paths_published_);
  s.add("kept_by_hysteresis", kept_);
  s.add("cost", status_.cost);
  s.add("length_m", status_.length_m);
  s.add("robot_pose_failures", pose_failed_.count);
  if (!pose_failed_.detail.empty()) s.add("last_pose_error", pose_failed_.detail);
  switch (status_.code) {
    case C::NO_PATH:
    case C::INVALID_START:
      s.summary(DiagnosticLevel::Warn, std::string(codeName(status_.code)) + ": " + status_.reason);
      break;
    default:
      s.summary(DiagnosticLevel::Ok, std::string(codeName(status_.code)));
  }
}

}  // namespace amr::planner_node
