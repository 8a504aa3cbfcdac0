#include "mapping_node.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

#include "amr/maps/map_io.hpp"
#include "amr/runtime/config_path.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"
#include "conversions.hpp"

namespace amr::mapping {

namespace {

constexpr double kRecentS = 5.0;  // a problem this recent makes its status WARN
// Spread above which the localization status says it is unsure (a symmetric corridor).
constexpr double kUnsureSpreadM = 0.5;
// /scan_points counts as arriving while a usable cloud came within this (scans then wait for
// theirs); the status warns when more than this share of a window's scans went without.
constexpr double kPointsArrivingS = 1.0;
constexpr double kWithoutPointsWarnRatio = 0.5;

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

void addPrefixed(std::vector<std::string>& out, const std::vector<std::string>& errors,
                 const std::string& prefix) {
  for (const auto& e : errors)
    out.push_back(prefix + e);
}

void declareSlam(params::Group g, slam::SlamParams& s, std::int64_t& min_points) {
  g.declare("min_travel_m", s.min_travel_m,
            {.description = "the map gets a scan once the robot moved this far since the last",
             .unit = "m",
             .min = 0.0,
             .max = 10.0});
  g.declare("min_rotation_rad", s.min_rotation_rad,
            {.description = "or turned this much", .unit = "rad", .min = 0.0, .max = 3.15});
  g.declare("max_update_range_m", s.max_update_range_m,
            {.description = "returns farther are not integrated; +inf rays clear up to here",
             .unit = "m",
             .min = 0.1,
             .max = 100.0});
  g.declare("min_odom_std_m", s.min_odom_std_m,
            {.description = "floor of the odometry increment's position std",
             .unit = "m",
             .min = 0.0,
             .max = 1.0});
  g.declare("min_odom_std_rad", s.min_odom_std_rad,
            {.description = "floor of the odometry increment's yaw std",
             .unit = "rad",
             .min = 0.0,
             .max = 1.0});
  g.declare("odom_std_per_m", s.odom_std_per_m,
            {.description = "odometry position std grows at least this much per metre driven",
             .unit = "m/m",
             .min = 0.0,
             .max = 1.0});
  g.declare("odom_std_per_rad", s.odom_std_per_rad,
            {.description = "odometry yaw std grows at least this much per radian turned",
             .unit = "rad/rad",
             .min = 0.0,
             .max = 1.0});
  auto m = g.group("map");
  m.declare("resolution_m", s.map.resolution_m,
            {.description = "cell edge of /map", .unit = "m", .min = 0.01, .max = 1.0});
  m.declare("initial_size_m", s.map.initial_size_m,
            {.description = "side of the first square around the first pose",
             .unit = "m",
             .min = 1.0,
             .max = 1000.0});
  m.declare("grow_margin_m", s.map.grow_margin_m,
            {.description = "the map grows by at least this on a side a scan would leave",
             .unit = "m",
             .min = 0.1,
             .max = 100.0});
  m.declare("max_side_m", s.map.max_side_m,
            {.description = "the map never grows beyond this side (rays beyond are clipped)",
             .unit = "m",
             .min = 1.0,
             .max = 5000.0});
  m.declare("log_odds_hit", s.map.log_odds_hit,
            {.description = "added to the cell of a return", .min = 0.0, .max = 10.0});
  m.declare("log_odds_miss", s.map.log_odds_miss,
            {.description = "added to the cells a ray crossed", .min = -10.0, .max = 0.0});
  m.declare("log_odds_min", s.map.log_odds_min,
            {.description = "clamp below", .min = -50.0, .max = 0.0});
  m.declare("log_odds_max", s.map.log_odds_max,
            {.description = "clamp above", .min = 0.0, .max = 50.0});
  m.declare(
      "occupied_log_odds", s.map.occupied_log_odds,
      {.description = "above: occupied (100) in /map and for matching", .min = -50.0, .max = 50.0});
  m.declare(
      "free_log_odds", s.map.free_log_odds,
      {.description = "below: free (0) in /map; between: unknown (-1)", .min = -50.0, .max = 50.0});
  auto mt = g.group("matcher");
  auto& mp = s.matcher;
  mt.declare("search_xy_m", mp.search_xy_m,
             {.description = "half-width of the correlative search window in x and y",
              .unit = "m",
              .min = 0.0,
              .max = 5.0});
  mt.declare(
      "search_yaw_rad", mp.search_yaw_rad,
      {.description = "half-width of the window in yaw", .unit = "rad", .min = 0.0, .max = 3.15});
  mt.declare("coarse_yaw_step_rad", mp.coarse_yaw_step_rad,
             {.description = "yaw step of the coarse search (x/y step: one cell)",
              .unit = "rad",
              .min = 1e-4,
              .max = 0.5});
  mt.declare("refine_levels", mp.refine_levels,
             {.description = "finer passes after the coarse search, each halving the steps",
              .min = 0.0,
              .max = 10.0});
  mt.declare("sigma_m", mp.sigma_m,
             {.description = "likelihood field: Gaussian of the distance to a hit",
              .unit = "m",
              .min = 0.001,
              .max = 1.0});
  mt.declare("score_temperature", mp.score_temperature,
             {.description = "how sharply the score distribution is read for the covariance",
              .min = 1e-6,
              .max = 1.0});
  mt.declare("min_score", mp.min_score,
             {.description = "mean field value at the best pose below which there is no match",
              .min = 0.0,
              .max = 1.0});
  mt.declare("min_points", min_points,
             {.description = "fewer usable returns: no match", .min = 1.0, .max = 100000.0});
  mt.declare("max_range_m", mp.max_range_m,
             {.description = "returns farther are not matched (shorter than max_update_range_m)",
              .unit = "m",
              .min = 0.1,
              .max = 100.0});
  mt.declare(
      "min_std_m", mp.min_std_m,
      {.description = "floor of the match's position std", .unit = "m", .min = 0.0, .max = 1.0});
  mt.declare(
      "min_std_rad", mp.min_std_rad,
      {.description = "floor of the match's yaw std", .unit = "rad", .min = 0.0, .max = 1.0});
  mt.declare("degenerate_fraction", mp.degenerate_fraction,
             {.description = "a direction whose score spread reaches this fraction of the "
                             "window's is not measured by the scan (a corridor's axis)",
              .min = 0.0,
              .max = 1.0});
  mt.declare("unconstrained_variance_m2", mp.unconstrained_variance_m2,
             {.description = "variance of a direction the scan does not measure",
              .unit = "m^2",
              .min = 0.0,
              .max = 1e6});
}

void declareLocalization(params::Group g, localization::LocalizerParams& l, std::int64_t& seed) {
  auto m = g.group("motion");
  m.declare("rot_from_rot", l.motion.rot_from_rot,
            {.description = "yaw noise from turning (AMCL alpha1)",
             .unit = "rad^2/rad^2",
             .min = 0.0,
             .max = 10.0});
  m.declare("rot_from_trans", l.motion.rot_from_trans,
            {.description = "yaw noise from driving (alpha2)",
             .unit = "rad^2/m^2",
             .min = 0.0,
             .max = 10.0});
  m.declare("trans_from_trans", l.motion.trans_from_trans,
            {.description = "noise along the travel from driving (alpha3)",
             .unit = "m^2/m^2",
             .min = 0.0,
             .max = 10.0});
  m.declare("trans_from_rot", l.motion.trans_from_rot,
            {.description = "position noise from turning (alpha4)",
             .unit = "m^2/rad^2",
             .min = 0.0,
             .max = 10.0});
  m.declare("strafe_from_trans", l.motion.strafe_from_trans,
            {.description = "noise across the travel from driving (alpha5)",
             .unit = "m^2/m^2",
             .min = 0.0,
             .max = 10.0});
  m.declare("min_trans_std_m", l.motion.min_trans_std_m,
            {.description = "position noise floor per prediction with motion",
             .unit = "m",
             .min = 0.0,
             .max = 1.0});
  m.declare("min_rot_std_rad", l.motion.min_rot_std_rad,
            {.description = "yaw noise floor per prediction with motion",
             .unit = "rad",
             .min = 0.0,
             .max = 1.0});
  g.declare("z_hit", l.z_hit,
            {.description = "likelihood field: weight of the Gaussian", .min = 0.0, .max = 1.0});
  g.declare("z_rand", l.z_rand,
            {.description = "likelihood field: weight of random returns", .min = 0.0, .max = 1.0});
  g.declare("sigma_hit_m", l.sigma_hit_m,
            {.description = "std of a return about the nearest wall",
             .unit = "m",
             .min = 0.001,
             .max = 2.0});
  g.declare("max_obstacle_distance_m", l.max_obstacle_distance_m,
            {.description = "distance transform clamp", .unit = "m", .min = 0.01, .max = 50.0});
  g.declare(
      "range_max_m", l.range_max_m,
      {.description = "beams longer than this are skipped", .unit = "m", .min = 0.1, .max = 100.0});
  g.declare(
      "range_min_m", l.range_min_m,
      {.description = "beams shorter than this are skipped", .unit = "m", .min = 0.0, .max = 10.0});
  g.declare("max_beams", l.max_beams,
            {.description = "beams used per update, evenly spaced", .min = 3.0, .max = 10000.0});
  g.declare("beam_weight", l.beam_weight,
            {.description = "exponent on the beam likelihoods (< 1: neighbouring beams are not "
                            "independent)",
             .min = 0.0,
             .max = 1.0});
  g.declare("unmapped_min_distance_m", l.unmapped_min_distance_m,
            {.description = "seen from the estimate, an end point in free space this far from "
                            "the map's obstacles (clear line to it) is an unmapped object: left "
                            "out (0: off)",
             .unit = "m",
             .min = 0.0,
             .max = 100.0});
  g.declare("unmapped_max_fraction", l.unmapped_max_fraction,
            {.description = "if more of a scan's beams are unmapped, all are used (the estimate "
                            "is in doubt)",
             .min = 0.0,
             .max = 1.0});
  g.declare("unmapped_min_cluster_weight", l.unmapped_min_cluster_weight,
            {.description = "unmapped returns are judged only when the estimate's cluster holds "
                            "this share of the weight",
             .min = 0.0,
             .max = 1.0});
  g.declare("ess_floor_ratio", l.ess_floor_ratio,
            {.description = "while the cloud is spread, one scan leaves at least this share of "
                            "effective particles (0: off; the hypothesis cap does this job)",
             .min = 0.0,
             .max = 0.99});
  g.declare("ess_floor_min_spread_m", l.ess_floor_min_spread_m,
            {.description = "position spread above which ess_floor_ratio applies",
             .unit = "m",
             .min = 0.0,
             .max = 1000.0});
  g.declare("hypothesis_evidence_cap_nats", l.hypothesis_evidence_cap_nats,
            {.description = "one scan leaves a hypothesis (cluster) at most this far behind the "
                            "best one (0: off)",
             .unit = "nats",
             .min = 0.0,
             .max = 1000.0});
  g.declare("global_spread_m", l.global_spread_m,
            {.description = "global localization lasts until the cloud's position spread first "
                            "falls to this",
             .unit = "m",
             .min = 0.0,
             .max = 1000.0});
  g.declare("global_smoothing", l.global_smoothing,
            {.description = "global localization: likelihood smoothed over this many particle "
                            "spacings (0: off)",
             .min = 0.0,
             .max = 100.0});
  g.declare("global_yaw_samples", l.global_yaw_samples,
            {.description = "global localization: headings scored per particle at the first "
                            "scan (0 or 1: off)",
             .min = 0.0,
             .max = 3600.0});
  g.declare("update_min_distance_m", l.update_min_distance_m,
            {.description = "a scan is used once the odometry moved this far (AMCL update_min_d)",
             .unit = "m",
             .min = 0.0,
             .max = 10.0});
  g.declare("update_min_angle_rad", l.update_min_angle_rad,
            {.description = "or turned this much (update_min_a)",
             .unit = "rad",
             .min = 0.0,
             .max = 3.15});
  g.declare("min_particles", l.min_particles,
            {.description = "KLD-adaptive count, lower bound", .min = 1.0, .max = 1e6});
  g.declare("max_particles", l.max_particles,
            {.description = "KLD-adaptive count, upper bound (and a uniform start)",
             .min = 1.0,
             .max = 1e6});
  g.declare("kld_err", l.kld_err,
            {.description = "KLD bound on the sample-based estimate", .min = 1e-4, .max = 1.0});
  g.declare(
      "kld_z", l.kld_z,
      {.description = "upper standard normal quantile of the KLD bound", .min = 0.0, .max = 10.0});
  g.declare("bin_xy_m", l.bin_xy_m,
            {.description = "KLD histogram bin in x and y", .unit = "m", .min = 0.01, .max = 10.0});
  g.declare("bin_yaw_rad", l.bin_yaw_rad,
            {.description = "KLD histogram bin in yaw", .unit = "rad", .min = 0.001, .max = 3.15});
  g.declare("resample_ess_ratio", l.resample_ess_ratio,
            {.description = "resample when the effective sample size falls below this share",
             .min = 0.0,
             .max = 1.0});
  g.declare("alpha_slow", l.alpha_slow,
            {.description = "augmented MCL: slow average rate (0 with alpha_fast 0: no "
                            "injection)",
             .min = 0.0,
             .max = 1.0});
  g.declare("alpha_fast", l.alpha_fast,
            {.description = "augmented MCL: fast average rate", .min = 0.0, .max = 1.0});
  g.declare(
      "min_injection_ratio", l.min_injection_ratio,
      {.description = "random-particle shares below this are ignored", .min = 0.0, .max = 1.0});
  g.declare(
      "cluster_xy_m", l.cluster_xy_m,
      {.description = "estimate: cluster bin in x and y", .unit = "m", .min = 0.01, .max = 10.0});
  g.declare(
      "cluster_yaw_rad", l.cluster_yaw_rad,
      {.description = "estimate: cluster bin in yaw", .unit = "rad", .min = 0.001, .max = 3.15});
  g.declare("seed", seed,
            {.description = "random seed of the filter (runs are repeatable)",
             .min = 0.0,
             .max = 9.0e15});
}

maps::OccupancyGrid loadGrid(const std::string& configured) {
  if (configured.empty()) throw ConfigError("map_yaml: empty (localization needs a map)");
  const auto path = resolveConfigPath(configured, AMR_SOURCE_DIR);
  try {
    maps::OccupancyGrid grid = maps::loadMap(path);
    const auto problems = grid.validate();
    if (!problems.empty()) throw ConfigError("map_yaml: " + path.string() + ": " + problems[0]);
    return grid;
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(std::string("map_yaml: ") + e.what());
  }
}

}  // namespace

slam::SlamParams Mapping::Params::slamParams() const {
  slam::SlamParams s = slam;
  s.matcher.min_points = static_cast<std::size_t>(std::max<std::int64_t>(0, slam_min_points));
  if (initial_pose.mode == InitialPoseMode::kPose)
    s.initial_pose = {initial_pose.x_m, initial_pose.y_m, initial_pose.yaw_rad};
  return s;
}

localization::LocalizerParams Mapping::Params::localizerParams() const {
  localization::LocalizerParams l = localization;
  l.seed = static_cast<std::uint64_t>(std::max<std::int64_t>(0, localization_seed));
  return l;
}

std::vector<std::string> Mapping::Params::validate() const {
  std::vector<std::string> errors;
  if (map_frame.empty() || odom_frame.empty() || base_frame.empty())
    errors.emplace_back("map_frame, odom_frame and base_frame must not be empty");
  if (map_frame == odom_frame || odom_frame == base_frame || map_frame == base_frame)
    errors.emplace_back("map_frame, odom_frame and base_frame must differ");
  if (scan_topic.empty()) errors.emplace_back("scan_topic must not be empty");
  if (mode == Mode::kLocalization && map_yaml.empty())
    errors.emplace_back("map_yaml is required in mode localization (a Nav2 map YAML)");
  if (mode == Mode::kSlam && initial_pose.mode == InitialPoseMode::kUniform)
    errors.emplace_back("initial_pose.mode uniform is for mode localization only");
  if (!(slam_points_min_z_m < slam_points_max_z_m))
    errors.emplace_back("slam_points_min_z_m must be below slam_points_max_z_m");
  if (filter_timeout_s > transform_tolerance_s + 10.0)
    errors.emplace_back("filter_timeout_s is implausibly long");
  if (mode == Mode::kSlam) addPrefixed(errors, slamParams().validate(), "slam: ");
  if (mode == Mode::kLocalization)
    addPrefixed(errors, localizerParams().validate(), "localization: ");
  return errors;
}

void Mapping::declareParams(params::Registry& r, Params& p) {
  r.declareEnum("mode", p.mode, {{"slam", Mode::kSlam}, {"localization", Mode::kLocalization}},
                {.description = "slam: build /map online; localization: serve map_yaml on /map "
                                "and localize in it (Monte Carlo)"});
  r.declare("map_yaml", p.map_yaml,
            {.description = "localization: the map, Nav2 map_server YAML (+ PGM/PNG); relative "
                            "paths are tried against the working directory, then the repository"});
  r.declare("map_frame", p.map_frame, {.description = "frame of /map and /amcl_pose"});
  r.declare("odom_frame", p.odom_frame, {.description = "odometry frame (odom -> base on /tf)"});
  r.declare("base_frame", p.base_frame, {.description = "robot frame; /scan must be in it"});
  r.declare("scan_topic", p.scan_topic,
            {.description = "fused 360-degree scan (sensor_msgs/LaserScan in base_frame)"});
  r.declare("odometry_topic", p.odometry_topic,
            {.description = "slam: nav_msgs/Odometry whose pose covariance weighs the odometry; "
                            "empty: the library's floors only"});
  r.declare("scan_points_topic", p.scan_points_topic,
            {.description = "slam: every return of the same merge as /scan (sensor_msgs/"
                            "PointCloud2, x y z float32 in base_frame, the scan's stamp): hits "
                            "that /scan's nearest-per-bin drops; empty: /scan alone"});
  r.declare("slam_points_min_z_m", p.slam_points_min_z_m,
            {.description = "slam: points of scan_points_topic below this height in base_frame "
                            "are left out (depth returns off the lidars' plane)",
             .unit = "m",
             .min = -10.0,
             .max = 10.0});
  r.declare("slam_points_max_z_m", p.slam_points_max_z_m,
            {.description = "slam: and above this", .unit = "m", .min = -10.0, .max = 10.0});
  r.declare("scan_points_wait_s", p.scan_points_wait_s,
            {.description = "slam: a scan whose odometry is known waits at most this for its "
                            "cloud (while clouds arrive), then is used alone",
             .unit = "s",
             .min = 0.0,
             .max = 2.0});
  r.declare("transform_tolerance_s", p.transform_tolerance_s,
            {.description = "map -> odom is stamped this far after its scan (AMCL's "
                            "transform_tolerance), so map -> base can be looked up at the latest "
                            "odometry",
             .unit = "s",
             .min = 0.0,
             .max = 10.0});
  r.declare("map_rate_hz", p.map_rate_hz,
            {.description = "slam: /map is published at most this often (when it changed)",
             .unit = "Hz",
             .min = 0.01,
             .max = 50.0});
  r.declare("filter_queue_size", p.filter_queue_size,
            {.description = "scans held until odom -> base is known at their stamp",
             .min = 1.0,
             .max = 1000.0});
  r.declare("filter_timeout_s", p.filter_timeout_s,
            {.description = "how long a scan waits for its odometry before it is dropped",
             .unit = "s",
             .min = 0.001,
             .max = 10.0});
  auto ip = r.group("initial_pose");
  ip.declareEnum("mode", p.initial_pose.mode,
                 {{"none", InitialPoseMode::kNone},
                  {"pose", InitialPoseMode::kPose},
                  {"uniform", InitialPoseMode::kUniform}},
                 {.description = "localization: none (wait for /initialpose), pose (x_m, y_m, "
                                 "yaw_rad with std devs), uniform (global localization over the "
                                 "free space); slam: pose sets the map frame's start pose"});
  ip.declare(
      "x_m", p.initial_pose.x_m,
      {.description = "initial base pose in map_frame", .unit = "m", .min = -1e5, .max = 1e5});
  ip.declare(
      "y_m", p.initial_pose.y_m,
      {.description = "initial base pose in map_frame", .unit = "m", .min = -1e5, .max = 1e5});
  ip.declare("yaw_rad", p.initial_pose.yaw_rad,
             {.description = "initial heading", .unit = "rad", .min = -7.0, .max = 7.0});
  ip.declare("std_xy_m", p.initial_pose.std_xy_m,
             {.description = "localization: std of the initial position",
              .unit = "m",
              .min = 0.0,
              .max = 100.0});
  ip.declare("std_yaw_rad", p.initial_pose.std_yaw_rad,
             {.description = "localization: std of the initial heading",
              .unit = "rad",
              .min = 0.0,
              .max = 10.0});
  declareSlam(r.group("slam"), p.slam, p.slam_min_points);
  declareLocalization(r.group("localization"), p.localization, p.localization_seed);
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
}

Mapping::Mapping(Node& node, const Params& p)
    : node_(node),
      p_(p),
      listener_(node, buffer_),
      broadcaster_(node),
      diagnostics_(node, p.diagnostics_period_s, "mapping") {
  try {
    if (p.mode == Mode::kSlam) {
      slam_ = std::make_unique<slam::Slam>(p.slamParams());
    } else {
      mcl_ = std::make_unique<localization::MonteCarloLocalizer>(p.localizerParams());
    }
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  map_pub_ = node.createPublisher(topics::kMap);
  if (mcl_) {
    grid_ = loadGrid(p.map_yaml);
    if (mcl_->setMap(grid_) != localization::Status::kOk)
      throw ConfigError("map_yaml: " + p.map_yaml + ": not a usable occupancy grid");
    pose_pub_ = node.createPublisher(topics::kAmclPose);
    publishMap();  // latched, once, as map_server
    node.log().info("serving {} ({} x {} cells at {} m) on {}", p.map_yaml, grid_.width,
                    grid_.height, grid_.resolution_m, node.resolveTopic(topics::kMap.name));
    initial_pose_sub_ = node.createSubscription(
        topics::kInitialPose, [this](const msg::PoseWithCovarianceStamped& m,
                                     const dds::SampleInfo&) { onInitialPose(m); });
    const auto& ip = p.initial_pose;
    if (ip.mode == InitialPoseMode::kPose) {
      applyInitialPose({ip.x_m, ip.y_m, ip.yaw_rad},
                       Eigen::Vector3d(ip.std_xy_m * ip.std_xy_m, ip.std_xy_m * ip.std_xy_m,
                                       ip.std_yaw_rad * ip.std_yaw_rad)
                           .asDiagonal());
    } else if (ip.mode == InitialPoseMode::kUniform) {
      if (mcl_->setUniform() != localization::Status::kOk)
        throw ConfigError("initial_pose.mode uniform: the map has no free cells");
    }
  } else {
    map_timer_ = node.createTimer(
        std::chrono::duration_cast<Duration>(std::chrono::duration<double>(1.0 / p.map_rate_hz)),
        [this] {
          if (map_dirty_) publishMap();
        });
    if (!p.odometry_topic.empty()) {
      odom_sub_ = node.createSubscription<msg::Odometry>(
          p.odometry_topic, topics::kOdometryFiltered.qos.reader,
          [this](const msg::Odometry& m, const dds::SampleInfo&) {
            const Eigen::Matrix3d c = planarCovariance(m);
            if (c.allFinite()) odom_covariance_ = c;
            ++odometry_received_;
          });
    }
    if (!p.scan_points_topic.empty()) {
      points_sub_ = node.createSubscription<msg::PointCloud2>(
          p.scan_points_topic, topics::kScanPoints.qos.reader,
          [this](const msg::PointCloud2& m, const dds::SampleInfo&) { onCloud(m); });
      // Scans that wait for their cloud are let go after scan_points_wait_s even if no cloud
      // and no scan comes.
      points_timer_ = node.createTimer(
          std::chrono::duration_cast<Duration>(
              std::chrono::duration<double>(std::max(0.01, p.scan_points_wait_s / 2.0))),
          [this] { drainReady(); });
    }
  }

  scan_filter_ = std::make_unique<tf_ros::MessageFilter<geometry::LaserScanData>>(
      node, listener_,
      tf::MessageFilterParams{.target_frames = {p.odom_frame},
                              .queue_size = static_cast<std::size_t>(p.filter_queue_size),
                              .timeout_s = p.filter_timeout_s},
      [this](geometry::LaserScanData& scan) { onScanReady(scan); });
  scan_filter_->setDropCallback(
      [this](const geometry::LaserScanData& scan, tf::DropReason reason, std::string_view why) {
        filter_drop_.note(node_.nowNs(), std::string(tf::toString(reason)) + " (frame '" +
                                             scan.frame_id + "')" +
                                             (why.empty() ? "" : ": " + std::string(why)));
      });
  scan_sub_ = scan_filter_->subscribe<msg::LaserScan>(
      p.scan_topic, topics::kScan.qos.reader,
      [this](const msg::LaserScan& m) { return fromScan(m); });

  const std::string scan_name = node.resolveTopic(p.scan_topic);
  diagnostics_.add("input " + scan_name, [this](DiagnosticStatusBuilder& s) { reportInput(s); });
  if (slam_) {
    const std::string points_name = p.scan_points_topic.empty()
                                        ? std::string("/scan_points")
                                        : node.resolveTopic(p.scan_points_topic);
    diagnostics_.add("input " + points_name,
                     [this](DiagnosticStatusBuilder& s) { reportPoints(s); });
  }
  diagnostics_.add("odometry", [this](DiagnosticStatusBuilder& s) { reportOdometry(s); });
  if (mcl_) {
    diagnostics_.add("initial pose", [this](DiagnosticStatusBuilder& s) { reportInitialPose(s); });
  }
  diagnostics_.add(mcl_ ? "localization" : "slam",
                   [this](DiagnosticStatusBuilder& s) { reportEstimator(s); });
}

std::optional<geometry::LaserScanData> Mapping::fromScan(const msg::LaserScan& m) {
  const std::int64_t now = node_.nowNs();
  // Without a clock (use_sim_time before /clock) the filter would take 0 as the arrival time
  // and time the scan out at the first /clock (as scan_fusion).
  if (now <= 0) {
    ++before_clock_;
    return std::nullopt;
  }
  ++scans_received_;
  ++window_scans_;
  last_scan_rx_ns_ = now;
  const std::string frame(dds::view(m.header.frame_id));
  if (frame != p_.base_frame) {
    // Refused at once rather than held: an unknown frame would wait for the whole timeout and
    // hold back the good scans behind it.
    std::string why;
    if (!buffer_.canTransform(p_.base_frame, frame, tf::kLatestTime, &why)) {
      unknown_frame_.note(now, "frame '" + frame + "' is not " + p_.base_frame +
                                   " and has no transform to it" + (why.empty() ? "" : ": " + why));
      return std::nullopt;
    }
    if (slam_) {
      not_base_frame_.note(now, "frame '" + frame + "': slam needs the scan in " + p_.base_frame);
      return std::nullopt;
    }
  }
  geometry::LaserScanData scan;
  fromMsg(m, scan);
  return scan;
}

void Mapping::onScanReady(geometry::LaserScanData& scan) {
  if (!points_sub_) {
    onScan(scan, nullptr);
    return;
  }
  ready_.push_back({std::move(scan), node_.nowNs()});
  drainReady();
}

void Mapping::onCloud(const msg::PointCloud2& m) {
  const std::int64_t now = node_.nowNs();
  if (now <= 0) return;  // before /clock: its scan is dropped as well
  ++clouds_received_;
  const CloudStatus st = fromMsg(m, cloud_);
  any_cloud_ = true;
  last_cloud_stamp_ns_ = cloud_.stamp_ns;
  points_non_finite_ += cloud_.non_finite;
  if (st != CloudStatus::kOk) {
    cloud_malformed_.note(now, std::string(toString(st)) + " (frame '" + cloud_.frame_id + "')");
  } else if (cloud_.frame_id != p_.base_frame) {
    cloud_not_base_frame_.note(now, "frame '" + cloud_.frame_id + "' is not " + p_.base_frame);
  } else {
    StoredCloud c;
    c.stamp_ns = cloud_.stamp_ns;
    points_out_of_band_ +=
        pointsInBand(cloud_.points, p_.slam_points_min_z_m, p_.slam_points_max_z_m, c.returns_base);
    points_in_band_ += c.returns_base.size();
    clouds_.push_back(std::move(c));
    while (clouds_.size() > static_cast<std::size_t>(p_.filter_queue_size))
      clouds_.pop_front();
    last_cloud_rx_ns_ = now;
  }
  drainReady();
}

const Mapping::StoredCloud* Mapping::findCloud(std::int64_t stamp_ns) const {
  for (auto it = clouds_.rbegin(); it != clouds_.rend(); ++it) {
    if (it->stamp_ns == stamp_ns) return &*it;
  }
  return nullptr;
}

// In arrival order (the libraries' time must not go back): the oldest ready scan goes with its
// cloud, or alone once its cloud cannot come any more (a later cloud arrived, it waited
// scan_points_wait_s, clouds stopped, too many wait).
void Mapping::drainReady() {
  const std::int64_t now = node_.nowNs();
  const auto wait_ns = static_cast<std::int64_t>(std::llround(p_.scan_points_wait_s * 1e9));
  while (!ready_.empty()) {
    const ReadyScan& head = ready_.front();
    const StoredCloud* cloud = findCloud(head.scan.stamp_ns);
    // A cloud with an empty band would leave the map without hits: /scan's bins then.
    if (cloud != nullptr && cloud->returns_base.empty()) cloud = nullptr;
    if (cloud == nullptr) {
      const bool arriving =
          last_cloud_rx_ns_ != 0 && std::abs(seconds(now - last_cloud_rx_ns_)) <= kPointsArrivingS;
      const bool overtaken = any_cloud_ && last_cloud_stamp_ns_ >= head.scan.stamp_ns;
      const bool waited = now - head.ready_ns >= wait_ns || now < head.ready_ns;
      const bool full = ready_.size() > static_cast<std::size_t>(p_.filter_queue_size);
      if (arriving && !overtaken && !waited && !full) return;
    }
    const ReadyScan scan = std::move(ready_.front());
    ready_.pop_front();
    if (cloud != nullptr) {
      ++scans_with_points_;
      ++window_with_points_;
      ++clouds_used_;
    } else {
      ++scans_without_points_;
      ++window_without_points_;
    }
    // `cloud` points into clouds_, which onScan does not touch.
    onScan(scan.scan, cloud != nullptr ? &cloud->returns_base : nullptr);
  }
}

void Mapping::onScan(const geometry::LaserScanData& scan,
                     const std::vector<Eigen::Vector2d>* returns_base) {
  const std::int64_t now = node_.nowNs();
  const tf::TimePoint stamp{scan.stamp_ns};
  const auto odom = buffer_.lookup(p_.odom_frame, p_.base_frame, stamp);
  if (!odom.ok()) {
    no_odometry_.note(now, odom.error().message);
    return;
  }
  const geometry::Pose2 odom_pose = toPose2(odom->transform);
  if (!odom_pose.isFinite()) {
    no_odometry_.note(now, "odom -> base is not finite");
    return;
  }
  // Odometry back in time (a restarted simulator or bag, the buffer cleared after a jump): the
  // libraries refuse time going backwards, so the node re-bases its time and carries on.
  if (time_started_ && scan.stamp_ns < last_odom_stamp_ns_) {
    const double back_s = seconds(last_odom_stamp_ns_ - scan.stamp_ns);
    odometry_backwards_.note(now, "odometry at " + formatDiagnosticValue(seconds(scan.stamp_ns)) +
                                      " s is " + formatDiagnosticValue(back_s) +
                                      " s older than the last used; time re-based");
    node_.log().warn("odometry went back in time by {:.3f} s: time re-based", back_s);
    time_offset_ns_ += last_odom_stamp_ns_ - scan.stamp_ns + 1;
    if (mcl_ && mcl_->initialized()) {
      // Restart the filter where it was; its odometry reference starts again with this scan.
      const auto est = mcl_->estimate();
      applyInitialPose(est.pose, est.covariance + Eigen::Matrix3d::Identity() * 1e-4);
    }
  }
  time_started_ = true;
  last_odom_stamp_ns_ = scan.stamp_ns;
  const std::int64_t t_ns = scan.stamp_ns + time_offset_ns_;
  ++scans_used_;
  if (slam_) {
    processSlam(scan, returns_base, odom_pose, t_ns);
  } else {
    processLocalization(scan, odom_pose, t_ns);
  }
}

void Mapping::processSlam(const geometry::LaserScanData& scan,
                          const std::vector<Eigen::Vector2d>* returns_base,
                          const geometry::Pose2& odom_pose, std::int64_t t_ns) {
  const Eigen::Matrix3d odom_cov = odom_covariance_.value_or(Eigen::Matrix3d::Zero());
  const slam::UpdateResult r = returns_base != nullptr
                                   ? slam_->addScan(scan, *returns_base, odom_pose, odom_cov, t_ns)
                                   : slam_->addScan(scan, odom_pose, odom_cov, t_ns);
  last_status_ = std::string(slam::toString(r.status));
  if (r.status == slam::UpdateStatus::kRejected) return;
  ++updates_;
  if (r.map_updated) map_dirty_ = true;
  map_to_odom_ = slam_->mapToOdom();
  publishMapToOdom(scan.stamp_ns);
  if (maps_published_ == 0 && map_dirty_) publishMap();  // the first map at once
}

void Mapping::processLocalization(const geometry::LaserScanData& scan,
                                  const geometry::Pose2& odom_pose, std::int64_t t_ns) {
  if (!mcl_->initialized()) {
    last_status_ = "waiting for an initial pose";
    return;
  }
  localization::Status st = mcl_->predict(odom_pose, t_ns);
  if (st == localization::Status::kOk) {
    if (scan.frame_id == p_.base_frame) {
      st = mcl_->update(scan, t_ns, &last_report_);
    } else {
      const auto mount = buffer_.lookup(p_.base_frame, scan.frame_id, tf::TimePoint{scan.stamp_ns});
      if (!mount.ok()) {
        no_odometry_.note(node_.nowNs(), mount.error().message);
        return;
      }
      scanPoints(scan, mount->transform, points_);
      st = mcl_->update(points_, t_ns, &last_report_);
    }
  }
  last_status_ = localization::toString(st);
  if (st == localization::Status::kOk) {
    ++updates_;
    const auto est = mcl_->estimate();
    map_to_odom_ = est.pose * odom_pose.inverse();
    publishPose(scan.stamp_ns);
  }
  // Between updates (gating) the last map -> odom is sent again with a new stamp, as AMCL does.
  if (map_to_odom_) publishMapToOdom(scan.stamp_ns);
}

void Mapping::applyInitialPose(const geometry::Pose2& pose, const Eigen::Matrix3d& covariance) {
  const auto st = mcl_->setInitialPose(pose, covariance);
  if (st != localization::Status::kOk) {
    initial_pose_rejected_.note(node_.nowNs(), std::string("refused by the filter: ") +
                                                   localization::toString(st) +
                                                   " (covariance not positive semi-definite?)");
    return;
  }
  map_to_odom_.reset();  // the first update after it computes the new one
  last_status_ = "initialized";
}

void Mapping::onInitialPose(const msg::PoseWithCovarianceStamped& m) {
  const PoseInput in = fromMsg(m);
  const std::int64_t now = node_.nowNs();
  std::string problem = in.problem;
  if (problem.empty() && !in.frame_id.empty() && in.frame_id != p_.map_frame)
    problem = "frame '" + in.frame_id + "' is not " + p_.map_frame;
  if (!problem.empty()) {
    initial_pose_rejected_.note(now, problem);
    node_.log().warn("/initialpose refused: {}", problem);
    diagnostics_.forceUpdate();
    return;
  }
  const std::uint64_t rejected_before = initial_pose_rejected_.count;
  applyInitialPose(in.pose, in.covariance);
  if (initial_pose_rejected_.count != rejected_before) {
    diagnostics_.forceUpdate();
    return;
  }
  ++initial_poses_;
  node_.log().info("initial pose x {:.3f} m, y {:.3f} m, yaw {:.3f} rad from /initialpose",
                   in.pose.x, in.pose.y, in.pose.yaw);
}

void Mapping::publishMapToOdom(std::int64_t scan_stamp_ns) {
  const auto tolerance_ns = static_cast<std::int64_t>(std::llround(p_.transform_tolerance_s * 1e9));
  tf::StampedTransform t{p_.map_frame, p_.odom_frame, tf::TimePoint{scan_stamp_ns + tolerance_ns},
                         toTransform3(*map_to_odom_)};
  broadcaster_.send(t);
}

void Mapping::publishPose(std::int64_t stamp_ns) {
  const auto est = mcl_->estimate();
  toMsg(est.pose, est.covariance, stamp_ns, p_.map_frame, pose_msg_);
  pose_pub_->publish(pose_msg_);
  ++poses_published_;
}

void Mapping::publishMap() {
  if (slam_) grid_ = slam_->map();
  toMsg(grid_, node_.nowNs(), p_.map_frame, map_msg_);
  map_pub_->publish(map_msg_);
  ++maps_published_;
  map_dirty_ = false;
}

void Mapping::reportInput(DiagnosticStatusBuilder& s) {
  const std::int64_t now = node_.nowNs();
  s.add("received", scans_received_);
  s.add("rate_hz", static_cast<double>(window_scans_) / p_.diagnostics_period_s);
  window_scans_ = 0;
  if (last_scan_rx_ns_ != 0) {
    s.add("age_s", seconds(now - last_scan_rx_ns_));
  } else {
    s.add("age_s", "never");
  }
  s.add("used", scans_used_);
  s.add("dropped_before_clock", before_clock_);
  s.add("dropped_unknown_frame", unknown_frame_.count);
  if (unknown_frame_.count > 0) s.add("last_unknown_frame", unknown_frame_.detail);
  s.add("dropped_not_base_frame", not_base_frame_.count);
  tf_ros::addDiagnostics(s, scan_filter_->counters(), "tf_");
  s.add("tf_held", static_cast<std::uint64_t>(scan_filter_->size()));
  if (filter_drop_.count > 0) s.add("last_tf_drop", filter_drop_.detail);
  s.summary(DiagnosticLevel::Ok, "ok");
  if (scans_received_ == 0) {
    s.summary(DiagnosticLevel::Stale, "nothing received on " + node_.resolveTopic(p_.scan_topic));
  }
  if (unknown_frame_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "scan in an unknown frame: " + unknown_frame_.detail);
  if (not_base_frame_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "scan not in base frame: " + not_base_frame_.detail);
  if (filter_drop_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn,
                   "scan dropped waiting for odometry: " + filter_drop_.detail);
}

void Mapping::reportPoints(DiagnosticStatusBuilder& s) {
  const std::int64_t now = node_.nowNs();
  const std::uint64_t with = window_with_points_;
  const std::uint64_t without = window_without_points_;
  window_with_points_ = 0;
  window_without_points_ = 0;
  if (!points_sub_) {
    s.add("topic", "none");
    s.summary(DiagnosticLevel::Ok, "off (scan_points_topic empty): /scan's bins alone");
    return;
  }
  s.add("received", clouds_received_);
  if (last_cloud_rx_ns_ != 0) {
    s.add("age_s", seconds(now - last_cloud_rx_ns_));
  } else {
    s.add("age_s", "never");
  }
  s.add("used", clouds_used_);
  s.add("held", static_cast<std::uint64_t>(clouds_.size()));
  s.add("dropped_malformed", cloud_malformed_.count);
  if (cloud_malformed_.count > 0) s.add("last_malformed", cloud_malformed_.detail);
  s.add("dropped_not_base_frame", cloud_not_base_frame_.count);
  if (cloud_not_base_frame_.count > 0) s.add("last_not_base_frame", cloud_not_base_frame_.detail);
  s.add("points_non_finite", points_non_finite_);
  s.add("points_out_of_band", points_out_of_band_);
  s.add("points_in_band", points_in_band_);
  s.add("band_m", formatDiagnosticValue(p_.slam_points_min_z_m) + " .. " +
                      formatDiagnosticValue(p_.slam_points_max_z_m));
  s.add("scans_with_points", scans_with_points_);
  s.add("scans_without_points", scans_without_points_);
  s.add("scans_waiting", static_cast<std::uint64_t>(ready_.size()));
  const bool arriving =
      last_cloud_rx_ns_ != 0 && std::abs(seconds(now - last_cloud_rx_ns_)) <= kPointsArrivingS;
  s.summary(DiagnosticLevel::Ok, "ok");
  if (last_cloud_rx_ns_ == 0) {
    s.summary(DiagnosticLevel::Ok, "nothing usable received on " +
                                       node_.resolveTopic(p_.scan_points_topic) +
                                       ": /scan's bins alone");
  } else if (!arriving) {
    s.summary(DiagnosticLevel::Ok,
              "no cloud for " + formatDiagnosticValue(kPointsArrivingS) + " s: /scan's bins alone");
  } else if (with + without > 0 &&
             static_cast<double>(without) >
                 kWithoutPointsWarnRatio * static_cast<double>(with + without)) {
    s.summary(DiagnosticLevel::Warn, "scans without their points: " + std::to_string(without) +
                                         " of " + std::to_string(with + without));
  }
  if (cloud_malformed_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "malformed cloud: " + cloud_malformed_.detail);
  if (cloud_not_base_frame_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn,
                   "cloud not in base frame: " + cloud_not_base_frame_.detail);
}

void Mapping::reportOdometry(DiagnosticStatusBuilder& s) {
  const std::int64_t now = node_.nowNs();
  s.add("odometry_backwards", odometry_backwards_.count);
  if (odometry_backwards_.count > 0) s.add("last_backwards", odometry_backwards_.detail);
  s.add("time_offset_s", seconds(time_offset_ns_));
  s.add("lookup_failed", no_odometry_.count);
  if (no_odometry_.count > 0) s.add("last_lookup_error", no_odometry_.detail);
  if (slam_) {
    s.add("covariance_topic",
          p_.odometry_topic.empty() ? std::string("none") : node_.resolveTopic(p_.odometry_topic));
    s.add("covariance_received", odometry_received_);
  }
  s.summary(DiagnosticLevel::Ok, "ok");
  if (odometry_backwards_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn,
                   "odometry went back in time: " + odometry_backwards_.detail);
  if (no_odometry_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "odometry lookup failed: " + no_odometry_.detail);
}

void Mapping::reportInitialPose(DiagnosticStatusBuilder& s) {
  const std::int64_t now = node_.nowNs();
  s.add("accepted", initial_poses_);
  s.add("rejected", initial_pose_rejected_.count);
  if (initial_pose_rejected_.count > 0) s.add("last_rejection", initial_pose_rejected_.detail);
  s.summary(DiagnosticLevel::Ok, "ok");
  if (initial_pose_rejected_.recent(now, kRecentS))
    s.mergeSummary(DiagnosticLevel::Warn, "/initialpose refused: " + initial_pose_rejected_.detail);
}

void Mapping::reportEstimator(DiagnosticStatusBuilder& s) {
  s.add("mode", mcl_ ? "localization" : "slam");
  s.add("status", last_status_);
  s.add("updates", updates_);
  s.add("maps_published", maps_published_);
  s.add("map_cells", std::to_string(grid_.width) + " x " + std::to_string(grid_.height));
  if (slam_) {
    const auto& c = slam_->counters();
    s.add("scans", c.scans);
    s.add("matched", c.matched);
    s.add("odometry_only", c.odometry_only);
    s.add("rejected", c.rejected);
    s.add("map_updates", c.map_updates);
    const auto pose = slam_->pose();
    s.add("x_m", pose.x);
    s.add("y_m", pose.y);
    s.add("yaw_rad", pose.yaw);
    if (!slam_->initialized()) {
      s.summary(DiagnosticLevel::Warn, "no scan yet");
    } else {
      s.summary(DiagnosticLevel::Ok, "mapping");
    }
    return;
  }
  s.add("poses_published", poses_published_);
  if (!mcl_->initialized()) {
    s.summary(DiagnosticLevel::Warn,
              "waiting for an initial pose (/initialpose or "
              "initial_pose.mode)");
    return;
  }
  const auto est = mcl_->estimate();
  const double spread_m = std::sqrt(std::max(0.0, est.covariance(0, 0) + est.covariance(1, 1)));
  s.add("particles", static_cast<std::uint64_t>(mcl_->particles().size()));
  s.add("x_m", est.pose.x);
  s.add("y_m", est.pose.y);
  s.add("yaw_rad", est.pose.yaw);
  s.add("spread_m", spread_m);
  s.add("std_yaw_rad", std::sqrt(std::max(0.0, est.covariance(2, 2))));
  s.add("clusters", static_cast<std::uint64_t>(est.clusters));
  s.add("cluster_weight", est.cluster_weight);
  s.add("beams_used", static_cast<std::uint64_t>(last_report_.beams_used));
  s.add("injection_ratio", last_report_.injection_ratio);
  if (spread_m > kUnsureSpreadM) {
    s.summary(DiagnosticLevel::Warn,
              "unsure: position spread " + formatDiagnosticValue(spread_m) + " m");
  } else {
    s.summary(DiagnosticLevel::Ok, "localized");
  }
}

}  // namespace amr::mapping
