#include "controller_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "amr/control/footprint_distance.hpp"
#include "amr/geometry/conversions.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"

namespace amr::controller_node {

namespace {

constexpr double kRecentS = 5.0;  // a problem this recent makes its status WARN
constexpr double kInf = std::numeric_limits<double>::infinity();

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

void addPrefixed(std::vector<std::string>& out, const std::vector<std::string>& errors,
                 const std::string& prefix) {
  for (const auto& e : errors)
    out.push_back(prefix + e);
}

// The parameters with the footprint (controller and monitor) from the polygon or the URDF, as
// amr_costmap does for its inflation.
ControllerNode::Params withFootprint(ControllerNode::Params p) {
  const auto polygon = tf_ros::loadFootprint(p.footprint_source, AMR_SOURCE_DIR);
  p.controller.common.footprint = polygon;
  p.monitor.footprint = polygon;
  return p;
}

std::unique_ptr<control::Controller> makeConfigured(const control::ControllerConfig& c) {
  try {
    return control::makeController(c);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

control::CollisionMonitor makeMonitor(const control::CollisionMonitorParams& p) {
  try {
    return control::CollisionMonitor(p);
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

template <class G>
void declareEscape(G g, control::EscapeParams& e) {
  num(g, "trap_gain", e.trap_gain, "repulsion of a virtual point at a trap (4.7 form)", "", 0.0,
      100.0);
  num(g, "trap_radius_m", e.trap_radius_m, "a trap point repels within this distance", "m", 0.0,
      10.0);
  num(g, "tangential_gain", e.tangential_gain, "the repulsion turned by 90 degrees while escaping",
      "", 0.0, 100.0);
}

template <class G>
void declareRefuge(G g, control::RefugeParams& f) {
  g.declare("enabled", f.enabled,
            {.description = "DAPF (eta_v > 0): step aside into a refuge from a head-on track "
                            "when its lane leaves no room to pass (docs/control.md)"});
  num(g, "trigger_distance_m", f.trigger_distance_m,
      "a track counts this far ahead along the path at most", "m", 0.0, 50.0);
  num(g, "head_on_cos", f.head_on_cos,
      "... coming against the path: cos of its velocity to the path's reverse at least this", "",
      0.0, 1.0);
  num(g, "lane_margin_m", f.lane_margin_m, "refuge's footprint to the track's swept lane", "m", 0.0,
      2.0);
  num(g, "static_margin_m", f.static_margin_m, "refuge's footprint to the other points", "m", 0.0,
      2.0);
  num(g, "search_ahead_m", f.search_ahead_m, "candidates this far ahead along the path", "m", 0.0,
      20.0);
  num(g, "search_behind_m", f.search_behind_m, "... and this far behind", "m", 0.0, 20.0);
  num(g, "max_lateral_m", f.max_lateral_m, "... and this far beside it", "m", 0.0, 10.0);
  num(g, "along_step_m", f.along_step_m, "candidate spacing along the path", "m", 0.01, 5.0);
  num(g, "lateral_step_m", f.lateral_step_m, "candidate spacing across", "m", 0.01, 5.0);
  num(g, "planning_speed_mps", f.planning_speed_mps,
      "reachable: the L-shaped way there at this speed", "m/s", 0.01, 5.0);
  num(g, "planning_turn_rate_radps", f.planning_turn_rate_radps,
      "... and a refuge turned by 90 degrees at this rate", "rad/s", 0.01, 10.0);
  num(g, "time_margin_s", f.time_margin_s, "... this long before the track gets there", "s", 0.0,
      60.0);
  num(g, "sweep_margin_m", f.sweep_margin_m,
      "the way there and the rays to the refuge keep this from the points", "m", 0.0, 1.0);
  num(g, "robust_cap_m", f.robust_cap_m, "clearance beyond the margins counts up to this", "m", 0.0,
      1.0);
  num(g, "lane_preference_m", f.lane_preference_m, "then more room from the lane, up to this", "m",
      0.0, 2.0);
  num(g, "pass_margin_m", f.pass_margin_m,
      "passed: the track's disc this far beyond the refuge's footprint", "m", 0.0, 10.0);
  num(g, "lost_timeout_s", f.lost_timeout_s, "... or not seen this long (predicted meanwhile)", "s",
      0.01, 60.0);
  num(g, "lane_clear_distance_m", f.lane_clear_distance_m,
      "... and no point in its lane from beside the refuge to this far ahead", "m", 0.0, 50.0);
  num(g, "max_hold_s", f.max_hold_s, "the robot leaves the refuge after this at most", "s", 0.01,
      600.0);
  num(g, "track_points_radius_m", f.track_points_radius_m,
      "points within a track's radius + this move with it", "m", 0.0, 5.0);
}

}  // namespace

std::vector<std::string> ControllerNode::Params::validate() const {
  std::vector<std::string> errors;
  if (odom_frame.empty()) errors.emplace_back("odom_frame must not be empty");
  if (robot_base_frame.empty()) errors.emplace_back("robot_base_frame must not be empty");
  if (!odom_frame.empty() && odom_frame == robot_base_frame)
    errors.emplace_back("odom_frame and robot_base_frame must differ");
  if (obstacle_source == ObstacleSource::kPoints && points_topic.empty())
    errors.emplace_back("points_topic must not be empty");
  addPrefixed(errors, tf_ros::footprintSourceErrors(footprint_source), "");
  if (!footprint_source.footprint.empty() && footprint_source.footprint.size() % 2 == 0)
    addPrefixed(errors, control::validatePolygon(tf_ros::polygonFromXy(footprint_source.footprint)),
                "footprint: ");
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) errors.emplace_back("rate_hz must be > 0");
  if (!std::isfinite(odom_timeout_s) || odom_timeout_s <= 0.0)
    errors.emplace_back("odom_timeout_s must be > 0");
  if (!std::isfinite(filter_timeout_s) || filter_timeout_s <= 0.0)
    errors.emplace_back("filter_timeout_s must be > 0");
  if (!std::isfinite(max_extrapolation_s) || max_extrapolation_s < 0.0 ||
      max_extrapolation_s > filter_timeout_s)
    errors.emplace_back("max_extrapolation_s must be in [0, filter_timeout_s]");
  addPrefixed(errors, controller.validate(), "");
  addPrefixed(errors, monitor.validate(), "monitor.");
  return errors;
}

void ControllerNode::declareParams(params::Registry& r, Params& p) {
  r.declare("odom_frame", p.odom_frame,
            {.description = "the frame the controller works in: the plan, points and tracks go "
                            "into it"});
  r.declare("robot_base_frame", p.robot_base_frame,
            {.description = "the robot's frame (the footprint's, the command's)"});
  num(r, "rate_hz", p.rate_hz, "control cycle: update(dt), the monitor, /cmd_vel", "Hz", 1.0,
      200.0);
  r.declare("cycle_on_points", p.cycle_on_points,
            {.description = "a cycle also as soon as fresh obstacle points arrive (the timer "
                            "skips a tick less than half a period after one)"});
  num(r, "odom_timeout_s", p.odom_timeout_s,
      "/odometry/filtered older than this (node clock): zero command", "s", 0.01, 10.0);
  r.declareEnum("obstacle_source", p.obstacle_source,
                {{"points", ObstacleSource::kPoints}, {"costmap", ObstacleSource::kCostmap}},
                {.description = "obstacle points for the field and the monitor: points_topic, or "
                                "the lethal cells of /local_costmap/costmap"});
  r.declare("points_topic", p.points_topic,
            {.description = "sensor_msgs/PointCloud2 with float32 x, y, z (scan fusion's "
                            "/scan_points)"});
  tf_ros::declareFootprintParams(r, p.footprint_source);
  auto& c = p.controller;
  r.declareEnum("algorithm", c.algorithm,
                {{"dapf", control::Algorithm::kDapf},
                 {"apf", control::Algorithm::kApf},
                 {"dwa", control::Algorithm::kDwa}},
                {.description = "DAPF (thesis 4.2), classic APF (4.4-4.8) or a holonomic DWA"});

  auto& k = c.common;
  num(r, "local_goal_distance_m", k.local_goal_distance_m,
      "radius of the circle whose crossing with the path is the local goal", "m", 0.05, 20.0);
  num(r, "xy_goal_tolerance_m", k.xy_goal_tolerance_m, "goal reached within this distance", "m",
      0.0, 10.0);
  num(r, "yaw_goal_tolerance_rad", k.yaw_goal_tolerance_rad, "... and this yaw error", "rad", 0.0,
      3.2);
  r.declareEnum(
      "heading_mode", k.heading_mode,
      {{"path", control::HeadingMode::kPathDirection}, {"hold", control::HeadingMode::kHold}},
      {.description = "wz turns to the path direction at the local goal, or holds the "
                      "heading the robot had when the path came"});
  num(r, "heading_gain_per_s", k.heading_gain_per_s, "wz per rad of yaw error", "1/s", 0.0, 100.0);
  num(r, "max_speed_mps", k.max_speed_mps, "translation speed |(vx, vy)|", "m/s", 0.0, 5.0);
  num(r, "slow_distance_m", k.slow_distance_m, "full speed at this clearance or more", "m", 0.0,
      10.0);
  num(r, "stop_distance_m", k.stop_distance_m, "min_speed_factor at this clearance or less", "m",
      0.0, 10.0);
  num(r, "min_speed_factor", k.min_speed_factor, "speed factor at stop_distance_m", "", 0.0, 1.0);
  num(r, "approach_time_s", k.approach_time_s,
      "field controllers: speed towards the nearest point of each direction <= (clearance - "
      "approach_margin_m) / this; 0: off",
      "s", 0.0, 10.0);
  num(r, "approach_margin_m", k.approach_margin_m, "... the clearance kept at the end", "m", 0.0,
      1.0);
  num(r, "goal_slow_distance_m", k.goal_slow_distance_m,
      "speed <= max_speed_mps x distance / this near the goal", "m", 0.0, 10.0);
  num(r, "min_goal_speed_mps", k.min_goal_speed_mps, "... but at least this", "m/s", 0.0, 5.0);
  r.declare("moving_tracks_only", k.moving_tracks_only,
            {.description = "only tracks flagged moving feed the velocity term"});
  auto l = r.group("limits");
  auto& v = k.velocity_limits;
  num(l, "max_vx_mps", v.max_vx_mps, "body x speed", "m/s", 0.0, 10.0);
  num(l, "max_vy_mps", v.max_vy_mps, "body y speed", "m/s", 0.0, 10.0);
  num(l, "max_wz_radps", v.max_wz_radps, "yaw rate", "rad/s", 0.0, 20.0);
  num(l, "max_wheel_speed_radps", v.max_wheel_speed_radps, "each wheel", "rad/s", 0.0, 1000.0);
  num(l, "max_accel_x_mps2", v.max_accel_x_mps2, "", "m/s^2", 0.0, 100.0);
  num(l, "max_accel_y_mps2", v.max_accel_y_mps2, "", "m/s^2", 0.0, 100.0);
  num(l, "max_accel_wz_radps2", v.max_accel_wz_radps2, "", "rad/s^2", 0.0, 1000.0);
  auto& j = k.jerk_limits;
  num(l, "max_jerk_x_mps3", j.max_jerk_x_mps3, "", "m/s^3", 0.0, 1000.0);
  num(l, "max_jerk_y_mps3", j.max_jerk_y_mps3, "", "m/s^3", 0.0, 1000.0);
  num(l, "max_jerk_wz_radps3", j.max_jerk_wz_radps3, "", "rad/s^3", 0.0, 10000.0);
  auto pr = r.group("progress");
  auto& g = k.progress;
  num(pr, "window_s", g.window_s, "trap detection window", "s", 0.1, 100.0);
  num(pr, "min_progress_m", g.min_progress_m, "less net displacement over the window: a trap", "m",
      0.0, 10.0);
  num(pr, "oscillation_travel_m", g.oscillation_travel_m,
      "a trap with more travel meanwhile is an oscillation", "m", 0.0, 100.0);
  num(pr, "escape_duration_s", g.escape_duration_s, "the escape terms stay on this long", "s", 0.0,
      100.0);
  pr.declare(
      "max_escapes", g.max_escapes,
      {.description = "more traps in a row: stuck (ask for a replan)", .min = 0.0, .max = 1000.0});
  num(pr, "goal_exempt_distance_m", g.goal_exempt_distance_m,
      "no trap is detected this close to the goal", "m", 0.0, 10.0);
  declareRefuge(r.group("refuge"), k.refuge);

  auto d = r.group("dapf");
  auto& dp = c.dapf;
  num(d, "p", dp.p, "local-goal attraction gain (4.11)", "", 0.0, 1000.0);
  num(d, "g", dp.g, "final-goal attraction gain (4.11)", "", 0.0, 1000.0);
  num(d, "eta_x", dp.eta_x, "repulsion gain per obstacle point (4.14)", "", 0.0, 1000.0);
  num(d, "rho0_m", dp.rho0_m, "repulsion's influence distance from the footprint", "m", 0.0, 10.0);
  num(d, "eta_v", dp.eta_v, "relative-velocity gain (4.16); 0: the static DAPF", "", 0.0, 1000.0);
  num(d, "rho0_dynamic_m", dp.rho0_dynamic_m, "the velocity term's influence distance", "m", 0.0,
      20.0);
  d.declareEnum(
      "dynamic_form", dp.dynamic_form,
      {{"derived", control::DynamicForm::kDerived}, {"printed", control::DynamicForm::kPrinted}},
      {.description = "velocity terms only while V_Ri > 0 (the gradient of 4.16), or "
                      "whenever rho <= rho0 (4.17 as printed)"});
  num(d, "min_distance_m", dp.min_distance_m, "rho is clamped here", "m", 1e-4, 1.0);
  num(d, "full_speed_force", dp.full_speed_force, "|F| for full speed; 0: always full", "", 0.0,
      1000.0);
  declareEscape(d.group("escape"), dp.escape);

  auto a = r.group("apf");
  auto& ap = c.apf;
  num(a, "k", ap.k, "attraction gain (4.5)", "", 0.0, 1000.0);
  num(a, "eta", ap.eta, "repulsion gain per point (4.7)", "", 0.0, 1000.0);
  num(a, "rho0_m", ap.rho0_m, "influence distance from the footprint", "m", 0.0, 10.0);
  a.declare("attract_local_goal", ap.attract_local_goal,
            {.description = "attracted by the local goal instead of the final goal"});
  num(a, "min_distance_m", ap.min_distance_m, "rho is clamped here", "m", 1e-4, 1.0);
  num(a, "full_speed_force", ap.full_speed_force, "|F| for full speed; 0: always full", "", 0.0,
      1000.0);
  declareEscape(a.group("escape"), ap.escape);

  auto w = r.group("dwa");
  auto& wp = c.dwa;
  w.declare("vx_samples", wp.vx_samples,
            {.description = "samples of vx", .min = 1.0, .max = 100.0});
  w.declare("vy_samples", wp.vy_samples,
            {.description = "samples of vy", .min = 1.0, .max = 100.0});
  w.declare("wz_samples", wp.wz_samples,
            {.description = "samples of wz", .min = 1.0, .max = 100.0});
  num(w, "sim_time_s", wp.sim_time_s, "rollout length", "s", 0.01, 10.0);
  num(w, "sim_step_s", wp.sim_step_s, "rollout step", "s", 0.001, 10.0);
  num(w, "window_time_s", wp.window_time_s,
      "velocities reachable from the measured one at the acceleration limits", "s", 0.0, 10.0);
  num(w, "goal_weight", wp.goal_weight, "cost of the end's distance to the local goal", "", 0.0,
      1000.0);
  num(w, "path_weight", wp.path_weight, "cost of the end's distance to the path", "", 0.0, 1000.0);
  num(w, "heading_weight", wp.heading_weight, "cost of the yaw error", "", 0.0, 1000.0);
  num(w, "clearance_weight", wp.clearance_weight, "reward of clearance", "", 0.0, 1000.0);
  num(w, "clearance_cap_m", wp.clearance_cap_m, "clearance counts up to this", "m", 0.0, 10.0);
  num(w, "velocity_weight", wp.velocity_weight, "reward of speed", "", 0.0, 1000.0);
  num(w, "collision_margin_m", wp.collision_margin_m, "closer rollouts are rejected", "m", 0.0,
      1.0);

  auto m = r.group("monitor");
  auto& mp = p.monitor;
  num(m, "horizon_s", mp.horizon_s, "the command is predicted this far ahead", "s", 0.0, 10.0);
  num(m, "time_step_s", mp.time_step_s, "prediction step (horizon / step <= 400)", "s", 0.001, 1.0);
  num(m, "stop_margin_m", mp.stop_margin_m, "stop zone: the footprint grown by this", "m", 0.0,
      2.0);
  num(m, "slow_margin_m", mp.slow_margin_m, "slow-down zone: grown by this", "m", 0.0, 5.0);
  num(m, "slow_factor", mp.slow_factor, "command scale in the slow-down zone", "", 0.0, 1.0);
  num(m, "max_age_s", mp.max_age_s, "points older than this (or none yet) stop the robot", "s", 0.0,
      10.0);
  m.declare("track_points", mp.track_points,
            {.description = "points near a moving track move with it in the prediction"});
  num(m, "track_margin_m", mp.track_margin_m, "... those within its radius + this of its centre",
      "m", 0.0, 2.0);
  num(m, "min_track_speed_mps", mp.min_track_speed_mps, "... of a track at least this fast", "m/s",
      0.0, 10.0);

  auto x = r.group("crossing");
  auto& xp = k.crossing;
  x.declare("enabled", xp.enabled,
            {.description = "the crossing gate: wait before a moving track's path, never in it"});
  num(x, "horizon_s", xp.horizon_s, "tracks predicted this far at constant velocity", "s", 0.1,
      30.0);
  num(x, "lookahead_m", xp.lookahead_m, "path checked ahead of the footprint's front", "m", 0.1,
      50.0);
  num(x, "step_m", xp.step_m, "arc sampling of the path", "m", 0.01, 1.0);
  num(x, "straighten_m", xp.straighten_m,
      "the path ahead as the straight line to its point this far along; 0: as it is", "m", 0.0,
      20.0);
  num(x, "min_speed_mps", xp.min_speed_mps, "slower tracks do not count", "m/s", 0.0, 10.0);
  num(x, "min_crossing_angle_rad", xp.min_crossing_angle_rad,
      "a track crosses when its heading is this far from the path's", "rad", 0.0,
      1.5707963267948966);
  num(x, "track_latency_s", xp.track_latency_s, "a track is predicted from this long ago", "s", 0.0,
      1.0);
  num(x, "margin_m", xp.margin_m, "added to a track's radius", "m", 0.0, 2.0);
  num(x, "time_margin_s", xp.time_margin_s, "the go-profile keeps this from an occupied cell", "s",
      0.0, 5.0);
  num(x, "stop_margin_m", xp.stop_margin_m, "the front waits this far before a strip", "m", 0.0,
      5.0);
  num(x, "go_accel_mps2", xp.go_accel_mps2, "the go-profile's acceleration", "m/s^2", 0.01, 10.0);
  num(x, "decel_mps2", xp.decel_mps2, "the cap's braking, v <= sqrt(2 a d)", "m/s^2", 0.01, 10.0);
  num(x, "zone_memory_s", xp.zone_memory_s,
      "a crossing zone is forgotten this long after its last crosser", "s", 0.0, 600.0);
  num(x, "entry_window_s", xp.entry_window_s,
      "a zone is entered only if the front gets there this soon after a crosser left", "s", 0.0,
      60.0);

  tf_ros::declareCloudFilterParams(r, p.filter_queue_size, p.filter_timeout_s);
  num(r, "max_extrapolation_s", p.max_extrapolation_s,
      "a cloud at most this much newer than the newest odom transform is used at once, the "
      "transform extrapolated at the newest odometry velocity; 0: wait for odometry",
      "s", 0.0, 0.2);
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
}

ControllerNode::ControllerNode(Node& node, const Params& p)
    : node_(node),
      p_(withFootprint(p)),
      listener_(node, buffer_),
      controller_(makeConfigured(p_.controller)),
      monitor_(makeMonitor(p_.monitor)),
      diagnostics_(node, p.diagnostics_period_s, "controller") {
  strings_.frame_id = p.odom_frame;
  strings_.algorithm = control::toString(p.controller.algorithm);
  cmd_pub_ = node.createPublisher(topics::kCmdVel);
  status_pub_ = node.createPublisher(topics::kControllerStatus);
  plan_sub_ = node.createSubscription(
      topics::kPlan, [this](const msg::Path& m, const dds::SampleInfo&) { onPlan(m); });
  tracks_sub_ = node.createSubscription(
      topics::kTrackedObstacles,
      [this](const msg::TrackedObstacleArray& m, const dds::SampleInfo&) { onTracks(m); });
  odom_sub_ = node.createSubscription(
      topics::kOdometryFiltered,
      [this](const msg::Odometry& m, const dds::SampleInfo&) { onOdom(m); });
  enable_sub_ = node.createSubscription(
      topics::kControllerEnable,
      [this](const msg::ControllerEnable& m, const dds::SampleInfo&) { onEnable(m); });
  if (p.obstacle_source == ObstacleSource::kPoints) {
    clouds_ = std::make_unique<tf_ros::CloudIntake>(
        node, listener_,
        tf_ros::CloudIntakeParams{.topic = p.points_topic,
                                  .target_frame = p.odom_frame,
                                  .robot_base_frame = p.robot_base_frame,
                                  .queue_size = static_cast<std::size_t>(p.filter_queue_size),
                                  .timeout_s = p.filter_timeout_s,
                                  .recent_s = kRecentS,
                                  .max_extrapolation_s = p.max_extrapolation_s},
        [this](const tf_ros::CloudInFrame& in) { onCloud(in); });
  } else {
    costmap_sub_ = node.createSubscription(
        topics::kLocalCostmap,
        [this](const msg::OccupancyGrid& m, const dds::SampleInfo&) { onCostmap(m); });
  }
  node.onTimeJump([this](const TimeJump&) { onTimeJump(); });
  node.createTimer(
      std::chrono::duration_cast<Duration>(std::chrono::duration<double>(1.0 / p.rate_hz)),
      [this] { tick(); });
  diagnostics_.add("input " + node.resolveTopic(topics::kPlan.name),
                   [this](DiagnosticStatusBuilder& s) { reportInput(s, plan_, "plan"); });
  if (clouds_) {
    diagnostics_.add("input " + node.resolveTopic(p.points_topic),
                     [this](DiagnosticStatusBuilder& s) {
                       clouds_->report(s, p_.diagnostics_period_s);
                       s.add("points", static_cast<std::uint64_t>(points_odom_.size()));
                     });
  } else {
    diagnostics_.add("input " + node.resolveTopic(topics::kLocalCostmap.name),
                     [this](DiagnosticStatusBuilder& s) {
                       reportInput(s, costmap_in_, "costmap");
                       s.add("points", static_cast<std::uint64_t>(points_odom_.size()));
                     });
  }
  diagnostics_.add("input " + node.resolveTopic(topics::kTrackedObstacles.name),
                   [this](DiagnosticStatusBuilder& s) { reportInput(s, tracks_in_, "tracks"); });
  diagnostics_.add("input " + node.resolveTopic(topics::kOdometryFiltered.name),
                   [this](DiagnosticStatusBuilder& s) { reportInput(s, odom_, "odometry"); });
  diagnostics_.add("input " + node.resolveTopic(topics::kControllerEnable.name),
                   [this](DiagnosticStatusBuilder& s) {
                     reportInput(s, enable_in_, "enable");
                     s.add("enabled", !have_enable_ || enable_.enabled);
                     s.add("goal_id", enable_.goal_id);
                     s.add("restarts", restarts_);
                   });
  diagnostics_.add("control", [this](DiagnosticStatusBuilder& s) { reportLoop(s); });
  node.log().info(
      "{} at {} Hz{} in {}, obstacles from {}: /cmd_vel after the collision monitor",
      strings_.algorithm, p.rate_hz, p.cycle_on_points ? " and on fresh points" : "", p.odom_frame,
      clouds_ ? node.resolveTopic(p.points_topic) : node.resolveTopic(topics::kLocalCostmap.name));
}

void ControllerNode::onPlan(const msg::Path& m) {
  ++plan_.received;
  ++plan_.period;
  plan_.last_ns = node_.nowNs();
  fromMsg(m, path_in_);
  if (path_in_.poses.empty()) {
    // The navigator's off switch: an empty /plan stops the controller (docs/control.md).
    have_path_ = false;
    path_.clear();
    path_frame_.clear();
    controller_->setPath(path_);
    node_.log().info("empty plan: controller off");
    return;
  }
  for (const auto& q : path_in_.poses) {
    if (!q.isFinite()) {
      plan_.rejected.note(node_.nowNs(), "a pose is not finite: plan ignored");
      return;
    }
  }
  geometry::Pose2 odom_from_path;
  if (path_in_.frame_id != p_.odom_frame) {
    // At the latest transform; each cycle then moves it as that transform changes (the planner
    // republishes only a changed path, so one may last the whole run: docs/control.md).
    const auto t = buffer_.lookup(p_.odom_frame, path_in_.frame_id, tf::kLatestTime);
    if (!t.ok()) {
      plan_.rejected.note(node_.nowNs(), "no transform from '" + path_in_.frame_id + "' to '" +
                                             p_.odom_frame + "': " + t.error().message);
      return;
    }
    odom_from_path = geometry::toPose2(t.value().transform);
    for (auto& q : path_in_.poses)
      q = odom_from_path * q;
  }
  // Only now: a refused plan leaves the previous one as it was.
  path_.assign(path_in_.poses.begin(), path_in_.poses.end());
  path_frame_ = path_in_.frame_id != p_.odom_frame ? path_in_.frame_id : std::string();
  odom_from_path_ = odom_from_path;
  have_path_ = true;
  controller_->setPath(path_);
}

void ControllerNode::movePathWithFrame() {
  if (!have_path_ || path_frame_.empty()) return;
  const auto t = buffer_.lookup(p_.odom_frame, path_frame_, tf::kLatestTime);
  if (!t.ok()) return;  // the path stays where the last transform put it
  const geometry::Pose2 T = geometry::toPose2(t.value().transform);
  const geometry::Pose2 correction = T * odom_from_path_.inverse();
  if (correction.isApprox(geometry::Pose2{}, 1e-6)) return;
  for (auto& q : path_)
    q = correction * q;
  controller_->transformPath(correction);
  odom_from_path_ = T;
}

void ControllerNode::onCloud(const tf_ros::CloudInFrame& in) {
  ++clouds_in_.received;
  const geometry::Transform3& T = in.sensor;
  points_odom_.clear();
  for (const auto& q : in.cloud.points)
    points_odom_.push_back(T.apply(q.cast<double>()).head<2>());
  points_stamp_ns_ = in.cloud.stamp_ns;
  onPoints();
}

void ControllerNode::onCostmap(const msg::OccupancyGrid& m) {
  ++costmap_in_.received;
  ++costmap_in_.period;
  costmap_in_.last_ns = node_.nowNs();
  fromMsg(m, costmap_msg_);
  if (!costmap_msg_.valid) {
    costmap_in_.rejected.note(node_.nowNs(), "size, resolution or origin unusable");
    return;
  }
  geometry::Pose2 T;  // grid frame -> odom, at the costmap's stamp
  if (costmap_msg_.frame_id != p_.odom_frame) {
    const auto t =
        buffer_.lookup(p_.odom_frame, costmap_msg_.frame_id, tf::TimePoint(costmap_msg_.stamp_ns));
    if (!t.ok()) {
      costmap_in_.rejected.note(node_.nowNs(), "no transform from '" + costmap_msg_.frame_id +
                                                   "' to '" + p_.odom_frame +
                                                   "': " + t.error().message);
      return;
    }
    T = geometry::toPose2(t.value().transform);
  }
  const Eigen::Matrix2d R = T.rotation();
  const Eigen::Vector2d tr = T.translation();
  points_odom_.clear();
  for (const auto& q : costmap_msg_.lethal)
    points_odom_.emplace_back(R * q + tr);
  points_stamp_ns_ = costmap_msg_.stamp_ns;
  onPoints();
}

void ControllerNode::onPoints() {
  have_points_ = true;
  controller_->setObstacles(points_odom_);
  if (!p_.cycle_on_points) return;
  // The points reach /cmd_vel now, not at the next tick (up to a period later).
  ++cycles_on_points_;
  cycle();
  last_points_cycle_ns_ = last_tick_ns_;
}

void ControllerNode::onTracks(const msg::TrackedObstacleArray& m) {
  ++tracks_in_.received;
  ++tracks_in_.period;
  tracks_in_.last_ns = node_.nowNs();
  const std::string frame = fromMsg(m, tracks_);
  if (frame != p_.odom_frame) {
    tracks_in_.rejected.note(node_.nowNs(), "frame '" + frame + "', not '" + p_.odom_frame + "'");
    tracks_.clear();
  }
  controller_->setTracks(tracks_);
}

void ControllerNode::onOdom(const msg::Odometry& m) {
  ++odom_.received;
  ++odom_.period;
  const OdomInput o = fromMsg(m);
  if (o.frame_id != p_.odom_frame) {
    odom_.rejected.note(node_.nowNs(), "frame '" + o.frame_id + "', not '" + p_.odom_frame + "'");
    return;
  }
  if (!o.pose.isFinite() || !o.body_twist.isFinite()) {
    odom_.rejected.note(node_.nowNs(), "pose or twist not finite");
    return;
  }
  odom_.last_ns = node_.nowNs();
  odom_ns_ = odom_.last_ns;
  have_odom_ = true;
  pose_ = o.pose;
  body_twist_ = o.body_twist;
  controller_->setState(o.pose, o.body_twist);
}

void ControllerNode::onEnable(const msg::ControllerEnable& m) {
  ++enable_in_.received;
  ++enable_in_.period;
  enable_in_.last_ns = node_.nowNs();
  const EnableInput e = fromMsg(m);
  if (have_enable_ && e == enable_) return;  // a repeat of the latched sample
  have_enable_ = true;
  enable_ = e;
  if (!e.enabled) {
    // One zero, then /cmd_vel is the navigator's (its recovery twist): no zeros to fight it.
    if (!disabled_zero_sent_) cmd_pub_->publish(toMsg(geometry::Twist2{}));
    disabled_zero_sent_ = true;
    node_.log().info("disabled by the navigator: /cmd_vel left alone");
    return;
  }
  disabled_zero_sent_ = false;
  // A new goal (or attempt): nothing of the earlier path (its goal latch, traps, progress
  // window) carries over, so its goal_reached cannot end this one.
  restartController(withGoalTolerances(p_.controller.common, e));
  node_.log().info("enabled for '{}': xy tolerance {} m, yaw tolerance {} rad", e.goal_id,
                   controller_->params().xy_goal_tolerance_m,
                   controller_->params().yaw_goal_tolerance_rad);
}

void ControllerNode::restartController(const control::ControllerParams& k) {
  ++restarts_;
  const auto& now = controller_->params();
  if (k.xy_goal_tolerance_m != now.xy_goal_tolerance_m ||
      k.yaw_goal_tolerance_rad != now.yaw_goal_tolerance_rad) {
    // The tolerances are construction parameters: a controller of its own for them (rare, at
    // an enable; the parameters were validated at start-up).
    control::ControllerConfig c = p_.controller;
    c.common = k;
    controller_ = makeConfigured(c);
  } else {
    controller_->reset();
  }
  if (have_odom_) controller_->setState(pose_, body_twist_);
  if (have_points_) controller_->setObstacles(points_odom_);
  controller_->setTracks(tracks_);
  if (have_path_) controller_->setPath(path_);
  halted_ = true;
}

void ControllerNode::onTimeJump() {
  // /clock went back: what was measured belongs to another time line.
  controller_->reset();
  have_path_ = false;
  have_odom_ = false;
  have_points_ = false;
  last_tick_ns_ = 0;
  last_points_cycle_ns_ = 0;
}

void ControllerNode::tick() {
  // Right after a points-triggered cycle the tick would repeat it: the steady rate stays
  // rate_hz, the points add cycles only when they fall between ticks.
  if (last_points_cycle_ns_ > 0 &&
      seconds(node_.nowNs() - last_points_cycle_ns_) < 0.5 / p_.rate_hz) {
    ++ticks_skipped_;
    return;
  }
  cycle();
}

void ControllerNode::cycle() {
  const auto started = std::chrono::steady_clock::now();
  const std::int64_t now_ns = node_.nowNs();
  // A second cycle at the same node time (points and a tick under use_sim_time): no update(0),
  // the controller's command stands and only the monitor sees the new points.
  const bool same_time = last_tick_ns_ > 0 && now_ns <= last_tick_ns_;
  const double dt_s = last_tick_ns_ > 0 ? seconds(now_ns - last_tick_ns_) : 1.0 / p_.rate_hz;
  last_tick_ns_ = std::max(last_tick_ns_, now_ns);
  ++cycles_;

  const bool odom_fresh = have_odom_ && seconds(now_ns - odom_ns_) <= p_.odom_timeout_s;
  // Switched off by the navigator: no update, no /cmd_vel (the zero went out at the switch).
  const bool disabled = have_enable_ && !enable_.enabled;
  const bool drive = have_path_ && odom_fresh && !disabled;
  if (disabled) {
    ++cycles_disabled_;
  } else {
    if (!have_path_) ++zero_no_path_;
    if (have_path_ && !odom_fresh) ++zero_stale_odom_;
  }
  movePathWithFrame();
  if (drive) {
    if (!same_time) last_ = controller_->update(dt_s);
  } else {
    last_ = control::ControlOutput{};
    last_.status = have_path_ && !disabled ? control::ControlStatus::kNoState
                                           : control::ControlStatus::kNoPath;
    last_.min_clearance_m = kInf;
    if (have_path_ && !halted_) {
      // The limiter must start from rest when odometry comes back: reset, keep the path.
      controller_->reset();
      controller_->setPath(path_);
    }
  }
  halted_ = !drive;

  // The monitor sees the points where the robot is now.
  const geometry::Pose2 inv = pose_.inverse();
  const Eigen::Matrix2d R = inv.rotation();  // once per cycle, not one cos/sin per point
  const Eigen::Vector2d t = inv.translation();
  points_body_.clear();
  for (const auto& q : points_odom_)
    points_body_.emplace_back(R * q + t);
  const double age_s = have_points_ ? seconds(now_ns - points_stamp_ns_) : kInf;
  control::movingDiscsInBody(tracks_, pose_, tracks_body_);
  last_monitor_ = monitor_.check(last_.twist, points_body_, age_s, tracks_body_);
  if (last_monitor_.state == control::MonitorState::kStop && drive) ++stopped_by_monitor_;
  if (last_monitor_.state == control::MonitorState::kSlow) ++slowed_by_monitor_;
  geometry::Twist2 cmd = last_monitor_.twist;
  if (!drive) cmd = {};
  if (!disabled) cmd_pub_->publish(toMsg(cmd));
  last_monitor_.twist = cmd;

  toMsg(last_, last_monitor_, have_path_ && !disabled, age_s, have_points_ ? points_stamp_ns_ : 0,
        now_ns, disabled, strings_, status_msg_);
  status_pub_->publish(status_msg_);
  last_cycle_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  max_cycle_ms_ = std::max(max_cycle_ms_, last_cycle_ms_);
}

void ControllerNode::reportInput(DiagnosticStatusBuilder& s, Input& in, const char* what) {
  s.add("rate_hz", static_cast<double>(in.period) / p_.diagnostics_period_s);
  in.period = 0;
  s.add("received", in.received);
  s.add("rejected", in.rejected.count);
  if (!in.rejected.detail.empty()) s.add("last_rejected", in.rejected.detail);
  if (in.received == 0)
    s.summary(DiagnosticLevel::Stale, std::string("no ") + what + " yet");
  else if (in.rejected.recent(node_.nowNs(), kRecentS))
    s.summary(DiagnosticLevel::Warn, in.rejected.detail);
  else
    s.summary(DiagnosticLevel::Ok, std::string(what) + " received");
}

void ControllerNode::reportLoop(DiagnosticStatusBuilder& s) {
  s.add("algorithm", strings_.algorithm);
  s.add("cycles", cycles_);
  s.add("cycles_on_points", cycles_on_points_);
  s.add("ticks_skipped", ticks_skipped_);
  s.add("status", std::string(control::toString(last_.status)));
  s.add("monitor", std::string(control::toString(last_monitor_.state)));
  s.add("monitor_reason", std::string(control::toString(last_monitor_.reason)));
  s.add("stopped_by_monitor", stopped_by_monitor_);
  s.add("slowed_by_monitor", slowed_by_monitor_);
  s.add("zero_no_path", zero_no_path_);
  s.add("zero_stale_odometry", zero_stale_odom_);
  s.add("cycles_disabled", cycles_disabled_);
  s.add("last_cycle_ms", last_cycle_ms_);
  s.add("max_cycle_ms", max_cycle_ms_);
  const bool disabled = have_enable_ && !enable_.enabled;
  if (disabled)
    s.summary(DiagnosticLevel::Ok, "disabled by the navigator");
  else if (last_monitor_.state == control::MonitorState::kStop && have_path_)
    s.summary(DiagnosticLevel::Warn,
              "stopped by the monitor: " + std::string(control::toString(last_monitor_.reason)));
  else
    s.summary(DiagnosticLevel::Ok, std::string(control::toString(last_.status)));
}

}  // namespace amr::controller_node
