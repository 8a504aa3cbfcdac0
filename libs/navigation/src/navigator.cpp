#include "amr/navigation/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace amr::navigation {

namespace {

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

// "600" for whole seconds, "2.5" otherwise: the reasons read as a person would write them.
std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

bool plannerRejected(PlannerState s) {
  return s == PlannerState::kRejectedOutsideMap || s == PlannerState::kRejectedBlocked ||
         s == PlannerState::kRejectedInvalid;
}

bool plannerTookGoal(PlannerState s) {
  return s == PlannerState::kPlanning || s == PlannerState::kOk || s == PlannerState::kNoPath ||
         s == PlannerState::kInvalidStart;
}

std::string withReason(std::string text, const std::string& reason) {
  if (!reason.empty()) text += ": " + reason;
  return text;
}

}  // namespace

std::string_view toString(GoalState state) {
  switch (state) {
    case GoalState::kIdle:
      return "IDLE";
    case GoalState::kAccepted:
      return "ACCEPTED";
    case GoalState::kPlanning:
      return "PLANNING";
    case GoalState::kFollowing:
      return "FOLLOWING";
    case GoalState::kRecovering:
      return "RECOVERING";
    case GoalState::kSucceeded:
      return "SUCCEEDED";
    case GoalState::kFailed:
      return "FAILED";
    case GoalState::kCanceled:
      return "CANCELED";
    case GoalState::kRejected:
      return "REJECTED";
  }
  return "UNKNOWN";
}

bool isTerminal(GoalState state) {
  return state == GoalState::kSucceeded || state == GoalState::kFailed ||
         state == GoalState::kCanceled || state == GoalState::kRejected;
}

std::string_view toString(PlannerState state) {
  switch (state) {
    case PlannerState::kIdle:
      return "idle";
    case PlannerState::kPlanning:
      return "planning";
    case PlannerState::kOk:
      return "ok";
    case PlannerState::kNoPath:
      return "no path";
    case PlannerState::kInvalidStart:
      return "invalid start";
    case PlannerState::kRejectedOutsideMap:
      return "goal outside the map";
    case PlannerState::kRejectedBlocked:
      return "goal blocked";
    case PlannerState::kRejectedInvalid:
      return "goal invalid";
  }
  return "unknown";
}

std::vector<std::string> NavigatorParams::validate() const {
  std::vector<std::string> p;
  if (global_frame.empty()) p.emplace_back("global_frame must not be empty");
  if (!positive(default_xy_tolerance_m)) p.emplace_back("default_xy_tolerance_m must be > 0");
  if (!positive(default_yaw_tolerance_rad)) p.emplace_back("default_yaw_tolerance_rad must be > 0");
  if (!positive(default_timeout_s)) p.emplace_back("default_timeout_s must be > 0");
  if (!positive(planner_answer_timeout_s)) p.emplace_back("planner_answer_timeout_s must be > 0");
  if (!positive(planning_timeout_s)) p.emplace_back("planning_timeout_s must be > 0");
  if (!positive(progress_timeout_s)) p.emplace_back("progress_timeout_s must be > 0");
  if (!positive(min_progress_m)) p.emplace_back("min_progress_m must be > 0");
  if (!(max_yield_s >= 0.0)) p.emplace_back("max_yield_s must be >= 0");
  if (max_recoveries < 0) p.emplace_back("max_recoveries must be >= 0");
  for (std::size_t i = 0; i < recoveries.size(); ++i) {
    if (std::find(recoveries.begin(), recoveries.begin() + static_cast<std::ptrdiff_t>(i),
                  recoveries[i]) != recoveries.begin() + static_cast<std::ptrdiff_t>(i))
      p.push_back("recoveries lists " + std::string(toString(recoveries[i])) + " twice");
  }
  if (history_size == 0) p.emplace_back("history_size must be >= 1");
  for (const auto& s : rotate.validate())
    p.push_back(s);
  for (const auto& s : back_off.validate())
    p.push_back(s);
  for (const auto& s : wait.validate())
    p.push_back(s);
  return p;
}

Navigator::Navigator(NavigatorParams params) : params_(std::move(params)) {
  const auto problems = params_.validate();
  if (!problems.empty()) {
    std::string text = "navigator parameters: ";
    for (std::size_t i = 0; i < problems.size(); ++i)
      text += (i == 0 ? "" : "; ") + problems[i];
    throw std::invalid_argument(text);
  }
}

void Navigator::submitGoal(const Goal& goal) {
  events_.push_back(detail::Event{.is_cancel = false, .goal = goal, .cancel = {}});
}

void Navigator::cancel(const CancelRequest& request) {
  events_.push_back(detail::Event{.is_cancel = true, .goal = {}, .cancel = request});
}

void Navigator::setPlannerStatus(const PlannerFeedback& feedback) {
  if (active_ && feedback.request_id == active_->request_id) active_->planner = feedback;
}

void Navigator::setControllerProgress(const ControllerProgress& progress) {
  if (active_ && active_->state == GoalState::kFollowing) controller_ = progress;
}

void Navigator::setOdomPose(const geometry::Pose2& odom_pose, double speed_mps) {
  odom_pose_ = odom_pose;
  speed_mps_ = std::isfinite(speed_mps) ? speed_mps : 0.0;
}

void Navigator::setObstacles(std::span<const Eigen::Vector2d> points_body) {
  points_.assign(points_body.begin(), points_body.end());
}

void Navigator::setMovingObstacles(std::span<const MovingObstacle> obstacles_body) {
  obstacles_.assign(obstacles_body.begin(), obstacles_body.end());
}

NavigatorOutput Navigator::update(double now_s) {
  NavigatorOutput out;
  std::vector<detail::Event> events;
  events.swap(events_);
  for (const detail::Event& e : events) {
    if (e.is_cancel) {
      handleCancel(e.cancel, now_s, out);
    } else {
      handleGoal(e.goal, now_s, out);
    }
  }
  if (active_) step(now_s, out);
  out.controller_enabled = active_ && active_->state == GoalState::kFollowing;
  if (active_) {
    const Goal& g = active_->goal;
    out.xy_tolerance_m = g.xy_tolerance_m > 0.0 ? g.xy_tolerance_m : params_.default_xy_tolerance_m;
    out.yaw_tolerance_rad =
        g.yaw_tolerance_rad != 0.0 ? g.yaw_tolerance_rad : params_.default_yaw_tolerance_rad;
    if (active_->accepted) status_ = makeStatus(now_s);
  }
  out.status = status_;
  return out;
}

void Navigator::handleGoal(const Goal& goal, double now_s, NavigatorOutput& out) {
  // Idempotent by goal_id: a repeat is answered, never restarted.
  if (active_ && active_->goal.goal_id == goal.goal_id) {
    if (active_->accepted) out.publish.push_back(makeStatus(now_s));
    return;  // still waiting for the planner: the answer comes with its verdict
  }
  if (const Status* done = findFinished(goal.goal_id)) {
    out.publish.push_back(*done);
    return;
  }
  std::string problem;
  if (goal.goal_id.empty()) {
    problem = "goal has no goal_id";
  } else if (goal.frame_id != params_.global_frame) {
    problem = "goal frame '" + goal.frame_id + "' is not the navigator's frame '" +
              params_.global_frame + "'";
  } else if (!goal.target.isFinite()) {
    problem = "goal pose is not finite";
  } else if (!std::isfinite(goal.xy_tolerance_m) || goal.xy_tolerance_m < 0.0) {
    problem = "xy_tolerance_m must be >= 0";
  } else if (!std::isfinite(goal.yaw_tolerance_rad)) {
    problem = "yaw_tolerance_rad is not finite";
  } else if (!std::isfinite(goal.timeout_s) || goal.timeout_s < 0.0) {
    problem = "timeout_s must be >= 0";
  }
  if (!problem.empty()) {
    Status s;
    s.goal_id = goal.goal_id;
    s.client_id = goal.client_id;
    s.state = GoalState::kRejected;
    s.frame_id = goal.frame_id;
    s.target = goal.target;
    s.reason = problem;
    out.publish.push_back(s);
    remember(s);
    if (!active_) status_ = s;
    out.notices.push_back("goal '" + goal.goal_id + "' rejected: " + problem);
    return;
  }
  if (active_) finishGoal(GoalState::kCanceled, "preempted by " + goal.goal_id, now_s, out);
  active_.emplace();
  active_->goal = goal;
  active_->received_s = now_s;
  active_->timeout_s = goal.timeout_s > 0.0 ? goal.timeout_s : params_.default_timeout_s;
  sendPlan(now_s, out);
}

void Navigator::handleCancel(const CancelRequest& request, double now_s, NavigatorOutput& out) {
  const std::string who = request.client_id.empty() ? "a client" : request.client_id;
  if (active_ && (request.goal_id.empty() || request.goal_id == active_->goal.goal_id)) {
    finishGoal(GoalState::kCanceled, "canceled by " + who, now_s, out);
    return;
  }
  ++ignored_cancels_;
  if (!active_) {
    out.notices.push_back("cancel of '" + request.goal_id + "' from " + who +
                          " ignored: no active goal");
  } else {
    out.notices.push_back("cancel of '" + request.goal_id + "' from " + who +
                          " ignored: the active goal is '" + active_->goal.goal_id + "'");
  }
}

void Navigator::sendPlan(double now_s, NavigatorOutput& out) {
  detail::Active& a = *active_;
  ++a.attempt;
  a.request_id = a.goal.goal_id + "#" + std::to_string(a.attempt);
  a.request_s = now_s;
  a.planning_since_s = now_s;
  a.planner.reset();
  out.plan = PlanCommand::kSend;
  out.plan_request = PlanRequest{a.request_id, a.goal.frame_id, a.goal.target};
}

void Navigator::step(double now_s, NavigatorOutput& out) {
  detail::Active& a = *active_;
  if (!a.accepted) {
    if (a.planner && plannerRejected(a.planner->state)) {
      finishGoal(GoalState::kRejected, withReason("planner", a.planner->reason), now_s, out);
      return;
    }
    if (!a.planner || !plannerTookGoal(a.planner->state)) {
      if (now_s - a.request_s >= params_.planner_answer_timeout_s) {
        finishGoal(
            GoalState::kRejected,
            "no answer from the planner within " + seconds(params_.planner_answer_timeout_s) + " s",
            now_s, out);
      }
      return;
    }
    a.accepted = true;
    a.accepted_s = now_s;
    setState(GoalState::kAccepted, now_s, out);
    setState(GoalState::kPlanning, now_s, out);
    a.planning_since_s = now_s;
  }
  if (now_s - a.accepted_s >= a.timeout_s) {
    finishGoal(GoalState::kFailed, "timed out after " + seconds(a.timeout_s) + " s", now_s, out);
    return;
  }
  const std::optional<PlannerFeedback>& fb = a.planner;
  if (fb && plannerRejected(fb->state) &&
      (a.state == GoalState::kPlanning || a.state == GoalState::kFollowing)) {
    finishGoal(GoalState::kFailed, withReason("the planner rejected the goal", fb->reason), now_s,
               out);
    return;
  }
  switch (a.state) {
    case GoalState::kPlanning:
      if (fb && fb->state == PlannerState::kOk) {
        startFollowing(now_s, out);
      } else if (now_s - a.planning_since_s >= params_.planning_timeout_s) {
        startRecovery(withReason("no path within " + seconds(params_.planning_timeout_s) + " s",
                                 fb ? fb->reason : std::string()),
                      now_s, out);
      }
      return;
    case GoalState::kFollowing: {
      if (controller_ && controller_->goal_reached) {
        finishGoal(GoalState::kSucceeded, {}, now_s, out);
        return;
      }
      if (controller_ && controller_->stuck) {
        startRecovery("the controller is stuck", now_s, out);
        return;
      }
      if (fb && fb->state != PlannerState::kOk) {
        // The planner lost the path (blocked by a new obstacle): it keeps retrying; give it
        // planning_timeout_s, as in PLANNING.
        if (now_s - a.planning_since_s >= params_.planning_timeout_s) {
          startRecovery(
              withReason("no path for " + seconds(params_.planning_timeout_s) + " s", fb->reason),
              now_s, out);
          return;
        }
      } else {
        a.planning_since_s = now_s;
      }
      const bool yielding = controller_ && controller_->yielding;
      if (!yielding) {
        a.yield_since_s = -1.0;
      } else if (a.yield_since_s < 0.0) {
        a.yield_since_s = now_s;
      }
      const double moved_m = (odom_pose_.translation() - a.anchor_pose.translation()).norm();
      if (moved_m >= params_.min_progress_m ||
          (yielding && now_s - a.yield_since_s < params_.max_yield_s)) {
        a.anchor_pose = odom_pose_;
        a.anchor_s = now_s;
      } else if (now_s - a.anchor_s >= params_.progress_timeout_s) {
        startRecovery("no progress of " + seconds(params_.min_progress_m) + " m in " +
                          seconds(params_.progress_timeout_s) + " s",
                      now_s, out);
      }
      return;
    }
    case GoalState::kRecovering: {
      const RecoveryStep r = a.behavior->step(recoveryInput(now_s));
      out.recovery = a.behavior->kind();
      out.recovery_twist = r.twist;
      out.clear_local_costmap = out.clear_local_costmap || r.clear_local_costmap;
      if (r.status == RecoveryStatus::kRunning) return;
      out.recovery_twist = geometry::Twist2{};
      out.notices.push_back("recovery " + std::string(a.behavior->name()) + " " +
                            std::string(toString(r.status)) + ": " + r.reason);
      a.behavior.reset();
      setState(GoalState::kPlanning, now_s, out);
      sendPlan(now_s, out);
      return;
    }
    default:
      return;
  }
}

void Navigator::startFollowing(double now_s, NavigatorOutput& out) {
  detail::Active& a = *active_;
  setState(GoalState::kFollowing, now_s, out);
  controller_.reset();  // only progress on this path counts
  a.anchor_pose = odom_pose_;
  a.anchor_s = now_s;
  a.yield_since_s = -1.0;
  a.planning_since_s = now_s;
}

void Navigator::startRecovery(const std::string& why, double now_s, NavigatorOutput& out) {
  detail::Active& a = *active_;
  const std::size_t bound =
      std::min(static_cast<std::size_t>(params_.max_recoveries), params_.recoveries.size());
  if (a.recoveries >= bound) {
    const std::string after = bound == 0 ? "recoveries are disabled"
                                         : "after " + std::to_string(a.recoveries) +
                                               (a.recoveries == 1 ? " recovery" : " recoveries");
    finishGoal(GoalState::kFailed, why + " (" + after + ")", now_s, out);
    return;
  }
  const RecoveryKind kind = params_.recoveries[a.recoveries];
  ++a.recoveries;
  a.recovery_reason = why;
  a.behavior = makeBehavior(kind);
  controller_.reset();
  out.notices.push_back("recovery " + std::to_string(a.recoveries) + " of " +
                        std::to_string(bound) + ": " + std::string(toString(kind)) + " (" + why +
                        ")");
  setState(GoalState::kRecovering, now_s, out);
  a.behavior->start(recoveryInput(now_s));
  step(now_s, out);  // the first step in this update (the costmap clear goes out at once)
}

void Navigator::setState(GoalState state, double now_s, NavigatorOutput& out, std::string reason) {
  detail::Active& a = *active_;
  if (a.state == state) return;
  a.state = state;
  Status s = makeStatus(now_s);
  s.reason = std::move(reason);
  status_ = s;
  out.publish.push_back(std::move(s));
}

void Navigator::finishGoal(GoalState state, std::string reason, double now_s,
                           NavigatorOutput& out) {
  Status s = makeStatus(now_s);
  s.state = state;
  s.reason = std::move(reason);
  if (state == GoalState::kSucceeded) s.distance_remaining_m = 0.0;
  out.notices.push_back("goal '" + s.goal_id + "' " + std::string(toString(state)) +
                        (s.reason.empty() ? "" : ": " + s.reason));
  out.publish.push_back(s);
  remember(s);
  status_ = std::move(s);
  active_.reset();
  controller_.reset();
  out.plan = PlanCommand::kClear;
  out.plan_request = PlanRequest{};
  out.recovery.reset();
  out.recovery_twist = geometry::Twist2{};
}

Status Navigator::makeStatus(double now_s) const {
  const detail::Active& a = *active_;
  Status s;
  s.goal_id = a.goal.goal_id;
  s.client_id = a.goal.client_id;
  s.state = a.state;
  s.frame_id = a.goal.frame_id;
  s.target = a.goal.target;
  s.elapsed_s = a.accepted ? now_s - a.accepted_s : 0.0;
  s.speed_mps = speed_mps_;
  s.recoveries = a.recoveries;
  if (controller_ && controller_->distance_remaining_m >= 0.0) {
    s.distance_remaining_m = controller_->distance_remaining_m;
  } else if (a.planner && a.planner->state == PlannerState::kOk) {
    s.distance_remaining_m = a.planner->path_length_m;
  }
  return s;
}

void Navigator::remember(const Status& status) {
  finished_.push_back(status);
  while (finished_.size() > params_.history_size)
    finished_.pop_front();
}

const Status* Navigator::findFinished(const std::string& goal_id) const {
  for (auto it = finished_.rbegin(); it != finished_.rend(); ++it) {
    if (it->goal_id == goal_id) return &*it;
  }
  return nullptr;
}

std::unique_ptr<RecoveryBehavior> Navigator::makeBehavior(RecoveryKind kind) const {
  switch (kind) {
    case RecoveryKind::kClearCostmap:
      return std::make_unique<ClearCostmapRecovery>();
    case RecoveryKind::kRotate:
      return std::make_unique<RotateRecovery>(params_.rotate);
    case RecoveryKind::kBackOff:
      return std::make_unique<BackOffRecovery>(params_.back_off);
    case RecoveryKind::kWait:
      return std::make_unique<WaitRecovery>(params_.wait);
  }
  return std::make_unique<ClearCostmapRecovery>();
}

RecoveryInput Navigator::recoveryInput(double now_s) const {
  return RecoveryInput{.now_s = now_s,
                       .odom_pose = odom_pose_,
                       .points_body = points_,
                       .obstacles_body = obstacles_};
}

}  // namespace amr::navigation
