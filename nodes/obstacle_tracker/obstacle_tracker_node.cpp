#include "obstacle_tracker_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "amr/geometry/angles.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"

namespace amr::obstacle_tracker_node {

namespace {

constexpr double kRecentS = 5.0;  // a problem this recent makes its status WARN

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

void addPrefixed(std::vector<std::string>& out, const std::vector<std::string>& errors,
                 const std::string& prefix) {
  for (const auto& e : errors)
    out.push_back(prefix + e);
}

costmap::LayeredCostmapParams windowParams(const ObstacleTrackerNode::Params& p) {
  costmap::LayeredCostmapParams w;
  w.resolution_m = p.resolution_m;
  w.width_m = p.width_m;
  w.height_m = p.height_m;
  w.rolling_window = true;
  w.track_unknown_space = true;  // the background model tells unknown from free
  return w;
}

template <class T, class F>
T configured(F&& make) {
  try {
    return make();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace

std::vector<std::string> ObstacleTrackerNode::Params::validate() const {
  std::vector<std::string> errors;
  if (global_frame.empty()) errors.emplace_back("global_frame must not be empty");
  if (robot_base_frame.empty()) errors.emplace_back("robot_base_frame must not be empty");
  if (!global_frame.empty() && global_frame == robot_base_frame)
    errors.emplace_back("global_frame and robot_base_frame must differ");
  if (points_topic.empty()) errors.emplace_back("points_topic must not be empty");
  addPrefixed(errors, windowParams(*this).validate(), "window.");
  constexpr double kMaxCells = 4e6;  // 100 m x 100 m at 0.05 m: far more than a local window
  if (resolution_m > 0.0 && (width_m / resolution_m) * (height_m / resolution_m) > kMaxCells)
    errors.emplace_back(
        "window.width_m x window.height_m at resolution_m is more than 4 million "
        "cells");
  addPrefixed(errors, window_layer.validate(), "window.");
  if (!std::isfinite(scan_time_s) || scan_time_s < 0.0 || scan_time_s > 1.0)
    errors.emplace_back("scan_time_s must be in [0, 1]");
  addPrefixed(errors, tracker.validate(), "");
  if (!std::isfinite(filter_timeout_s) || filter_timeout_s <= 0.0)
    errors.emplace_back("filter_timeout_s must be > 0");
  return errors;
}

void ObstacleTrackerNode::declareParams(params::Registry& r, Params& p) {
  r.declare("global_frame", p.global_frame,
            {.description = "the window's and the tracks' frame (odom: smooth, no jumps)"});
  r.declare("robot_base_frame", p.robot_base_frame,
            {.description = "the robot's frame: the window centres on it, its origin is where the "
                            "returns are seen from"});
  r.declare("points_topic", p.points_topic,
            {.description = "sensor_msgs/PointCloud2 with float32 x, y, z (scan fusion's "
                            "/scan_points in base_footprint)"});
  r.declare("scan_time_s", p.scan_time_s,
            {.description = "one lidar revolution: the window's time is the cloud's stamp (its "
                            "latest ray) minus half of it",
             .unit = "s",
             .min = 0.0,
             .max = 1.0});

  auto w = r.group("window");
  w.declare("resolution_m", p.resolution_m,
            {.description = "cell edge of the tracker's rolling window",
             .unit = "m",
             .min = 0.005,
             .max = 1.0});
  w.declare("width_m", p.width_m,
            {.description = "window along x (global_frame axes), centred on the robot",
             .unit = "m",
             .min = 0.1,
             .max = 100.0});
  w.declare("height_m", p.height_m,
            {.description = "the same along y", .unit = "m", .min = 0.1, .max = 100.0});
  w.declare("latest_cloud_only", p.latest_cloud_only,
            {.description = "the window holds the latest cloud only (persistent marks leave a "
                            "moving object's trail); false: marks stay until a ray clears them"});
  auto& op = p.window_layer;
  w.declare("obstacle_max_range_m", op.obstacle_max_range_m,
            {.description = "returns farther (planar) do not mark; keep it = raytrace_max_range_m "
                            ">= the half diagonal",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  w.declare("raytrace_max_range_m", op.raytrace_max_range_m,
            {.description = "clearing stops this far along a ray",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  w.declare("min_obstacle_height_m", op.min_obstacle_height_m,
            {.description = "returns lower (z in global_frame) neither mark nor clear",
             .unit = "m",
             .min = -10.0,
             .max = 10.0});
  w.declare("max_obstacle_height_m", op.max_obstacle_height_m,
            {.description = "returns higher neither mark nor clear",
             .unit = "m",
             .min = -10.0,
             .max = 10.0});

  auto b = r.group("background");
  auto& bp = p.tracker.background;
  b.declare("occupied_min_cost", bp.occupied_min_cost,
            {.description = "cost at or above which a cell is an obstacle (254: lethal only)",
             .min = 1.0,
             .max = 254.0});
  b.declare("fast_time_constant_s", bp.fast_time_constant_s,
            {.description = "the fast running average (the current frame)",
             .unit = "s",
             .min = 0.0,
             .max = 100.0});
  b.declare("slow_time_constant_s", bp.slow_time_constant_s,
            {.description = "the slow running average (the background)",
             .unit = "s",
             .min = 0.0,
             .max = 1000.0});
  b.declare("min_fast_occupancy", bp.min_fast_occupancy,
            {.description = "foreground: the fast model above this ...", .min = 0.0, .max = 1.0});
  b.declare(
      "max_slow_occupancy", bp.max_slow_occupancy,
      {.description = "... and the slow model (3 x 3 maximum) below this", .min = 0.0, .max = 1.0});
  b.declare("unknown_starts_as_background", bp.unknown_starts_as_background,
            {.description = "a cell unknown or outside the window in the previous frame starts "
                            "as background"});
  b.declare("morph_close_cells", bp.morph_close_cells,
            {.description = "closing radius joining fragments of one outline (0: none)",
             .unit = "cells",
             .min = 0.0,
             .max = 20.0});
  b.declare("background_radius_cells", bp.background_radius_cells,
            {.description = "foreground only where the slow model of every cell within this "
                            "radius says free (absorbs edge jitter and odometry drift)",
             .unit = "cells",
             .min = 0.0,
             .max = 20.0});
  b.declare("border_cells", bp.border_cells,
            {.description = "cells along the window's edge never foreground",
             .unit = "cells",
             .min = 0.0,
             .max = 100.0});
  b.declare("max_frame_gap_s", bp.max_frame_gap_s,
            {.description = "a longer gap between clouds restarts the models and the tracks",
             .unit = "s",
             .min = 0.0,
             .max = 100.0});

  auto bl = r.group("blobs");
  auto& lp = p.tracker.blobs;
  bl.declare("dilate_cells", lp.dilate_cells,
             {.description = "the mask is dilated before detection (a lidar outline is one cell "
                             "thick)",
              .unit = "cells",
              .min = 0.0,
              .max = 20.0});
  bl.declare("filter_by_area", lp.filter_by_area,
             {.description = "SimpleBlobDetector area filter"});
  bl.declare("min_area_m2", lp.min_area_m2,
             {.description = "of the dilated blob", .unit = "m^2", .min = 0.0, .max = 100.0});
  bl.declare("max_area_m2", lp.max_area_m2,
             {.description = "of the dilated blob", .unit = "m^2", .min = 0.0, .max = 100.0});
  bl.declare("filter_by_circularity", lp.filter_by_circularity,
             {.description = "4 pi area / perimeter^2 (disc 1, square 0.785)"});
  bl.declare("min_circularity", lp.min_circularity, {.min = 0.0, .max = 1.0});
  bl.declare("max_circularity", lp.max_circularity, {.min = 0.0, .max = 1.0});
  bl.declare("filter_by_convexity", lp.filter_by_convexity,
             {.description = "area / convex hull area"});
  bl.declare("min_convexity", lp.min_convexity, {.min = 0.0, .max = 1.0});
  bl.declare("max_convexity", lp.max_convexity, {.min = 0.0, .max = 1.0});
  bl.declare("filter_by_inertia", lp.filter_by_inertia,
             {.description = "minor / major axis of inertia (a face seen head-on is a line)"});
  bl.declare("min_inertia_ratio", lp.min_inertia_ratio, {.min = 0.0, .max = 1.0});
  bl.declare("max_inertia_ratio", lp.max_inertia_ratio, {.min = 0.0, .max = 1.0});
  bl.declare("max_depth_ratio", lp.max_depth_ratio,
             {.description = "a blob deeper along the line of sight than this times its width is "
                             "a wall at a grazing angle (0: no test)",
              .min = 0.0,
              .max = 100.0});
  bl.declare("min_distance_between_blobs_m", lp.min_distance_between_blobs_m,
             {.description = "closer centres are one blob", .unit = "m", .min = 0.0, .max = 10.0});
  bl.declare("max_radius_m", lp.max_radius_m,
             {.description = "a larger silhouette is not one obstacle",
              .unit = "m",
              .min = 0.0,
              .max = 10.0});

  auto t = r.group("tracks");
  auto& tp = p.tracker.tracks;
  auto f = t.group("filter");
  f.declare("acceleration_std_mps2", tp.filter.acceleration_std_mps2,
            {.description = "constant-velocity filter's white-noise acceleration",
             .unit = "m/s^2",
             .min = 0.0,
             .max = 100.0});
  f.declare("measurement_std_m", tp.filter.measurement_std_m,
            {.description = "one blob centre, each axis", .unit = "m", .min = 0.0, .max = 10.0});
  f.declare("initial_velocity_std_mps", tp.filter.initial_velocity_std_mps,
            {.description = "a new track's velocity is 0 +- this",
             .unit = "m/s",
             .min = 0.0,
             .max = 100.0});
  t.declare("gate_chi2", tp.gate_chi2,
            {.description = "association gate: squared Mahalanobis distance (2 dof; 9.21 is 99 %)",
             .min = 0.0,
             .max = 1000.0});
  t.declare("max_association_distance_m", tp.max_association_distance_m,
            {.description = "a detection farther from the prediction never updates the track",
             .unit = "m",
             .min = 0.0,
             .max = 10.0});
  t.declare("min_gate_radius_m", tp.min_gate_radius_m,
            {.description = "a detection this close to the prediction is always within the gate "
                            "(0: Mahalanobis only)",
             .unit = "m",
             .min = 0.0,
             .max = 10.0});
  t.declare("use_track_radius", tp.use_track_radius,
            {.description = "a confirmed track's narrower detection (partly hidden) is re-placed "
                            "with the track's radius"});
  t.declare("viewpoint_offset_m", tp.viewpoint_offset_m,
            {.description = "distance of the lidars from the robot's centre, which silhouettes "
                            "are measured from: a measurement at range d gets radius * "
                            "(offset / d)^2 more noise (0: off)",
             .unit = "m",
             .min = 0.0,
             .max = 10.0});
  t.declare("confirm_hits", tp.confirm_hits,
            {.description = "N: a track is confirmed (published) after N associated frames",
             .min = 1.0,
             .max = 1000.0});
  t.declare("max_misses", tp.max_misses,
            {.description = "M: a confirmed track is dropped after M frames in a row without a "
                            "detection",
             .min = 1.0,
             .max = 1000.0});
  t.declare("moving_speed_mps", tp.moving_speed_mps,
            {.description = "moving: confirmed and faster than this ...",
             .unit = "m/s",
             .min = 0.0,
             .max = 100.0});
  t.declare("moving_chi2", tp.moving_chi2,
            {.description = "... and v^T P_v^-1 v above this (2 dof; 9.21 is 99 %)",
             .min = 0.0,
             .max = 1000.0});
  t.declare("min_moving_displacement_m", tp.min_moving_displacement_m,
            {.description = "... and travelled farther than this plus 3 sigma of its position "
                            "since its birth (0: no test)",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  t.declare("radius_smoothing", tp.radius_smoothing,
            {.description = "weight of a new detection's radius", .min = 0.0, .max = 1.0});

  tf_ros::declareCloudFilterParams(r, p.filter_queue_size, p.filter_timeout_s);
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
}

ObstacleTrackerNode::ObstacleTrackerNode(Node& node, const Params& p)
    : node_(node),
      p_(p),
      listener_(node, buffer_),
      window_(configured<costmap::LayeredCostmap>(
          [&p] { return costmap::LayeredCostmap(windowParams(p)); })),
      layer_(configured<std::shared_ptr<costmap::ObstacleLayer>>(
          [&p] { return std::make_shared<costmap::ObstacleLayer>(p.window_layer); })),
      tracker_(configured<perception::ObstacleTracker>(
          [&p] { return perception::ObstacleTracker(p.tracker); })),
      diagnostics_(node, p.diagnostics_period_s, "obstacle_tracker") {
  window_.addLayer(layer_);
  tracks_pub_ = node.createPublisher(topics::kTrackedObstacles);
  clouds_ = std::make_unique<tf_ros::CloudIntake>(
      node, listener_,
      tf_ros::CloudIntakeParams{.topic = p.points_topic,
                                .target_frame = p.global_frame,
                                .robot_base_frame = p.robot_base_frame,
                                .queue_size = static_cast<std::size_t>(p.filter_queue_size),
                                .timeout_s = p.filter_timeout_s,
                                .recent_s = kRecentS},
      [this](const tf_ros::CloudInFrame& in) { onCloud(in); });
  node.onTimeJump([this](const TimeJump&) { onTimeJump(); });
  diagnostics_.add("input " + node.resolveTopic(p.points_topic),
                   [this](DiagnosticStatusBuilder& s) { reportInput(s); });
  diagnostics_.add("tracks " + node.resolveTopic(topics::kTrackedObstacles.name),
                   [this](DiagnosticStatusBuilder& s) { reportTracks(s); });
  node.log().info("{} -> {} in {}, window {} x {} m at {} m", node.resolveTopic(p.points_topic),
                  node.resolveTopic(topics::kTrackedObstacles.name), p.global_frame, p.width_m,
                  p.height_m, p.resolution_m);
}

void ObstacleTrackerNode::onCloud(const tf_ros::CloudInFrame& in) {
  const tf_ros::Cloud& cloud = in.cloud;
  // The filter delivers in stamp order, but it forgets after a clear: a stamp not after the last
  // one used would restart the tracker, so it is refused instead.
  if (last_stamp_ns_ && cloud.stamp_ns <= *last_stamp_ns_) {
    time_backwards_.note(node_.nowNs(), "stamp " + std::to_string(seconds(cloud.stamp_ns)) +
                                            " s after " + std::to_string(seconds(*last_stamp_ns_)) +
                                            " s");
    return;
  }
  last_stamp_ns_ = cloud.stamp_ns;
  ++clouds_used_;
  const auto started = std::chrono::steady_clock::now();
  const geometry::Transform3& T = in.sensor;
  const geometry::Transform3& B = in.robot_base;
  const geometry::Pose2 robot{B.translation.x(), B.translation.y(),
                              geometry::yawFromQuaternion(B.rotation)};
  observation_.clear();
  observation_.origin_m = T.translation.head<2>();
  observation_.points.reserve(cloud.points.size());
  for (const auto& q : cloud.points)
    observation_.points.push_back(T.apply(q.cast<double>()).cast<float>());
  if (p_.latest_cloud_only) layer_->reset();
  layer_->addObservation(observation_);
  window_.update(robot.x, robot.y);
  const std::int64_t window_ns =
      cloud.stamp_ns - static_cast<std::int64_t>(std::llround(0.5e9 * p_.scan_time_s));
  const std::vector<perception::Track> tracks =
      tracker_.update(window_.costmap(), robot, window_ns);
  last_update_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  max_update_ms_ = std::max(max_update_ms_, last_update_ms_);
  publish(tracks, window_ns);
}

void ObstacleTrackerNode::onTimeJump() {
  // /clock went back (a simulator restart, a bag loop): what the window and the tracks hold is
  // from another time line.
  clock_jumps_.note(node_.nowNs(),
                    "node clock went back to " + std::to_string(seconds(node_.nowNs())) + " s");
  tracker_.reset();
  layer_->reset();
  last_stamp_ns_.reset();
}

void ObstacleTrackerNode::publish(const std::vector<perception::Track>& tracks,
                                  std::int64_t stamp_ns) {
  toMsg(tracks, stamp_ns, p_.global_frame, obstacles_buffer_, out_msg_);
  tracks_pub_->publish(out_msg_);
  ++published_;
  last_tracks_ = tracks.size();
  last_moving_ = 0;
  for (const auto& t : tracks)
    last_moving_ += t.moving ? 1 : 0;
}

bool ObstacleTrackerNode::recent(const Problem& p) const {
  return p.recent(node_.nowNs(), kRecentS);
}

void ObstacleTrackerNode::reportInput(DiagnosticStatusBuilder& s) {
  const auto& c = layer_->counters();
  clouds_->report(s, p_.diagnostics_period_s);
  s.add("used", clouds_used_);
  s.add("dropped_time_backwards", time_backwards_.count);
  s.add("clock_jumps_back", clock_jumps_.count);
  s.add("points_marked", c.points_marked);
  s.add("points_out_of_range", c.points_out_of_range);
  s.add("points_out_of_band", c.points_out_of_band);
  s.add("points_outside_window", c.points_outside_map);
  if (!time_backwards_.detail.empty()) s.add("last_time_backwards", time_backwards_.detail);
  if (!clock_jumps_.detail.empty()) s.add("last_clock_jump", clock_jumps_.detail);
  if (recent(time_backwards_))
    s.mergeSummary(DiagnosticLevel::Warn, "time went back: " + time_backwards_.detail);
  if (recent(clock_jumps_))
    s.mergeSummary(DiagnosticLevel::Warn, "clock jumped back: tracks forgotten");
}

void ObstacleTrackerNode::reportTracks(DiagnosticStatusBuilder& s) {
  const auto& c = tracker_.counters();
  s.add("frame", p_.global_frame);
  s.add("frames", c.frames);
  s.add("invalid_frames", c.invalid_frames);
  s.add("restarts", c.restarts);
  s.add("detections", c.detections);
  s.add("tracks_created", c.tracks_created);
  s.add("tracks_confirmed", c.tracks_confirmed);
  s.add("tracks_dropped", c.tracks_dropped);
  s.add("tracks_live", static_cast<std::uint64_t>(tracker_.tracks().size()));
  s.add("published", published_);
  s.add("last_confirmed", static_cast<std::uint64_t>(last_tracks_));
  s.add("last_moving", static_cast<std::uint64_t>(last_moving_));
  s.add("last_update_ms", last_update_ms_);
  s.add("max_update_ms", max_update_ms_);
  if (published_ == 0)
    s.summary(DiagnosticLevel::Stale, "no cloud used yet");
  else
    s.summary(DiagnosticLevel::Ok, std::to_string(last_tracks_) + " tracks, " +
                                       std::to_string(last_moving_) + " moving");
}

}  // namespace amr::obstacle_tracker_node
