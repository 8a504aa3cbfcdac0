#include "navigator_node.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <stdexcept>
#include <string>
#include <utility>

#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"

namespace amr::navigator_node {

namespace {

using navigation::GoalState;
constexpr double kRecentS = 5.0;         // a problem this recent makes its status WARN
constexpr std::size_t kCountedIds = 64;  // goal ids remembered so repeats are counted once

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

Duration period(double rate_hz) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(1.0 / rate_hz));
}

std::optional<navigation::RecoveryKind> recoveryKind(const std::string& name) {
  for (const auto k : {navigation::RecoveryKind::kClearCostmap, navigation::RecoveryKind::kRotate,
                       navigation::RecoveryKind::kBackOff, navigation::RecoveryKind::kWait}) {
    if (navigation::toString(k) == name) return k;
  }
  return std::nullopt;
}

// True the first time `id` is seen among the last `cap` ids kept in `seen` (a client repeats a
// goal until it is answered, and repeats are answered again: counters count goals, not samples).
bool firstTime(std::deque<std::string>& seen, const std::string& id, std::size_t cap) {
  if (std::find(seen.begin(), seen.end(), id) != seen.end()) return false;
  seen.push_back(id);
  while (seen.size() > cap)
    seen.pop_front();
  return true;
}

navigation::Navigator makeNavigator(const navigation::NavigatorParams& p) {
  try {
    return navigation::Navigator(p);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

// A double parameter with unit and range, to keep the declarations short.
template <class G>
void num(G& g, std::string_view name, double& field, const char* description, const char* unit,
         double lo, double hi) {
  g.declare(name, field, {.description = description, .unit = unit, .min = lo, .max = hi});
}

}  // namespace

std::vector<std::string> NavigatorNode::Params::validate() const {
  std::vector<std::string> errors;
  if (odom_frame.empty()) errors.emplace_back("odom_frame must not be empty");
  if (robot_base_frame.empty()) errors.emplace_back("robot_base_frame must not be empty");
  if (!odom_frame.empty() && odom_frame == robot_base_frame)
    errors.emplace_back("odom_frame and robot_base_frame must differ");
  if (!(rate_hz > 0.0)) errors.emplace_back("rate_hz must be > 0");
  if (!(status_rate_hz > 0.0)) errors.emplace_back("status_rate_hz must be > 0");
  if (history_size < 1) errors.emplace_back("history_size must be >= 1");
  for (std::size_t i = 0; i < recoveries.size(); ++i) {
    if (!recoveryKind(recoveries[i]))
      errors.push_back("recoveries: unknown behaviour '" + recoveries[i] +
                       "' (clear_costmap, rotate, back_off, wait)");
    for (std::size_t j = 0; j < i; ++j) {
      if (recoveries[j] == recoveries[i])
        errors.push_back("recoveries: '" + recoveries[i] + "' listed twice");
    }
  }
  if (errors.empty()) {
    for (const auto& e : resolved().validate())
      errors.push_back(e);
  }
  return errors;
}

navigation::NavigatorParams NavigatorNode::Params::resolved() const {
  navigation::NavigatorParams n = navigator;
  n.recoveries.clear();
  for (const auto& name : recoveries) {
    if (const auto k = recoveryKind(name)) n.recoveries.push_back(*k);
  }
  n.history_size = static_cast<std::size_t>(history_size > 0 ? history_size : 1);
  return n;
}

void NavigatorNode::declareParams(params::Registry& r, Params& p) {
  auto& n = p.navigator;
  r.declare("global_frame", n.global_frame,
            {.description = "the goals' frame (the planner's); goals in another frame are "
                            "rejected"});
  num(r, "default_xy_tolerance_m", n.default_xy_tolerance_m, "for goals that give 0", "m", 0.001,
      10.0);
  num(r, "default_yaw_tolerance_rad", n.default_yaw_tolerance_rad,
      "for goals that give 0 (< 0 in a goal: any heading)", "rad", 0.001, 3.2);
  num(r, "default_timeout_s", n.default_timeout_s, "for goals that give 0: FAILED after this", "s",
      1.0, 86400.0);
  num(r, "planner_answer_timeout_s", n.planner_answer_timeout_s,
      "a new goal the planner does not answer within this is rejected", "s", 0.1, 60.0);
  num(r, "planning_timeout_s", n.planning_timeout_s, "no path this long: a recovery", "s", 0.1,
      600.0);
  num(r, "progress_timeout_s", n.progress_timeout_s,
      "moved less than min_progress_m in this long: a recovery", "s", 0.1, 600.0);
  num(r, "min_progress_m", n.min_progress_m, "the progress watchdog's distance (odom)", "m", 0.0,
      10.0);
  num(r, "max_yield_s", n.max_yield_s,
      "the controller yielding to a moving obstacle pauses the progress watchdog this long at most",
      "s", 0.0, 600.0);
  r.declare("max_recoveries", n.max_recoveries,
            {.description = "recoveries per goal (each behaviour at most once); 0: none",
             .min = 0,
             .max = 16});
  r.declare("recoveries", p.recoveries,
            {.description = "the behaviours in the order they run: clear_costmap, rotate, "
                            "back_off, wait"});
  r.declare("history_size", p.history_size,
            {.description = "finished goals remembered to answer repeats", .min = 1, .max = 10000});
  auto ro = r.group("rotate");
  num(ro, "angle_rad", n.rotate.angle_rad, "turn this far, counter-clockwise", "rad", 0.01, 6.3);
  num(ro, "speed_radps", n.rotate.speed_radps, "at most", "rad/s", 0.01, 3.0);
  num(ro, "min_speed_radps", n.rotate.min_speed_radps, "the slow-down near the end, at least",
      "rad/s", 0.0, 3.0);
  num(ro, "tolerance_rad", n.rotate.tolerance_rad, "done within this of the angle", "rad", 0.001,
      1.0);
  num(ro, "max_duration_s", n.rotate.max_duration_s, "failed when not turned by then", "s", 0.1,
      600.0);
  auto bo = r.group("back_off");
  auto& b = n.back_off;
  num(bo, "distance_m", b.distance_m, "drive straight back this far", "m", 0.01, 5.0);
  num(bo, "speed_mps", b.speed_mps, "at most", "m/s", 0.01, 1.0);
  num(bo, "min_speed_mps", b.min_speed_mps, "the slow-down near the end, at least", "m/s", 0.0,
      1.0);
  num(bo, "tolerance_m", b.tolerance_m, "done within this of the distance", "m", 0.0001, 0.5);
  num(bo, "rear_extent_m", b.rear_extent_m, "base_footprint to the footprint's rear edge", "m", 0.0,
      5.0);
  num(bo, "half_width_m", b.half_width_m, "half the footprint's width", "m", 0.0, 5.0);
  num(bo, "clearance_m", b.clearance_m, "keep at least this between the rear edge and a point", "m",
      0.0, 2.0);
  num(bo, "max_duration_s", b.max_duration_s, "failed when not backed off by then", "s", 0.1,
      600.0);
  auto wa = r.group("wait");
  num(wa, "radius_m", n.wait.radius_m, "a moving obstacle this close keeps the robot waiting", "m",
      0.0, 20.0);
  num(wa, "min_speed_mps", n.wait.min_speed_mps, "a track slower than this does not count", "m/s",
      0.0, 5.0);
  num(wa, "max_wait_s", n.wait.max_wait_s, "give up waiting after this (failed)", "s", 0.1, 600.0);
  r.declare("odom_frame", p.odom_frame,
            {.description = "frame of /odometry/filtered and /tracked_obstacles"});
  r.declare("robot_base_frame", p.robot_base_frame,
            {.description = "the robot's frame: obstacle points for the back-off"});
  num(r, "rate_hz", p.rate_hz, "the navigator's cycle (and the recovery twist on /cmd_vel)", "Hz",
      1.0, 100.0);
  num(r, "status_rate_hz", p.status_rate_hz,
      "navigate/status while a goal runs (and on every change)", "Hz", 0.1, 50.0);
  tf_ros::declareCloudFilterParams(r, p.filter_queue_size, p.filter_timeout_s);
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
}

NavigatorNode::NavigatorNode(Node& node, const Params& p)
    : node_(node),
      p_(p),
      listener_(node, buffer_),
      navigator_(makeNavigator(p.resolved())),
      clear_requester_(node.name()),
      diagnostics_(node, p.diagnostics_period_s, "navigator") {
  status_pub_ = node.createPublisher(topics::kNavigationStatus);
  planner_goal_pub_ = node.createPublisher(topics::kPlannerGoal);
  enable_pub_ = node.createPublisher(topics::kControllerEnable);
  plan_pub_ = node.createPublisher(topics::kPlan);
  cmd_pub_ = node.createPublisher(topics::kCmdVel);
  clear_pub_ = node.createPublisher(topics::kLocalCostmapClear);
  goal_sub_ = node.createSubscription(
      topics::kNavigationGoal,
      [this](const msg::NavigationGoal& m, const dds::SampleInfo&) { onGoal(m); });
  cancel_sub_ = node.createSubscription(
      topics::kNavigationCancel,
      [this](const msg::NavigationCancel& m, const dds::SampleInfo&) { onCancel(m); });
  planner_sub_ = node.createSubscription(
      topics::kPlannerStatus,
      [this](const msg::PlannerStatus& m, const dds::SampleInfo&) { onPlannerStatus(m); });
  controller_sub_ = node.createSubscription(
      topics::kControllerStatus,
      [this](const msg::ControllerStatus& m, const dds::SampleInfo&) { onControllerStatus(m); });
  odom_sub_ = node.createSubscription(
      topics::kOdometryFiltered,
      [this](const msg::Odometry& m, const dds::SampleInfo&) { onOdometry(m); });
  tracks_sub_ = node.createSubscription(
      topics::kTrackedObstacles,
      [this](const msg::TrackedObstacleArray& m, const dds::SampleInfo&) { onTracks(m); });
  clouds_ = std::make_unique<tf_ros::CloudIntake>(
      node, listener_,
      tf_ros::CloudIntakeParams{.topic = std::string(topics::kScanPoints.name),
                                .target_frame = p.robot_base_frame,
                                .robot_base_frame = p.robot_base_frame,
                                .queue_size = static_cast<std::size_t>(p.filter_queue_size),
                                .timeout_s = p.filter_timeout_s,
                                .recent_s = kRecentS},
      [this](const tf_ros::CloudInFrame& in) { onCloud(in); });
  node.createTimer(period(p.rate_hz), [this] { cycle(); });
  node.createTimer(period(p.status_rate_hz), [this] { steadyStatus(); });
  diagnostics_.add("goals", [this](DiagnosticStatusBuilder& s) { reportGoals(s); });
  diagnostics_.add("inputs", [this](DiagnosticStatusBuilder& s) { reportInputs(s); });
  setEnable(EnableState{});  // latched: a controller that joins sees the navigator's "off"
  node.onTimeJump([this](const TimeJump& j) { onTimeJump(j); });
}

void NavigatorNode::onTimeJump(const TimeJump& j) {
  ++time_jumps_;
  node_.log().warn("the clock jumped back {:.3f} s", seconds(j.previous_ns - j.current_ns));
  if (!navigator_.hasActiveGoal()) return;
  // A simulator restart or a bag loop: the world the goal was for has gone. Ended at the time
  // before the jump, so its elapsed time stays true; what follows runs on the new time.
  navigator_.cancel({"", "the navigator: the clock jumped back"});
  apply(navigator_.update(seconds(j.previous_ns)));
}

void NavigatorNode::onGoal(const msg::NavigationGoal& m) {
  ++goals_received_;
  const navigation::Goal g = fromMsg(m);
  if (!isFinite(g) && firstTime(invalid_ids_, g.goal_id, kCountedIds))
    goals_invalid_.note(node_.nowNs(), "goal '" + g.goal_id + "': not finite");
  navigator_.submitGoal(g);
  cycle();  // the answer goes out now
}

void NavigatorNode::onCancel(const msg::NavigationCancel& m) {
  ++cancels_received_;
  navigator_.cancel(fromMsg(m));
  cycle();
}

void NavigatorNode::onPlannerStatus(const msg::PlannerStatus& m) {
  ++planner_statuses_;
  navigator_.setPlannerStatus(fromMsg(m));
  cycle();  // ACCEPTED as soon as the planner took the goal
}

void NavigatorNode::onControllerStatus(const msg::ControllerStatus& m) {
  ++controller_statuses_;
  // Only cycles of the path being followed count: a goal_reached of an earlier path, stamped
  // before the controller was switched on for this one, must not end the goal.
  if (!enable_.enabled) return;
  if (toNanoseconds(m.header.stamp) < enabled_since_ns_) {
    ++controller_early_;
    return;
  }
  navigator_.setControllerProgress(fromMsg(m));
}

void NavigatorNode::onOdometry(const msg::Odometry& m) {
  ++odometry_received_;
  const OdomInput o = fromMsg(m);
  if (o.frame_id != p_.odom_frame) {
    odometry_rejected_.note(node_.nowNs(),
                            "frame '" + o.frame_id + "', not '" + p_.odom_frame + "'");
    return;
  }
  if (!o.pose.isFinite() || !std::isfinite(o.speed_mps)) {
    odometry_rejected_.note(node_.nowNs(), "not finite");
    return;
  }
  have_odometry_ = true;
  odom_pose_ = o.pose;
  navigator_.setOdomPose(o.pose, o.speed_mps);
}

void NavigatorNode::onTracks(const msg::TrackedObstacleArray& m) {
  ++tracks_received_;
  const std::string frame = fromMsg(m, odom_pose_, obstacles_);
  if (frame != p_.odom_frame || !have_odometry_) {
    tracks_rejected_.note(node_.nowNs(),
                          !have_odometry_ ? std::string("no odometry yet")
                                          : "frame '" + frame + "', not '" + p_.odom_frame + "'");
    obstacles_.clear();
  }
  navigator_.setMovingObstacles(obstacles_);
}

void NavigatorNode::onCloud(const tf_ros::CloudInFrame& in) {
  points_.clear();
  for (const auto& q : in.cloud.points)
    points_.push_back(in.sensor.apply(q.cast<double>()).head<2>());
  navigator_.setObstacles(points_);
}

void NavigatorNode::cycle() {
  apply(navigator_.update(seconds(node_.nowNs())));
}

void NavigatorNode::apply(const navigation::NavigatorOutput& out) {
  const std::int64_t now = node_.nowNs();
  for (const auto& n : out.notices)
    node_.log().info("{}", n);
  for (const auto& s : out.publish) {
    const bool first_end =
        navigation::isTerminal(s.state) && firstTime(ended_ids_, s.goal_id, kCountedIds);
    switch (first_end || s.state == GoalState::kAccepted ? s.state : GoalState::kIdle) {
      case GoalState::kAccepted:
        ++accepted_;
        break;
      case GoalState::kSucceeded:
        ++succeeded_;
        break;
      case GoalState::kFailed:
        ++failed_;
        break;
      case GoalState::kCanceled:
        ++canceled_;
        break;
      case GoalState::kRejected:
        ++rejected_;
        break;
      default:
        break;
    }
    if (first_end) {
      last_end_ = "'" + s.goal_id + "' " + std::string(navigation::toString(s.state)) +
                  (s.reason.empty() ? "" : ": " + s.reason);
    }
    publishStatus(s);
  }
  // A recovery starting (the clear_costmap one may end and ask for the replan in this same
  // output) and a goal ending both take the path away at its source: the planner's goal is
  // cleared, so the planner publishes no /plan until the next request, and one empty /plan
  // stops a controller that does not read controller/enable.
  const bool recovery_starts =
      std::any_of(out.publish.begin(), out.publish.end(),
                  [](const navigation::Status& s) { return s.state == GoalState::kRecovering; });
  if ((recovery_starts || out.plan == navigation::PlanCommand::kClear) &&
      !last_request_id_.empty()) {
    clearPlan(now);
  }
  if (out.plan == navigation::PlanCommand::kSend) {
    plan_request_ = out.plan_request;
    last_request_id_ = plan_request_.request_id;
    toMsg(plan_request_, now, planner_goal_msg_);
    planner_goal_pub_->publish(planner_goal_msg_);
  }
  EnableState e;
  if (out.controller_enabled) {
    e = {true, last_request_id_, out.xy_tolerance_m, out.yaw_tolerance_rad};
  }
  setEnable(e);
  if (out.recovery) {
    if (!recovery_twist_sent_) ++recoveries_run_;
    cmd_pub_->publish(toMsg(out.recovery_twist));
    recovery_twist_sent_ = true;
  } else if (recovery_twist_sent_) {
    cmd_pub_->publish(toMsg(geometry::Twist2{}));  // the recovery ended (or its goal did)
    recovery_twist_sent_ = false;
  }
  if (out.clear_local_costmap) {
    ++costmap_clears_;
    clear_msg_ = msg::ClearCostmap{};
    clear_msg_.header.stamp = toTimeMsg(now);
    dds::borrow(clear_msg_.requester, clear_requester_);
    clear_pub_->publish(clear_msg_);
  }
  status_ = out.status;
}

void NavigatorNode::clearPlan(std::int64_t now_ns) {
  plan_request_ = navigation::PlanRequest{};
  plan_request_.request_id = last_request_id_;
  toCancelMsg(plan_request_.request_id, now_ns, planner_goal_msg_);
  planner_goal_pub_->publish(planner_goal_msg_);
  emptyPath(navigator_.params().global_frame, now_ns, empty_path_);
  plan_pub_->publish(empty_path_);
  ++plans_cleared_;
  last_request_id_.clear();
}

void NavigatorNode::publishStatus(const navigation::Status& s) {
  toMsg(s, node_.nowNs(), status_strings_, status_msg_);
  status_pub_->publish(status_msg_);
  ++statuses_published_;
}

void NavigatorNode::setEnable(const EnableState& e) {
  if (enable_published_ && e == enable_) return;
  if (e.enabled && (!enable_.enabled || e.request_id != enable_.request_id))
    enabled_since_ns_ = node_.nowNs();
  enable_ = e;
  enable_published_ = true;
  toMsg(enable_, node_.nowNs(), enable_msg_);
  enable_pub_->publish(enable_msg_);
}

void NavigatorNode::steadyStatus() {
  if (!navigator_.hasActiveGoal()) return;
  const navigation::Status& s = navigator_.status();
  if (s.state == GoalState::kIdle || navigation::isTerminal(s.state)) return;  // not accepted yet
  publishStatus(s);
}

void NavigatorNode::reportGoals(DiagnosticStatusBuilder& s) {
  s.add("state", std::string(navigation::toString(status_.state)));
  s.add("goal_id", status_.goal_id);
  s.add("received", goals_received_);
  s.add("invalid", goals_invalid_.count);
  if (!goals_invalid_.detail.empty()) s.add("last_invalid", goals_invalid_.detail);
  s.add("accepted", accepted_);
  s.add("rejected", rejected_);
  s.add("succeeded", succeeded_);
  s.add("failed", failed_);
  s.add("canceled", canceled_);
  s.add("cancels_received", cancels_received_);
  s.add("cancels_ignored", navigator_.ignoredCancels());
  s.add("recoveries_run", recoveries_run_);
  s.add("costmap_clears", costmap_clears_);
  s.add("plans_cleared", plans_cleared_);
  s.add("clock_jumps_back", time_jumps_);
  s.add("statuses_published", statuses_published_);
  s.add("controller_enabled", enable_.enabled);
  if (!last_end_.empty()) s.add("last_end", last_end_);
  if (goals_invalid_.recent(node_.nowNs(), kRecentS)) {
    s.summary(DiagnosticLevel::Warn, "invalid goal: " + goals_invalid_.detail);
  } else if (status_.state == GoalState::kRecovering) {
    s.summary(DiagnosticLevel::Warn, "recovering");
  } else {
    s.summary(DiagnosticLevel::Ok, navigator_.hasActiveGoal()
                                       ? std::string(navigation::toString(status_.state))
                                       : std::string("no goal"));
  }
}

void NavigatorNode::reportInputs(DiagnosticStatusBuilder& s) {
  s.add("planner_statuses", planner_statuses_);
  s.add("controller_statuses", controller_statuses_);
  s.add("controller_before_enable", controller_early_);
  s.add("odometry_received", odometry_received_);
  s.add("odometry_rejected", odometry_rejected_.count);
  if (!odometry_rejected_.detail.empty())
    s.add("last_odometry_rejection", odometry_rejected_.detail);
  s.add("tracks_received", tracks_received_);
  s.add("tracks_rejected", tracks_rejected_.count);
  if (!tracks_rejected_.detail.empty()) s.add("last_tracks_rejection", tracks_rejected_.detail);
  s.add("clouds_delivered", clouds_->delivered());
  const std::int64_t now = node_.nowNs();
  if (!have_odometry_) {
    s.summary(DiagnosticLevel::Stale,
              "waiting for " + node_.resolveTopic(topics::kOdometryFiltered.name));
  } else {
    s.summary(DiagnosticLevel::Ok, "ok");
  }
  if (odometry_rejected_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "odometry rejected: " + odometry_rejected_.detail);
  if (tracks_rejected_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "tracks rejected: " + tracks_rejected_.detail);
}

}  // namespace amr::navigator_node
