#include "amr/harness/navigation_stack.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "amr/geometry/conversions.hpp"
#include "amr/harness/odom_fusion_stage.hpp"
#include "amr/robot_model/blocked_sectors.hpp"
#include "amr/robot_model/footprint.hpp"

namespace amr::harness {

namespace {

using geometry::Pose2;
using Vec2 = Eigen::Vector2d;
using Quad = std::array<Vec2, 4>;

constexpr double kInf = std::numeric_limits<double>::infinity();

void addPrefixed(std::vector<std::string>& out, const std::vector<std::string>& errors,
                 const std::string& prefix) {
  for (const auto& e : errors)
    out.push_back(prefix + e);
}

double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

// Separating axis test of two convex quadrilaterals (edge normals of both).
bool overlaps(const Quad& a, const Quad& b) {
  for (const Quad* q : {&a, &b}) {
    for (std::size_t i = 0; i < 4; ++i) {
      const Vec2 e = (*q)[(i + 1) % 4] - (*q)[i];
      const Vec2 n(-e.y(), e.x());
      double a_lo = kInf;
      double a_hi = -kInf;
      double b_lo = kInf;
      double b_hi = -kInf;
      for (std::size_t k = 0; k < 4; ++k) {
        a_lo = std::min(a_lo, n.dot(a[k]));
        a_hi = std::max(a_hi, n.dot(a[k]));
        b_lo = std::min(b_lo, n.dot(b[k]));
        b_hi = std::max(b_hi, n.dot(b[k]));
      }
      if (a_hi < b_lo || b_hi < a_lo) return false;
    }
  }
  return true;
}

double quadDistance(const Quad& a, const Quad& b) {
  if (overlaps(a, b)) return 0.0;
  double d = kInf;
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t k = 0; k < 4; ++k) {
      d = std::min(d, pointSegmentDistance(a[i], b[k], b[(k + 1) % 4]));
      d = std::min(d, pointSegmentDistance(b[i], a[k], a[(k + 1) % 4]));
    }
  }
  return d;
}

Quad rectangle(const Pose2& pose, double half_x, double half_y) {
  const Eigen::Matrix2d r = pose.rotation();
  const Vec2 t = pose.translation();
  return {t + r * Vec2(-half_x, -half_y), t + r * Vec2(half_x, -half_y),
          t + r * Vec2(half_x, half_y), t + r * Vec2(-half_x, half_y)};
}

// Circle (centre in the rectangle's frame) to the rectangle: 0 inside.
double circleDistance(const Pose2& rect_pose, double half_x, double half_y, const Vec2& centre,
                      double radius) {
  const Vec2 local = rect_pose.inverse().rotation() * (centre - rect_pose.translation());
  const double qx = std::max(std::abs(local.x()) - half_x, 0.0);
  const double qy = std::max(std::abs(local.y()) - half_y, 0.0);
  return std::max(std::hypot(qx, qy) - radius, 0.0);
}

Pose2 pose2(const tf::StampedTransform& t) {
  return geometry::toPose2(t.transform);
}

// The costmap as amr_planner receives it: through nav_msgs/OccupancyGrid values.
void translateCosts(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out) {
  out.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i)
    out[i] = planning::costFromOccupancyValue(costmap::toOccupancyValue(in[i]));
}

}  // namespace

std::vector<std::string> NavigationStackConfig::validate() const {
  std::vector<std::string> errors;
  addPrefixed(errors, odom_fusion.validate(), "odom_fusion.");
  addPrefixed(errors, localizer.validate(), "localizer.");
  addPrefixed(errors, global_costmap.validate(), "global_costmap.");
  addPrefixed(errors, static_layer.validate(), "static_layer.");
  addPrefixed(errors, global_obstacles.validate(), "global_obstacles.");
  addPrefixed(errors, global_inflation.validate(), "global_inflation.");
  addPrefixed(errors, planner.validate(), "planner.");
  addPrefixed(errors, tracker_window.validate(), "tracker_window.");
  addPrefixed(errors, tracker_window_layer.validate(), "tracker_window_layer.");
  addPrefixed(errors, tracker.validate(), "tracker.");
  addPrefixed(errors, controller.validate(), "controller.");
  addPrefixed(errors, monitor.validate(), "monitor.");
  if (!(transform_tolerance_s >= 0.0)) errors.emplace_back("transform_tolerance_s must be >= 0");
  if (!(initial_std_xy_m >= 0.0) || !(initial_std_yaw_rad >= 0.0))
    errors.emplace_back("initial_std_xy_m and initial_std_yaw_rad must be >= 0");
  if (!(tracker_scan_time_s >= 0.0 && tracker_scan_time_s <= 1.0))
    errors.emplace_back("tracker_scan_time_s must be in [0, 1]");
  if (!(controller_rate_hz > 0.0)) errors.emplace_back("controller_rate_hz must be > 0");
  if (!(odom_timeout_s > 0.0)) errors.emplace_back("odom_timeout_s must be > 0");
  return errors;
}

NavigationStackConfig shippedNavigationConfig() {
  NavigationStackConfig c;
  // config/params/odom_fusion.yaml: every key equals the libs/fusion default.
  c.odom_fusion = fusion::OdomFusionParams{};

  // config/params/scan_fusion.yaml (lidars from the URDF at construction; depth cameras off).
  c.scan_fusion.base_frame = "base_footprint";
  c.scan_fusion.odom_frame = "odom";
  c.scan_fusion.bin_size_rad = 0.017453292519943295;
  c.scan_fusion.output_range_max_m = 12.0;
  c.scan_fusion.max_age_s = 0.5;
  c.scan_fusion.deskew = true;
  c.scan_fusion.max_extrapolation_s = 0.03;
  c.scan_fusion.depth_decimation = 2;
  c.scan_fusion.depth_min_height_m = 0.03;
  c.scan_fusion.depth_max_height_m = 1.0;
  c.scan_fusion.camera_frames.clear();

  // config/params/mapping.yaml (localization mode; the filter's keys are the library defaults).
  c.transform_tolerance_s = 0.5;
  c.initial_std_xy_m = 0.25;
  c.initial_std_yaw_rad = 0.26;

  // config/params/global_costmap.yaml.
  c.global_costmap.rolling_window = false;
  c.global_costmap.resolution_m = 0.05;
  c.global_costmap.track_unknown_space = true;
  c.static_layer.lethal_threshold = 100;
  c.static_layer.track_unknown_space = true;
  c.static_layer.trinary_costmap = true;
  c.global_obstacles.obstacle_max_range_m = 2.5;
  c.global_obstacles.raytrace_max_range_m = 3.0;
  c.global_obstacles.min_obstacle_height_m = 0.0;
  c.global_obstacles.max_obstacle_height_m = 2.0;
  c.global_obstacles.combination_method = costmap::CombinationMethod::kMax;
  c.global_inflation.inflation_radius_m = 0.55;
  c.global_inflation.cost_scaling_factor = 3.0;

  // config/params/planner.yaml.
  c.planner.algorithm = planning::Algorithm::kDStarLite;
  c.planner.planner.cost_weight = 3.0;
  c.planner.planner.allow_unknown = false;
  c.planner.max_rate_hz = 10.0;
  c.planner.full_replan_period_s = 5.0;
  c.planner.goal_tolerance_m = 0.25;
  c.planner.switch_margin_ratio = 0.1;
  c.planner.smoothing = true;

  // config/params/obstacle_tracker.yaml (the tracker's own keys equal the libs/perception
  // defaults).
  c.tracker_window.resolution_m = 0.05;
  c.tracker_window.width_m = 12.0;
  c.tracker_window.height_m = 12.0;
  c.tracker_window.rolling_window = true;
  c.tracker_window.track_unknown_space = true;
  c.tracker_window_layer.obstacle_max_range_m = 6.0;
  c.tracker_window_layer.raytrace_max_range_m = 6.0;
  c.tracker_window_layer.min_obstacle_height_m = 0.0;
  c.tracker_window_layer.max_obstacle_height_m = 2.0;
  c.tracker_window_layer.track_unknown_space = true;
  c.tracker_latest_cloud_only = true;
  c.tracker_scan_time_s = 0.143;
  c.tracker = perception::ObstacleTrackerParams{};

  // config/params/controller.yaml: rate_hz and odom_timeout_s are the node's; its controller and
  // monitor keys equal the libs/control defaults (the drift test reads each one), which move
  // together with the file while the controller is tuned.
  c.controller.algorithm = control::Algorithm::kDapf;
  c.controller_rate_hz = 20.0;
  c.odom_timeout_s = 0.5;
  c.controller.common = control::ControllerParams{};
  c.controller.dapf = control::DapfParams{};
  c.monitor = control::CollisionMonitorParams{};
  return c;
}

HarnessConfig navigationHarnessConfig(const std::filesystem::path& scenario_file,
                                      std::uint64_t seed) {
  HarnessConfig c;
  c.scenario_file = scenario_file;
  c.seed = seed;
  c.wheel_odom_tf = false;
  c.world.camera.enabled = false;
  // As the simulator node of the graph (config/params/demo.yaml; test
  // NavigationConfig.MirrorsTheShippedParameterFiles): a base brakes harder than it accelerates.
  c.world.body.max_linear_decel_mps2 = 2.0;
  return c;
}

// ---------------------------------------------------------------------------------------------

ClearanceMeter::ClearanceMeter(const maps::OccupancyGrid& map, double half_length_m,
                               double half_width_m, double robot_height_m, double cap_m)
    : half_length_m_(half_length_m),
      half_width_m_(half_width_m),
      robot_height_m_(robot_height_m),
      cap_m_(cap_m),
      resolution_m_(map.resolution_m),
      origin_x_m_(map.origin.x),
      origin_y_m_(map.origin.y) {
  if (map.origin.yaw != 0.0)
    throw std::invalid_argument("ClearanceMeter: the map's origin yaw must be 0");
  const double w = static_cast<double>(map.width) * map.resolution_m;
  const double h = static_cast<double>(map.height) * map.resolution_m;
  buckets_x_ = static_cast<std::int64_t>(std::ceil(w)) + 1;
  buckets_y_ = static_cast<std::int64_t>(std::ceil(h)) + 1;
  buckets_.resize(static_cast<std::size_t>(buckets_x_ * buckets_y_));
  const auto occupied = [&map](std::int64_t x, std::int64_t y) {
    return !map.inBounds(x, y) ||
           map.data[static_cast<std::size_t>(y) * map.width + static_cast<std::size_t>(x)] >= 50;
  };
  for (std::int64_t y = 0; y < static_cast<std::int64_t>(map.height); ++y) {
    for (std::int64_t x = 0; x < static_cast<std::int64_t>(map.width); ++x) {
      if (!occupied(x, y)) continue;
      if (occupied(x + 1, y) && occupied(x - 1, y) && occupied(x, y + 1) && occupied(x, y - 1))
        continue;  // interior: a boundary cell is always nearer
      const Vec2 centre(origin_x_m_ + (static_cast<double>(x) + 0.5) * resolution_m_,
                        origin_y_m_ + (static_cast<double>(y) + 0.5) * resolution_m_);
      const auto bx = static_cast<std::int64_t>((centre.x() - origin_x_m_));
      const auto by = static_cast<std::int64_t>((centre.y() - origin_y_m_));
      buckets_[static_cast<std::size_t>(by * buckets_x_ + bx)].push_back(centre);
    }
  }
}

double ClearanceMeter::clearance(const geometry::Pose2& pose,
                                 std::span<const simulation::ObstacleTruth> obstacles) const {
  double best = cap_m_;
  const Quad robot = rectangle(pose, half_length_m_, half_width_m_);
  const double reach = std::hypot(half_length_m_, half_width_m_);
  for (const auto& o : obstacles) {
    if (o.shape.z_min_m >= robot_height_m_) continue;  // an overhang the robot drives under
    const Vec2 c(o.pose.x, o.pose.y);
    if ((c - pose.translation()).norm() - reach - o.shape.boundingRadius() >= best) continue;
    const double d =
        o.shape.kind == simulation::ShapeKind::kBox
            ? quadDistance(robot, rectangle(o.pose, 0.5 * o.shape.size_x_m, 0.5 * o.shape.size_y_m))
            : circleDistance(pose, half_length_m_, half_width_m_, c, o.shape.radius_m);
    best = std::min(best, d);
  }
  // Cells: buckets within reach + best (+ a cell diagonal) of the robot's centre.
  const double half_cell = 0.5 * resolution_m_;
  const double r = reach + best + resolution_m_;
  const auto lo_x =
      std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(pose.x - r - origin_x_m_)));
  const auto hi_x = std::min<std::int64_t>(
      buckets_x_ - 1, static_cast<std::int64_t>(std::floor(pose.x + r - origin_x_m_)));
  const auto lo_y =
      std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(pose.y - r - origin_y_m_)));
  const auto hi_y = std::min<std::int64_t>(
      buckets_y_ - 1, static_cast<std::int64_t>(std::floor(pose.y + r - origin_y_m_)));
  for (std::int64_t by = lo_y; by <= hi_y; ++by) {
    for (std::int64_t bx = lo_x; bx <= hi_x; ++bx) {
      for (const Vec2& c : buckets_[static_cast<std::size_t>(by * buckets_x_ + bx)]) {
        if ((c - pose.translation()).norm() - reach - 0.75 * resolution_m_ >= best) continue;
        const Quad cell = {c + Vec2(-half_cell, -half_cell), c + Vec2(half_cell, -half_cell),
                           c + Vec2(half_cell, half_cell), c + Vec2(-half_cell, half_cell)};
        best = std::min(best, quadDistance(robot, cell));
      }
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------

class NavigationStack::Impl : public Stage {
 public:
  Impl(Harness& h, NavigationStackConfig config);
  std::string_view name() const override { return "navigation"; }
  void onStep(const StepOutput& out, Harness& h) override;

  planning::GoalCheck setGoal(const Pose2& goal);
  geometry::Twist2 command() const { return command_; }

  NavigationStackConfig config_;
  std::shared_ptr<OdomFusionStage> odom_;
  fusion::ScanMerger merger_;
  localization::MonteCarloLocalizer localizer_;
  std::optional<Pose2> map_to_odom_;
  costmap::LayeredCostmap global_;
  std::shared_ptr<costmap::StaticLayer> static_layer_;
  std::shared_ptr<costmap::ObstacleLayer> global_obstacles_;
  planning::GlobalPlanner planner_;
  costmap::LayeredCostmap window_;
  std::shared_ptr<costmap::ObstacleLayer> window_layer_;
  perception::ObstacleTracker tracker_;
  std::unique_ptr<control::Controller> controller_;
  control::CollisionMonitor monitor_;
  ClearanceMeter clearance_;

  RunResult result_;
  control::ControlOutput last_control_;
  geometry::Twist2 command_;

 private:
  void onMerged(Harness& h);
  void planTick(Harness& h);
  void controlTick(Harness& h);

  fusion::MergeOutput merged_;
  costmap::Observation observation_;
  costmap::Observation free_space_;
  std::vector<std::uint8_t> box_;
  std::vector<std::uint8_t> box_translated_;
  std::vector<Pose2> path_odom_;
  Pose2 path_odom_from_map_;  // the odom <- map path_odom_ was put into odom with
  std::vector<Vec2> points_odom_;
  std::vector<Vec2> points_body_;
  std::int64_t points_stamp_ns_ = 0;
  bool have_points_ = false;
  bool have_path_ = false;
  std::deque<std::pair<std::int64_t, Pose2>> truth_;  // per step, the last seconds
  std::int64_t next_plan_ns_ = 0;
  std::int64_t next_control_ns_ = 0;
  std::int64_t plan_period_ns_ = 0;
  std::int64_t control_period_ns_ = 0;
  std::int64_t last_tracker_ns_ = 0;
  control::ControlStatus last_status_ = control::ControlStatus::kNoPath;
  std::int64_t next_trace_ns_ = 0;
  std::vector<perception::Track> tracks_;
  std::vector<control::MovingDisc> tracks_body_;
  bool halted_ = true;
};

namespace {

NavigationStackConfig validatedConfig(NavigationStackConfig c, const Harness& h) {
  if (h.config().wheel_odom_tf)
    throw std::invalid_argument(
        "NavigationStack: the harness must not publish wheel odometry tf (wheel_odom_tf false)");
  // As the nodes: the lidars and the footprint from the URDF.
  c.scan_fusion.lidars.clear();
  for (const auto& l : h.world().robot().lidars) {
    const auto mount = h.robotModel().fixedTransform("base_link", l.frame_id);
    if (!mount) throw std::invalid_argument("NavigationStack: no URDF mount for " + l.frame_id);
    c.scan_fusion.lidars.push_back(
        {l.frame_id, robot_model::lidarBlockedSectors(h.robotModel(), *mount)});
  }
  const std::vector<Vec2> footprint = robot_model::footprintPolygon(h.robotModel());
  c.controller.common.footprint = footprint;
  c.monitor.footprint = footprint;
  c.localizer.seed = h.config().seed.value_or(h.world().scenario().seed);
  if (const auto errors = c.validate(); !errors.empty()) {
    std::string text = "invalid navigation stack config:";
    for (const auto& e : errors)
      text += " " + e + ";";
    throw std::invalid_argument(text);
  }
  return c;
}

}  // namespace

NavigationStack::Impl::Impl(Harness& h, NavigationStackConfig config)
    : config_(validatedConfig(std::move(config), h)),
      odom_(std::make_shared<OdomFusionStage>(config_.odom_fusion, true)),
      merger_(config_.scan_fusion),
      localizer_(config_.localizer),
      global_(config_.global_costmap),
      static_layer_(std::make_shared<costmap::StaticLayer>(config_.static_layer)),
      global_obstacles_(std::make_shared<costmap::ObstacleLayer>(config_.global_obstacles)),
      planner_(config_.planner),
      window_(config_.tracker_window),
      window_layer_(std::make_shared<costmap::ObstacleLayer>(config_.tracker_window_layer)),
      tracker_(config_.tracker),
      controller_(control::makeController(config_.controller)),
      monitor_(config_.monitor),
      clearance_(h.world().map(), 0.5 * h.world().robot().footprint_length_m,
                 0.5 * h.world().robot().footprint_width_m, h.world().robot().height_m) {
  const maps::OccupancyGrid& map = h.world().map();
  if (localizer_.setMap(map) != localization::Status::kOk)
    throw std::invalid_argument("NavigationStack: the localizer refused the map");
  const Pose2 start = h.world().truth().pose;
  const Eigen::Matrix3d cov =
      Eigen::Vector3d(config_.initial_std_xy_m * config_.initial_std_xy_m,
                      config_.initial_std_xy_m * config_.initial_std_xy_m,
                      config_.initial_std_yaw_rad * config_.initial_std_yaw_rad)
          .asDiagonal();
  if (localizer_.setInitialPose(start, cov) != localization::Status::kOk)
    throw std::invalid_argument("NavigationStack: the localizer refused the initial pose");

  global_.addLayer(static_layer_);
  global_.addLayer(global_obstacles_);
  const std::vector<Vec2> footprint = robot_model::footprintPolygon(h.robotModel());
  global_.addLayer(std::make_shared<costmap::InflationLayer>(config_.global_inflation, footprint));
  if (static_layer_->setMap(map) != costmap::MapStatus::kAccepted)
    throw std::invalid_argument("NavigationStack: the static layer refused the map");
  (void)global_.update(start.x, start.y);
  // The latched /global_costmap/costmap, through its occupancy values.
  costmap::Costmap received = global_.costmap();
  translateCosts(global_.costmap().data(), received.data());
  (void)planner_.setCostmap(received);

  window_.addLayer(window_layer_);
  plan_period_ns_ = std::llround(1e9 / config_.planner.max_rate_hz);
  control_period_ns_ = std::llround(1e9 / config_.controller_rate_hz);
}

planning::GoalCheck NavigationStack::Impl::setGoal(const Pose2& goal) {
  planning::GoalCheck check = planner_.setGoal(goal);
  next_plan_ns_ = 0;  // the node ticks at once
  return check;
}

void NavigationStack::Impl::onStep(const StepOutput& out, Harness& h) {
  const std::int64_t now = h.timeNs();
  const Pose2 truth = h.world().truth().pose;
  truth_.emplace_back(now, truth);
  while (truth_.size() > 300)
    truth_.pop_front();
  const auto obstacles = h.world().obstacles();
  result_.min_clearance_m =
      std::min(result_.min_clearance_m, clearance_.clearance(truth, obstacles));
  for (const auto& e : out.events) {
    if (e.kind == simulation::EventKind::kCollision) {
      ++result_.collisions;
      result_.collision_events.push_back(e);
    }
    if (e.kind == simulation::EventKind::kGoalReached && !result_.success) {
      result_.success = true;
      result_.time_to_goal_s = 1e-9 * static_cast<double>(e.stamp_ns);
    }
  }

  for (const auto& s : out.scans)
    (void)merger_.addScan(s);
  if (merger_.merge(now, h.tf(), merged_) == fusion::MergeStatus::kOk) onMerged(h);
  if (map_to_odom_ && planner_.hasGoal() && now >= next_plan_ns_) planTick(h);
  if (now >= next_control_ns_) {
    controlTick(h);
    next_control_ns_ = now + control_period_ns_;
  }
}

void NavigationStack::Impl::onMerged(Harness& h) {
  const geometry::LaserScanData& scan = merged_.scan;
  const std::int64_t stamp = scan.stamp_ns;
  const auto odom = h.tf().lookup("odom", "base_footprint", tf::TimePoint{stamp});
  if (!odom.ok()) return;
  const Pose2 odom_pose = pose2(*odom);

  // amr_mapping, localization mode: predict to the scan's stamp, update, map -> odom post-dated.
  if (localizer_.predict(odom_pose, stamp) == localization::Status::kOk &&
      localizer_.update(scan, stamp) == localization::Status::kOk) {
    const auto est = localizer_.estimate();
    map_to_odom_ = est.pose * odom_pose.inverse();
    ++result_.localization_updates;
    auto it = std::lower_bound(truth_.begin(), truth_.end(), stamp,
                               [](const auto& e, std::int64_t t) { return e.first < t; });
    if (it != truth_.end()) {
      result_.max_localization_error_m =
          std::max(result_.max_localization_error_m,
                   std::hypot(est.pose.x - it->second.x, est.pose.y - it->second.y));
    }
  }
  if (config_.map_to_odom_from_truth) {
    auto it = std::lower_bound(truth_.begin(), truth_.end(), stamp,
                               [](const auto& e, std::int64_t t) { return e.first < t; });
    if (it != truth_.end()) map_to_odom_ = it->second * odom_pose.inverse();
  }
  if (map_to_odom_) {
    (void)h.tf().setTransform(
        {"map", "odom", tf::TimePoint{stamp + std::llround(config_.transform_tolerance_s * 1e9)},
         geometry::toTransform3(*map_to_odom_)},
        false);
  }

  // /scan_points in odom at the cloud's stamp: the controller's obstacles and the tracker's window.
  const Eigen::Matrix2d ro = odom_pose.rotation();
  points_odom_.clear();
  observation_.clear();
  observation_.origin_m = odom_pose.translation();
  for (const auto& q : merged_.points) {
    const Vec2 p = ro * Vec2(q.x, q.y) + odom_pose.translation();
    points_odom_.push_back(p);
    observation_.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), q.z);
  }
  points_stamp_ns_ = stamp;
  have_points_ = true;
  controller_->setObstacles(points_odom_);

  // amr_obstacle_tracker.
  if (stamp > last_tracker_ns_) {
    last_tracker_ns_ = stamp;
    if (config_.tracker_latest_cloud_only) window_layer_->reset();
    window_layer_->addObservation(observation_);
    (void)window_.update(odom_pose.x, odom_pose.y);
    const std::int64_t window_ns =
        stamp - static_cast<std::int64_t>(std::llround(0.5e9 * config_.tracker_scan_time_s));
    tracks_ = tracker_.update(window_.costmap(), odom_pose, window_ns);
    controller_->setTracks(tracks_);
  }

  // amr_costmap global: the cloud in map at its stamp, the scan's free rays, then the update box
  // to amr_planner through occupancy values.
  const auto in_map = h.tf().lookup("map", "base_footprint", tf::TimePoint{stamp});
  if (!in_map.ok()) return;
  const Pose2 map_pose = pose2(*in_map);
  const Eigen::Matrix2d rm = map_pose.rotation();
  observation_.clear();
  observation_.origin_m = map_pose.translation();
  for (const auto& q : merged_.points) {
    const Vec2 p = rm * Vec2(q.x, q.y) + map_pose.translation();
    observation_.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), q.z);
  }
  free_space_.clear();
  costmap::appendScan(scan, map_pose, 0.0, free_space_);
  observation_.free_rays = free_space_.free_rays;
  global_obstacles_->addObservation(observation_);
  const costmap::UpdateResult r = global_.update(map_pose.x, map_pose.y);
  const costmap::Costmap& cm = global_.costmap();
  if (r.geometry_changed) {
    costmap::Costmap received = cm;
    translateCosts(cm.data(), received.data());
    (void)planner_.setCostmap(received);
  } else if (!r.changed.empty()) {
    const costmap::CellBox& b = r.changed;
    box_.clear();
    for (std::int64_t y = b.min_y; y <= b.max_y; ++y)
      for (std::int64_t x = b.min_x; x <= b.max_x; ++x)
        box_.push_back(cm.cost(x, y));
    translateCosts(box_, box_translated_);
    (void)planner_.applyUpdate(b.min_x, b.min_y, static_cast<std::uint32_t>(b.width()),
                               static_cast<std::uint32_t>(b.height()), box_translated_);
    next_plan_ns_ = 0;  // the node replans on an update when the rate allows
  }
}

void NavigationStack::Impl::planTick(Harness& h) {
  const std::int64_t now = h.timeNs();
  const auto base = h.tf().lookup("map", "base_footprint", tf::kLatestTime);
  if (!base.ok()) return;
  const planning::StepResult r = planner_.update(1e-9 * static_cast<double>(now), pose2(*base));
  next_plan_ns_ = now + plan_period_ns_;
  if (r.searched) ++result_.replans;
  if (!r.new_path) return;
  // amr_controller: the plan into odom once, at the latest transform.
  const auto t = h.tf().lookup("odom", "map", tf::kLatestTime);
  if (!t.ok()) return;
  const Pose2 T = pose2(*t);
  path_odom_.clear();
  for (const auto& q : r.poses)
    path_odom_.push_back(T * Pose2{q.x_m, q.y_m, q.yaw_rad});
  path_odom_from_map_ = T;
  have_path_ = !path_odom_.empty();
  controller_->setPath(path_odom_);
  if (config_.trace) {
    std::string line = "path (" + std::string(planning::toString(r.trigger)) + ", " +
                       std::to_string(path_odom_.size()) + " poses):";
    for (std::size_t i = 0; i < path_odom_.size() && i < 12; ++i) {
      char point[48];
      std::snprintf(point, sizeof point, " (%.2f %.2f)", path_odom_[i].x, path_odom_[i].y);
      line += point;
    }
    config_.trace(line);
  }
}

void NavigationStack::Impl::controlTick(Harness& h) {
  const std::int64_t now = h.timeNs();
  const double dt_s = 1e-9 * static_cast<double>(control_period_ns_);
  const fusion::OdometryEkf& ekf = odom_->fusion().ekf();
  const bool odom_fresh =
      ekf.started() && 1e-9 * static_cast<double>(now - ekf.timeNs()) <= config_.odom_timeout_s;
  const Pose2 pose = odom_fresh ? ekf.pose() : Pose2{};
  if (have_path_) {
    // amr_controller: the path moves with map -> odom (the planner keeps an unchanged path).
    const auto t = h.tf().lookup("odom", "map", tf::kLatestTime);
    if (t.ok()) {
      const Pose2 T = pose2(*t);
      const Pose2 correction = T * path_odom_from_map_.inverse();
      if (!correction.isApprox(Pose2{}, 1e-6)) {
        for (Pose2& q : path_odom_)
          q = correction * q;
        controller_->transformPath(correction);
        path_odom_from_map_ = T;
      }
    }
  }
  if (have_path_ && odom_fresh) {
    controller_->setState(pose, ekf.twist());
    last_control_ = controller_->update(dt_s);
  } else {
    last_control_ = control::ControlOutput{};
    last_control_.status =
        have_path_ ? control::ControlStatus::kNoState : control::ControlStatus::kNoPath;
    if (have_path_ && !halted_) {
      controller_->reset();
      controller_->setPath(path_odom_);
    }
  }
  halted_ = !(have_path_ && odom_fresh);
  const control::ControlStatus st = last_control_.status;
  if (st == control::ControlStatus::kEscaping && last_status_ != control::ControlStatus::kEscaping)
    ++result_.escape_starts;
  if (st == control::ControlStatus::kStuck) ++result_.stuck_cycles;
  last_status_ = st;

  const Pose2 inv = pose.inverse();
  const Eigen::Matrix2d r = inv.rotation();
  points_body_.clear();
  for (const auto& q : points_odom_)
    points_body_.emplace_back(r * q + inv.translation());
  const double age_s = have_points_ ? 1e-9 * static_cast<double>(now - points_stamp_ns_) : kInf;
  control::movingDiscsInBody(tracks_, pose, tracks_body_);
  const control::MonitorResult m =
      monitor_.check(last_control_.twist, points_body_, age_s, tracks_body_);
  if (m.state == control::MonitorState::kStop && !halted_) ++result_.monitor_stop_cycles;
  if (m.state == control::MonitorState::kSlow) ++result_.monitor_slow_cycles;
  command_ = halted_ ? geometry::Twist2{} : m.twist;
  if (config_.trace && now >= next_trace_ns_) {
    next_trace_ns_ = now + std::llround(config_.trace_period_s * 1e9);
    const Pose2 t = h.world().truth().pose;
    char line[320];
    std::snprintf(
        line, sizeof line,
        "t %6.2f truth (%6.2f %5.2f %5.2f) %-10s cmd (%5.2f %5.2f %5.2f) monitor %s/%s "
        "ttc %.2f clear %.2f lg (%.2f %.2f) esc %d tracks %zu loc_err %.3f",
        1e-9 * static_cast<double>(now), t.x, t.y, t.yaw,
        std::string(control::toString(st)).c_str(), command_.vx, command_.vy, command_.wz,
        std::string(control::toString(m.state)).c_str(),
        std::string(control::toString(m.reason)).c_str(), m.time_to_collision_s,
        last_control_.min_clearance_m, last_control_.local_goal_m.x(),
        last_control_.local_goal_m.y(), last_control_.escapes, tracks_.size(),
        map_to_odom_ ? ((*map_to_odom_ * pose).translation() - t.translation()).norm() : -1.0);
    config_.trace(line);
    const control::ForceTerms& f = last_control_.forces;
    std::snprintf(line, sizeof line,
                  "    points %zu forces: local (%.2f %.2f) goal (%.2f %.2f) rep (%.2f %.2f) "
                  "rep_goal (%.2f %.2f) dyn (%.2f %.2f)+(%.2f %.2f) esc (%.2f %.2f) total (%.2f "
                  "%.2f) scale %.2f",
                  points_odom_.size(), f.attraction_local.x(), f.attraction_local.y(),
                  f.attraction_goal.x(), f.attraction_goal.y(), f.repulsion.x(), f.repulsion.y(),
                  f.repulsion_goal.x(), f.repulsion_goal.y(), f.dynamic_perpendicular.x(),
                  f.dynamic_perpendicular.y(), f.dynamic_along.x(), f.dynamic_along.y(),
                  f.escape.x(), f.escape.y(), f.total.x(), f.total.y(), last_control_.speed_scale);
    config_.trace(line);
    std::snprintf(line, sizeof line, "    true clearance %.3f refuge ",
                  clearance_.clearance(t, h.world().obstacles()));
    std::string tracks = line + std::string(control::toString(last_control_.refuge));
    if (last_control_.refuge != control::RefugeState::kIdle) {
      std::snprintf(line, sizeof line, " at (%.2f %.2f)", last_control_.refuge_m.x(),
                    last_control_.refuge_m.y());
      tracks += line;
    }
    for (const auto& k : tracks_) {
      if (!k.moving) continue;
      std::snprintf(line, sizeof line, "; track (%.2f %.2f) v (%.2f %.2f) r %.2f", k.position_m.x(),
                    k.position_m.y(), k.velocity_mps.x(), k.velocity_mps.y(), k.radius_m);
      tracks += line;
    }
    config_.trace(tracks);
  }
}

// ---------------------------------------------------------------------------------------------

NavigationStack::NavigationStack(Harness& harness, NavigationStackConfig config)
    : impl_(std::make_shared<Impl>(harness, std::move(config))), harness_(harness) {
  harness_.addStage(impl_->odom_);
  harness_.addStage(impl_);
  harness_.setCommandSource(
      [impl = impl_.get()](double, const Harness&) { return impl->command(); });
}

NavigationStack::~NavigationStack() {
  harness_.setCommandSource({});
}

planning::GoalCheck NavigationStack::setGoal(const geometry::Pose2& goal_map) {
  return impl_->setGoal(goal_map);
}

RunResult NavigationStack::run(double time_limit_s) {
  const std::int64_t end_ns = harness_.timeNs() + std::llround(time_limit_s * 1e9);
  while (!impl_->result_.success && harness_.timeNs() < end_ns)
    harness_.step();
  impl_->result_.duration_s = harness_.timeS();
  impl_->result_.path_length_m = harness_.metrics()["path_length_m"];
  return impl_->result_;
}

const RunResult& NavigationStack::result() const {
  return impl_->result_;
}
const NavigationStackConfig& NavigationStack::config() const {
  return impl_->config_;
}
const planning::GlobalPlanner& NavigationStack::planner() const {
  return impl_->planner_;
}
const control::ControlOutput& NavigationStack::lastControl() const {
  return impl_->last_control_;
}

// ---------------------------------------------------------------------------------------------

RunResult runScenario(const std::filesystem::path& scenario_file, std::uint64_t seed,
                      const NavigationStackConfig& config) {
  Harness h(navigationHarnessConfig(scenario_file, seed));
  NavigationStack nav(h, config);
  const auto& scenario = h.world().scenario();
  if (scenario.goals.empty())
    throw std::invalid_argument("runScenario: " + scenario_file.string() + " has no goal");
  if (!nav.setGoal(scenario.goals.front()).accepted())
    throw std::invalid_argument("runScenario: the planner refused the goal of " +
                                scenario_file.string());
  return nav.run(scenario.time_limit_s);
}

std::filesystem::path shippedScenario(const std::string& name) {
  return std::filesystem::path(AMR_HARNESS_SOURCE_DIR) / "config/scenarios" / (name + ".yaml");
}

std::filesystem::path writeHeadonScenario(double box_speed_mps, const std::filesystem::path& dir) {
  if (!(box_speed_mps > 0.0)) throw std::invalid_argument("writeHeadonScenario: speed must be > 0");
  std::filesystem::create_directories(dir);
  char speed[32];
  std::snprintf(speed, sizeof speed, "%.2f", box_speed_mps);
  const double leg_s = 14.0 / box_speed_mps;  // x 20 -> 6
  auto path = dir / ("moving_headon_" + std::string(speed) + ".yaml");
  std::ofstream f(path);
  f << "name: moving_headon_" << speed << "\n"
    << "description: moving_headon with the box at " << speed << " m/s\n"
    << "map: " << AMR_HARNESS_SOURCE_DIR << "/config/maps/cim_lab.yaml\n"
    << "seed: 3\ntime_limit_s: 150.0\nstart: {x: 1.0, y: 0.0, yaw: 0.0}\n"
    << "goals:\n  - {x: 27.0, y: 0.0, yaw: 3.141592653589793}\ngoal_tolerance_m: 0.25\n"
    << "obstacles:\n  - name: animated_box\n"
    << "    shape: {type: box, size_x_m: 0.5, size_y_m: 0.5, height_m: 0.5}\n"
    << "    pose: {x: 20.0, y: 0.0}\n"
    << "    motion:\n      type: keyframes\n      loop: true\n      keyframes:\n"
    << "        - {t_s: 0.0, x: 20.0, y: 0.0}\n"
    << "        - {t_s: " << leg_s << ", x: 6.0, y: 0.0}\n"
    << "        - {t_s: " << 2.0 * leg_s << ", x: 20.0, y: 0.0}\n";
  if (!f) throw std::runtime_error("writeHeadonScenario: cannot write " + path.string());
  return path;
}

std::string formatRuns(const std::string& title, std::span<const std::uint64_t> seeds,
                       std::span<const RunResult> runs) {
  std::string out = title + "\n";
  char line[256];
  std::snprintf(line, sizeof line, "%6s %7s %10s %14s %8s %9s %7s %7s %9s %9s  %s\n", "seed",
                "success", "collisions", "min_clear_m", "time_s", "path_m", "replans", "escapes",
                "mon_stops", "loc_err_m", "first collision");
  out += line;
  int ok = 0;
  int collisions = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunResult& r = runs[i];
    ok += r.success ? 1 : 0;
    collisions += r.collisions;
    std::snprintf(line, sizeof line, "%6llu %7s %10d %14.3f %8.1f %9.2f %7d %7d %9d %9.3f",
                  static_cast<unsigned long long>(i < seeds.size() ? seeds[i] : 0),
                  r.success ? "yes" : "NO", r.collisions, r.min_clearance_m,
                  r.success ? r.time_to_goal_s : r.duration_s, r.path_length_m, r.replans,
                  r.escape_starts, r.monitor_stop_cycles, r.max_localization_error_m);
    out += line;
    if (!r.collision_events.empty()) {
      const simulation::SimEvent& e = r.collision_events.front();
      std::snprintf(line, sizeof line, "  %.1f s %s at (%.2f, %.2f)",
                    1e-9 * static_cast<double>(e.stamp_ns), e.detail.c_str(), e.robot_pose.x,
                    e.robot_pose.y);
      out += line;
    }
    out += "\n";
  }
  std::snprintf(line, sizeof line, "  %d/%zu reached, %d collisions\n", ok, runs.size(),
                collisions);
  out += line;
  return out;
}

}  // namespace amr::harness
