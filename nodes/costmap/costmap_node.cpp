#include "costmap_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "amr/costmap/footprint.hpp"
#include "amr/geometry/conversions.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::costmap_node {

namespace {

constexpr double kRecentS = 5.0;  // a problem this recent makes its status WARN
// Scans kept for the clouds still in the tf filter (scan fusion: 7 Hz, filter timeout 0.3 s).
constexpr std::size_t kScansKept = 4;

void addPrefixed(std::vector<std::string>& out, const std::vector<std::string>& errors,
                 const std::string& prefix) {
  for (const auto& e : errors)
    out.push_back(prefix + e);
}

std::string describe(const costmap::CellBox& b) {
  if (b.empty()) return "none";
  return std::to_string(b.width()) + "x" + std::to_string(b.height()) + " at (" +
         std::to_string(b.min_x) + ", " + std::to_string(b.min_y) + ")";
}

const topics::Topic<msg::OccupancyGrid>& costmapTopic(Instance i) {
  return i == Instance::kGlobal ? topics::kGlobalCostmap : topics::kLocalCostmap;
}
const topics::Topic<msg::OccupancyGridUpdate>& updatesTopic(Instance i) {
  return i == Instance::kGlobal ? topics::kGlobalCostmapUpdates : topics::kLocalCostmapUpdates;
}

}  // namespace

std::vector<std::string> CostmapNode::Params::validate() const {
  std::vector<std::string> errors;
  if (global_frame.empty()) errors.emplace_back("global_frame must not be empty");
  if (robot_base_frame.empty()) errors.emplace_back("robot_base_frame must not be empty");
  if (!global_frame.empty() && global_frame == robot_base_frame)
    errors.emplace_back("global_frame and robot_base_frame must differ");
  if (!(full_costmap_period_s >= 0.0)) errors.emplace_back("full_costmap_period_s must be >= 0");
  addPrefixed(errors, costmap.validate(), "");
  // A map's own size is bounded by its message; the configured one must be too.
  constexpr double kMaxCells = 25e6;
  if (costmap.resolution_m > 0.0 &&
      (costmap.width_m / costmap.resolution_m) * (costmap.height_m / costmap.resolution_m) >
          kMaxCells)
    errors.emplace_back("width_m x height_m at resolution_m is more than 25 million cells");
  if (!static_enabled && !obstacle_enabled)
    errors.emplace_back("static_layer.enabled or obstacle_layer.enabled is needed");
  if (static_enabled) {
    if (costmap.rolling_window)
      errors.emplace_back(
          "static_layer.enabled needs rolling_window false (a rolling window has no map)");
    if (map_topic.empty()) errors.emplace_back("static_layer.map_topic must not be empty");
    addPrefixed(errors, static_layer.validate(), "static_layer.");
  }
  if (obstacle_enabled) {
    if (points_topic.empty()) errors.emplace_back("obstacle_layer.points_topic must not be empty");
    addPrefixed(errors, obstacle_layer.validate(), "obstacle_layer.");
  }
  if (inflation_enabled) {
    addPrefixed(errors, inflation_layer.validate(), "inflation_layer.");
    addPrefixed(errors, tf_ros::footprintSourceErrors(footprint_source), "");
    if (!footprint_source.footprint.empty() && footprint_source.footprint.size() % 2 == 0)
      addPrefixed(errors,
                  costmap::validateFootprint(tf_ros::polygonFromXy(footprint_source.footprint)),
                  "footprint: ");
  }
  if (!std::isfinite(filter_timeout_s) || filter_timeout_s <= 0.0)
    errors.emplace_back("filter_timeout_s must be > 0");
  return errors;
}

void CostmapNode::declareParams(params::Registry& r, Params& p) {
  r.declareEnum("instance", p.instance,
                {{"global", Instance::kGlobal}, {"local", Instance::kLocal}},
                {.description = "publishes global_costmap/costmap and global_costmap/"
                                "costmap_updates, or local_costmap/..."});
  r.declare("global_frame", p.global_frame,
            {.description = "the costmap's frame (map for the global, odom for the local)"});
  r.declare("robot_base_frame", p.robot_base_frame,
            {.description = "the robot's frame: the rolling window centres on its origin"});
  auto& c = p.costmap;
  r.declare("resolution_m", c.resolution_m,
            {.description = "cell edge (a static map's own resolution replaces it)",
             .unit = "m",
             .min = 0.005,
             .max = 10.0});
  r.declare("width_m", c.width_m,
            {.description = "rolling window (or global costmap without a map) along x",
             .unit = "m",
             .min = 0.1,
             .max = 10000.0});
  r.declare("height_m", c.height_m,
            {.description = "the same along y", .unit = "m", .min = 0.1, .max = 10000.0});
  r.declare("origin_x_m", c.origin_x_m,
            {.description = "global costmap without a static map: corner of cell (0, 0)",
             .unit = "m",
             .min = -1e6,
             .max = 1e6});
  r.declare("origin_y_m", c.origin_y_m,
            {.description = "the same along y", .unit = "m", .min = -1e6, .max = 1e6});
  r.declare("rolling_window", c.rolling_window,
            {.description = "centred on the robot at every update, aligned with the frame's axes"});
  r.declare("track_unknown_space", c.track_unknown_space,
            {.description = "cells no layer knows are unknown (255) instead of free (0)"});

  auto s = r.group("static_layer");
  s.declare("enabled", p.static_enabled, {.description = "the static layer, from map_topic"});
  s.declare("map_topic", p.map_topic,
            {.description = "nav_msgs/OccupancyGrid, latched; its frame must be global_frame"});
  s.declare("lethal_threshold", p.static_layer.lethal_threshold,
            {.description = "occupancy at and above which a cell is lethal", .min = 1, .max = 100});
  s.declare("track_unknown_space", p.static_layer.track_unknown_space,
            {.description = "unknown map cells (-1) stay unknown (255); false: free"});
  s.declare("trinary_costmap", p.static_layer.trinary_costmap,
            {.description = "free / lethal / unknown only; false: occupancy scaled to costs"});
  s.declare("use_maximum", p.static_layer.use_maximum,
            {.description = "take the maximum with the master instead of overwriting it"});

  auto o = r.group("obstacle_layer");
  auto& op = p.obstacle_layer;
  o.declare("enabled", p.obstacle_enabled,
            {.description = "the obstacle layer, from points_topic (marks returns, clears by ray "
                            "tracing from the cloud frame's origin)"});
  o.declare("points_topic", p.points_topic,
            {.description = "sensor_msgs/PointCloud2 with float32 x, y, z (scan fusion's "
                            "/scan_points in base_footprint)"});
  o.declare("free_space_scan_topic", p.free_space_scan_topic,
            {.description = "sensor_msgs/LaserScan (scan fusion's /scan, the cloud's frame and "
                            "stamp) whose +inf bins clear up to raytrace_max_range_m; empty: "
                            "off (only rays to returns clear)"});
  o.declare("obstacle_min_range_m", op.obstacle_min_range_m,
            {.description = "returns nearer (planar) do not mark",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  o.declare("obstacle_max_range_m", op.obstacle_max_range_m,
            {.description = "returns farther (planar) do not mark",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  o.declare("raytrace_min_range_m", op.raytrace_min_range_m,
            {.description = "clearing starts this far along a ray",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  o.declare("raytrace_max_range_m", op.raytrace_max_range_m,
            {.description = "clearing stops this far along a ray",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  o.declare("min_obstacle_height_m", op.min_obstacle_height_m,
            {.description = "returns lower (z in global_frame) neither mark nor clear",
             .unit = "m",
             .min = -10.0,
             .max = 10.0});
  o.declare("max_obstacle_height_m", op.max_obstacle_height_m,
            {.description = "returns higher neither mark nor clear",
             .unit = "m",
             .min = -10.0,
             .max = 10.0});
  o.declare("track_unknown_space", op.track_unknown_space,
            {.description = "cells never seen are unknown in the layer instead of free"});
  o.declareEnum("combination_method", op.combination_method,
                {{"max", costmap::CombinationMethod::kMax},
                 {"overwrite", costmap::CombinationMethod::kOverwrite}},
                {.description = "max: the maximum with the layers below; overwrite: replaces "
                                "them where the layer knows the cell"});

  auto in = r.group("inflation_layer");
  auto& ip = p.inflation_layer;
  in.declare("enabled", p.inflation_enabled,
             {.description = "the inflation layer, from the robot's footprint"});
  in.declare("inflation_radius_m", ip.inflation_radius_m,
             {.description = "costs fall to 0 this far from a lethal cell",
              .unit = "m",
              .min = 0.0,
              .max = 50.0});
  in.declare("cost_scaling_factor", ip.cost_scaling_factor,
             {.description = "rate of the exponential decay (costmap_2d)",
              .unit = "1/m",
              .min = 0.0,
              .max = 1000.0});
  in.declare("inflate_unknown", ip.inflate_unknown,
             {.description = "unknown cells take any inflated cost"});
  in.declare("inflate_around_unknown", ip.inflate_around_unknown,
             {.description = "unknown cells are inflated like lethal ones"});

  tf_ros::declareFootprintParams(r, p.footprint_source);
  r.declare("always_send_full_costmap", p.always_send_full_costmap,
            {.description = "publish the whole costmap at every change instead of updates"});
  r.declare("full_costmap_period_s", p.full_costmap_period_s,
            {.description = "after updates, the whole (latched) costmap again this often, so a "
                            "late subscriber starts from a recent one; 0: only when the geometry "
                            "changes",
             .unit = "s",
             .min = 0.0,
             .max = 3600.0});
  tf_ros::declareCloudFilterParams(r, p.filter_queue_size, p.filter_timeout_s);
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
}

CostmapNode::CostmapNode(Node& node, const Params& p)
    : node_(node),
      p_(p),
      listener_(node, buffer_),
      costmap_([&p] {
        try {
          return costmap::LayeredCostmap(p.costmap);
        } catch (const std::invalid_argument& e) {
          throw ConfigError(e.what());
        }
      }()),
      diagnostics_(node, p.diagnostics_period_s, "costmap") {
  try {
    if (p.static_enabled) {
      static_layer_ = std::make_shared<costmap::StaticLayer>(p.static_layer);
      costmap_.addLayer(static_layer_);
    }
    if (p.obstacle_enabled) {
      obstacle_layer_ = std::make_shared<costmap::ObstacleLayer>(p.obstacle_layer);
      costmap_.addLayer(obstacle_layer_);
    }
    if (p.inflation_enabled) {
      inflation_layer_ = std::make_shared<costmap::InflationLayer>(
          p.inflation_layer, tf_ros::loadFootprint(p.footprint_source, AMR_SOURCE_DIR));
      costmap_.addLayer(inflation_layer_);
    }
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  costmap_pub_ = node.createPublisher(costmapTopic(p.instance));
  updates_pub_ = node.createPublisher(updatesTopic(p.instance));
  if (p.full_costmap_period_s > 0.0 && !p.always_send_full_costmap) {
    node.createTimer(std::chrono::duration_cast<Duration>(
                         std::chrono::duration<double>(p.full_costmap_period_s)),
                     [this] { republishFull(); });
  }

  if (static_layer_) {
    map_sub_ = node.createSubscription<msg::OccupancyGrid>(
        p.map_topic, topics::kMap.qos.reader,
        [this](const msg::OccupancyGrid& m, const dds::SampleInfo&) { onMap(m); });
    diagnostics_.add("static layer " + node.resolveTopic(p.map_topic),
                     [this](DiagnosticStatusBuilder& s) { reportMap(s); });
  }
  if (obstacle_layer_) {
    clouds_ = std::make_unique<tf_ros::CloudIntake>(
        node, listener_,
        tf_ros::CloudIntakeParams{.topic = p.points_topic,
                                  .target_frame = p.global_frame,
                                  .robot_base_frame = p.robot_base_frame,
                                  .queue_size = static_cast<std::size_t>(p.filter_queue_size),
                                  .timeout_s = p.filter_timeout_s,
                                  .recent_s = kRecentS},
        [this](const tf_ros::CloudInFrame& in) { onCloud(in); });
    if (!p.free_space_scan_topic.empty()) {
      scans_.resize(kScansKept);
      scan_sub_ = node.createSubscription<msg::LaserScan>(
          p.free_space_scan_topic, topics::kScan.qos.reader,
          [this](const msg::LaserScan& m, const dds::SampleInfo&) { onScan(m); });
    }
    diagnostics_.add("obstacle layer " + node.resolveTopic(p.points_topic),
                     [this](DiagnosticStatusBuilder& s) { reportObservations(s); });
    if (p.instance == Instance::kLocal) {
      clear_sub_ = node.createSubscription(
          topics::kLocalCostmapClear,
          [this](const msg::ClearCostmap& m, const dds::SampleInfo&) { onClear(m); });
    }
  }
  diagnostics_.add("output " + node.resolveTopic(costmapTopic(p.instance).name),
                   [this](DiagnosticStatusBuilder& s) { reportCostmap(s); });
  if (inflation_layer_) {
    node.log().info("footprint: inscribed radius {} m, circumscribed {} m",
                    inflation_layer_->radii().inscribed_m,
                    inflation_layer_->radii().circumscribed_m);
  }
}

void CostmapNode::onCloud(const tf_ros::CloudInFrame& in) {
  robot_xy_ = {in.robot_base.translation.x(), in.robot_base.translation.y()};
  if (static_layer_ && !static_layer_->hasMap()) {
    ++waiting_for_map_;  // the geometry comes with the map; marks before it would be lost
    return;
  }
  ++clouds_used_;
  const geometry::Transform3& T = in.sensor;
  observation_.clear();
  observation_.origin_m = T.translation.head<2>();
  observation_.points.reserve(in.cloud.points.size());
  for (const auto& q : in.cloud.points)
    observation_.points.push_back(T.apply(q.cast<double>()).cast<float>());
  if (!scans_.empty()) addFreeRays(in);
  obstacle_layer_->addObservation(observation_);
  runUpdate(in.cloud.stamp_ns, robot_xy_->first, robot_xy_->second);
}

void CostmapNode::onScan(const msg::LaserScan& m) {
  ++scans_received_;
  tf_ros::fromMsg(m, scans_[next_scan_]);
  next_scan_ = (next_scan_ + 1) % scans_.size();
}

void CostmapNode::addFreeRays(const tf_ros::CloudInFrame& in) {
  const auto scan = std::find_if(scans_.begin(), scans_.end(), [&](const auto& s) {
    return s.stamp_ns == in.cloud.stamp_ns && !s.ranges_m.empty();
  });
  if (scan == scans_.end()) {
    ++clouds_without_scan_;
    return;
  }
  if (scan->frame_id != in.cloud.frame_id) {
    scan_frame_mismatch_.note(
        node_.nowNs(), "scan in '" + scan->frame_id + "', cloud in '" + in.cloud.frame_id + "'");
    return;
  }
  ++clouds_with_scan_;
  // Returns come from the cloud; the scan adds only its free rays (appendScan's points go).
  free_space_.clear();
  costmap::appendScan(*scan, geometry::toPose2(in.sensor), 0.0, free_space_);
  observation_.free_rays.insert(observation_.free_rays.end(), free_space_.free_rays.begin(),
                                free_space_.free_rays.end());
}

void CostmapNode::onMap(const msg::OccupancyGrid& m) {
  ++maps_received_;
  const std::int64_t now = node_.nowNs();
  fromMsg(m, map_in_);
  if (map_in_.frame_id != p_.global_frame) {
    map_rejected_.note(now, "frame '" + map_in_.frame_id + "', not '" + p_.global_frame + "'");
    return;
  }
  const costmap::MapStatus status = static_layer_->setMap(map_in_.grid);
  if (status != costmap::MapStatus::kAccepted) {
    std::string why = std::string(costmap::toString(status));
    for (const auto& e : map_in_.grid.validate())
      why += ": " + e;
    map_rejected_.note(now, why);
    return;
  }
  ++maps_accepted_;
  node_.log().info("map {} x {} cells at {} m", map_in_.grid.width, map_in_.grid.height,
                   map_in_.grid.resolution_m);
  const auto xy = robot_xy_.value_or(std::pair{0.0, 0.0});
  runUpdate(now, xy.first, xy.second);
}

void CostmapNode::onClear(const msg::ClearCostmap& m) {
  ++clears_;
  node_.log().info("obstacle layer cleared (asked by '{}')", dds::view(m.requester));
  obstacle_layer_->reset();
  if (!robot_xy_) return;  // no cycle yet: nothing was published that the clear would change
  runUpdate(node_.nowNs(), robot_xy_->first, robot_xy_->second);
}

void CostmapNode::runUpdate(std::int64_t stamp_ns, double robot_x_m, double robot_y_m) {
  last_stamp_ns_ = stamp_ns;
  const costmap::UpdateResult r = costmap_.update(robot_x_m, robot_y_m);
  if (r.geometry_changed || (p_.always_send_full_costmap && !r.changed.empty())) {
    publishFull(stamp_ns);
  } else if (!r.changed.empty()) {
    publishUpdate(stamp_ns, r.changed);
  } else {
    ++unchanged_cycles_;
  }
}

void CostmapNode::publishFull(std::int64_t stamp_ns) {
  grid_ = costmap::toOccupancyGrid(costmap_.costmap());
  toMsg(grid_, stamp_ns, p_.global_frame, grid_msg_);
  costmap_pub_->publish(grid_msg_);
  ++full_published_;
  updates_since_full_ = false;
  last_box_ = costmap_.costmap().fullBox();
}

void CostmapNode::publishUpdate(std::int64_t stamp_ns, const costmap::CellBox& box) {
  costmap::toOccupancyGridUpdate(costmap_.costmap(), box, update_);
  toMsg(update_, stamp_ns, p_.global_frame, update_msg_);
  updates_pub_->publish(update_msg_);
  ++updates_published_;
  updates_since_full_ = true;
  last_box_ = box;
}

void CostmapNode::republishFull() {
  if (!updates_since_full_) return;
  ++full_republished_;
  publishFull(last_stamp_ns_);  // the costmap as of the last cycle
}

bool CostmapNode::recent(const Problem& p) const {
  return p.recent(node_.nowNs(), kRecentS);
}

void CostmapNode::reportMap(DiagnosticStatusBuilder& s) {
  s.add("received", maps_received_);
  s.add("accepted", maps_accepted_);
  s.add("rejected", map_rejected_.count);
  if (!map_rejected_.detail.empty()) s.add("last_rejection", map_rejected_.detail);
  if (static_layer_->hasMap()) {
    const auto& g = costmap_.costmap().geometry();
    s.add("size", std::to_string(g.width) + "x" + std::to_string(g.height));
    s.add("resolution_m", g.resolution_m);
  }
  if (!static_layer_->hasMap()) {
    s.summary(map_rejected_.count > 0 ? DiagnosticLevel::Error : DiagnosticLevel::Stale,
              map_rejected_.count > 0 ? "no usable map: " + map_rejected_.detail
                                      : "waiting for " + node_.resolveTopic(p_.map_topic));
  } else if (recent(map_rejected_)) {
    s.summary(DiagnosticLevel::Warn, "map rejected: " + map_rejected_.detail);
  } else {
    s.summary(DiagnosticLevel::Ok, "ok");
  }
}

void CostmapNode::reportObservations(DiagnosticStatusBuilder& s) {
  const auto& c = obstacle_layer_->counters();
  clouds_->report(s, p_.diagnostics_period_s);
  s.add("used", clouds_used_);
  s.add("dropped_waiting_for_map", waiting_for_map_);
  if (!scans_.empty()) {
    s.add("free_space_scans_received", scans_received_);
    s.add("clouds_with_free_space", clouds_with_scan_);
    s.add("clouds_without_free_space", clouds_without_scan_);
    s.add("free_space_frame_mismatch", scan_frame_mismatch_.count);
    if (recent(scan_frame_mismatch_))
      s.mergeSummary(DiagnosticLevel::Warn, "free space scan: " + scan_frame_mismatch_.detail);
  }
  s.add("points_marked", c.points_marked);
  s.add("points_out_of_range", c.points_out_of_range);
  s.add("points_out_of_band", c.points_out_of_band);
  s.add("points_outside_map", c.points_outside_map);
  if (clear_sub_) s.add("clears", clears_);
  if (static_layer_ && !static_layer_->hasMap())
    s.mergeSummary(DiagnosticLevel::Warn, "waiting for the map");
}

void CostmapNode::reportCostmap(DiagnosticStatusBuilder& s) {
  const auto& g = costmap_.costmap().geometry();
  s.add("frame", p_.global_frame);
  s.add("cycles", costmap_.cycles());
  s.add("full_published", full_published_);
  s.add("updates_published", updates_published_);
  s.add("full_republished", full_republished_);
  s.add("unchanged_cycles", unchanged_cycles_);
  s.add("last_box", describe(last_box_));
  s.add("size", std::to_string(g.width) + "x" + std::to_string(g.height));
  s.add("origin_x_m", g.origin_x_m);
  s.add("origin_y_m", g.origin_y_m);
  s.add("resolution_m", g.resolution_m);
  if (inflation_layer_) {
    s.add("inscribed_radius_m", inflation_layer_->radii().inscribed_m);
    s.add("circumscribed_radius_m", inflation_layer_->radii().circumscribed_m);
  }
  if (full_published_ == 0)
    s.summary(DiagnosticLevel::Stale, "no costmap yet");
  else
    s.summary(DiagnosticLevel::Ok, "ok");
}

}  // namespace amr::costmap_node
