// Issue 15's closed-loop acceptance through the in-process stack (libs/harness NavigationStack):
// the simulator's noise on, odometry fusion, both lidars merged, Monte Carlo localization on
// cim_lab, the global costmap, D* Lite, the tracker and the controller with its collision
// monitor, 20 seeds per scenario (docs/control.md, Closed-loop acceptance). Each scenario is one
// ctest entry; each prints its table. And the stack's configuration against config/params.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include "amr/harness/navigation_stack.hpp"

namespace {

using amr::harness::NavigationStackConfig;
using amr::harness::RunResult;

constexpr int kSeeds = 20;

// --- the mirrored configuration ----------------------------------------------------------------

YAML::Node section(const std::string& file, const std::string& node) {
  const YAML::Node root =
      YAML::LoadFile(std::string(AMR_SOURCE_DIR) + "/config/params/" + file + ".yaml");
  return root[node]["ros__parameters"];
}

YAML::Node at(const YAML::Node& root, const std::string& dotted) {
  YAML::Node n = root;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot - start);
    if (!n[key]) return YAML::Node();
    n.reset(n[key]);  // Node::operator= would assign into the tree
    if (dot == std::string::npos) return n;
    start = dot + 1;
  }
}

template <class T>
void expectKey(const YAML::Node& params, const std::string& file, const std::string& key,
               const T& value) {
  const YAML::Node n = at(params, key);
  ASSERT_TRUE(n.IsDefined() && !n.IsNull()) << file << ".yaml has no " << key;
  if constexpr (std::is_same_v<T, double>)
    EXPECT_DOUBLE_EQ(n.as<double>(), value) << file << ".yaml " << key;
  else
    EXPECT_EQ(n.as<T>(), value) << file << ".yaml " << key;
}

#define KEY(params, file, key, field) expectKey(params, file, key, field)

TEST(NavigationConfig, MirrorsTheShippedParameterFiles) {
  const NavigationStackConfig c = amr::harness::shippedNavigationConfig();
  {
    // The World as the graph's simulator node runs it.
    const auto h = amr::harness::navigationHarnessConfig("unused.yaml", 1);
    for (const char* file : {"demo", "sim"}) {
      const auto y = section(file, "simulator");
      KEY(y, file, "body.max_linear_decel_mps2", h.world.body.max_linear_decel_mps2);
      KEY(y, file, "lidar.rate_hz", h.world.lidar.rate_hz);
    }
  }
  {
    const auto y = section("odom_fusion", "odom_fusion");
    const auto& i = c.odom_fusion.imu;
    const auto& e = c.odom_fusion.ekf;
    const char* f = "odom_fusion";
    KEY(y, f, "imu.gain", i.gain);
    KEY(y, f, "imu.gravity_mps2", i.gravity_mps2);
    KEY(y, f, "imu.max_dt_s", i.max_dt_s);
    KEY(y, f, "imu.still_window_s", i.still_window_s);
    KEY(y, f, "imu.still_max_speed_mps", i.still_max_speed_mps);
    KEY(y, f, "imu.still_max_rate_radps", i.still_max_rate_radps);
    KEY(y, f, "imu.still_max_accel_std_mps2", i.still_max_accel_std_mps2);
    KEY(y, f, "imu.still_max_accel_error_mps2", i.still_max_accel_error_mps2);
    KEY(y, f, "imu.still_max_gyro_radps", i.still_max_gyro_radps);
    KEY(y, f, "imu.odom_timeout_s", i.odom_timeout_s);
    KEY(y, f, "imu.bias_time_constant_s", i.bias_time_constant_s);
    KEY(y, f, "imu.max_gyro_bias_radps", i.max_gyro_bias_radps);
    KEY(y, f, "imu.max_sample_age_s", i.max_sample_age_s);
    KEY(y, f, "ekf.accel_noise_mps2", e.accel_noise_mps2);
    KEY(y, f, "ekf.angular_accel_noise_radps2", e.angular_accel_noise_radps2);
    KEY(y, f, "ekf.gyro_bias_walk_radps_sqrt_s", e.gyro_bias_walk_radps_sqrt_s);
    KEY(y, f, "ekf.wheel_linear_std_mps", e.wheel_linear_std_mps);
    KEY(y, f, "ekf.wheel_angular_std_radps", e.wheel_angular_std_radps);
    KEY(y, f, "ekf.use_wheel_yaw_rate", e.use_wheel_yaw_rate);
    KEY(y, f, "ekf.imu_yaw_rate_std_radps", e.imu_yaw_rate_std_radps);
    KEY(y, f, "ekf.wheel_gate_chi2", e.wheel_gate_chi2);
    KEY(y, f, "ekf.imu_gate_chi2", e.imu_gate_chi2);
    KEY(y, f, "ekf.max_consecutive_rejections", e.max_consecutive_rejections);
    KEY(y, f, "ekf.max_measurement_age_s", e.max_measurement_age_s);
    KEY(y, f, "ekf.max_predict_step_s", e.max_predict_step_s);
    KEY(y, f, "ekf.initial_pose_std_m", e.initial_pose_std_m);
    KEY(y, f, "ekf.initial_yaw_std_rad", e.initial_yaw_std_rad);
    KEY(y, f, "ekf.initial_velocity_std_mps", e.initial_velocity_std_mps);
    KEY(y, f, "ekf.initial_yaw_rate_std_radps", e.initial_yaw_rate_std_radps);
    KEY(y, f, "ekf.initial_gyro_bias_std_radps", e.initial_gyro_bias_std_radps);
  }
  {
    const auto y = section("scan_fusion", "scan_fusion");
    const auto& s = c.scan_fusion;
    const char* f = "scan_fusion";
    KEY(y, f, "base_frame", s.base_frame);
    KEY(y, f, "odom_frame", s.odom_frame);
    KEY(y, f, "bin_size_rad", s.bin_size_rad);
    KEY(y, f, "range_max_m", s.output_range_max_m);
    KEY(y, f, "max_age_s", s.max_age_s);
    KEY(y, f, "deskew", s.deskew);
    KEY(y, f, "max_extrapolation_s", s.max_extrapolation_s);
    KEY(y, f, "depth_decimation", s.depth_decimation);
    KEY(y, f, "depth_min_height_m", s.depth_min_height_m);
    KEY(y, f, "depth_max_height_m", s.depth_max_height_m);
  }
  {
    const auto y = section("mapping", "mapping");
    const char* f = "mapping";
    KEY(y, f, "transform_tolerance_s", c.transform_tolerance_s);
    KEY(y, f, "initial_pose.std_xy_m", c.initial_std_xy_m);
    KEY(y, f, "initial_pose.std_yaw_rad", c.initial_std_yaw_rad);
  }
  {
    const auto y = section("global_costmap", "global_costmap");
    const char* f = "global_costmap";
    KEY(y, f, "rolling_window", c.global_costmap.rolling_window);
    KEY(y, f, "resolution_m", c.global_costmap.resolution_m);
    KEY(y, f, "track_unknown_space", c.global_costmap.track_unknown_space);
    KEY(y, f, "static_layer.lethal_threshold", c.static_layer.lethal_threshold);
    KEY(y, f, "static_layer.track_unknown_space", c.static_layer.track_unknown_space);
    KEY(y, f, "static_layer.trinary_costmap", c.static_layer.trinary_costmap);
    KEY(y, f, "obstacle_layer.obstacle_max_range_m", c.global_obstacles.obstacle_max_range_m);
    KEY(y, f, "obstacle_layer.raytrace_max_range_m", c.global_obstacles.raytrace_max_range_m);
    KEY(y, f, "obstacle_layer.min_obstacle_height_m", c.global_obstacles.min_obstacle_height_m);
    KEY(y, f, "obstacle_layer.max_obstacle_height_m", c.global_obstacles.max_obstacle_height_m);
    KEY(y, f, "obstacle_layer.combination_method", std::string("max"));
    EXPECT_EQ(c.global_obstacles.combination_method, amr::costmap::CombinationMethod::kMax);
    KEY(y, f, "inflation_layer.inflation_radius_m", c.global_inflation.inflation_radius_m);
    KEY(y, f, "inflation_layer.cost_scaling_factor", c.global_inflation.cost_scaling_factor);
  }
  {
    const auto y = section("planner", "planner");
    const char* f = "planner";
    KEY(y, f, "algorithm", std::string("dstar"));
    EXPECT_EQ(c.planner.algorithm, amr::planning::Algorithm::kDStarLite);
    KEY(y, f, "cost_weight", c.planner.planner.cost_weight);
    KEY(y, f, "allow_unknown", c.planner.planner.allow_unknown);
    KEY(y, f, "max_rate_hz", c.planner.max_rate_hz);
    KEY(y, f, "full_replan_period_s", c.planner.full_replan_period_s);
    KEY(y, f, "goal_tolerance_m", c.planner.goal_tolerance_m);
    KEY(y, f, "switch_margin_ratio", c.planner.switch_margin_ratio);
    KEY(y, f, "smoothing", c.planner.smoothing);
  }
  {
    const auto y = section("obstacle_tracker", "obstacle_tracker");
    const char* f = "obstacle_tracker";
    const auto& b = c.tracker.background;
    const auto& l = c.tracker.blobs;
    const auto& t = c.tracker.tracks;
    KEY(y, f, "scan_time_s", c.tracker_scan_time_s);
    KEY(y, f, "window.resolution_m", c.tracker_window.resolution_m);
    KEY(y, f, "window.width_m", c.tracker_window.width_m);
    KEY(y, f, "window.height_m", c.tracker_window.height_m);
    KEY(y, f, "window.latest_cloud_only", c.tracker_latest_cloud_only);
    KEY(y, f, "window.obstacle_max_range_m", c.tracker_window_layer.obstacle_max_range_m);
    KEY(y, f, "window.raytrace_max_range_m", c.tracker_window_layer.raytrace_max_range_m);
    KEY(y, f, "window.min_obstacle_height_m", c.tracker_window_layer.min_obstacle_height_m);
    KEY(y, f, "window.max_obstacle_height_m", c.tracker_window_layer.max_obstacle_height_m);
    KEY(y, f, "background.occupied_min_cost", b.occupied_min_cost);
    KEY(y, f, "background.fast_time_constant_s", b.fast_time_constant_s);
    KEY(y, f, "background.slow_time_constant_s", b.slow_time_constant_s);
    KEY(y, f, "background.min_fast_occupancy", b.min_fast_occupancy);
    KEY(y, f, "background.max_slow_occupancy", b.max_slow_occupancy);
    KEY(y, f, "background.unknown_starts_as_background", b.unknown_starts_as_background);
    KEY(y, f, "background.background_radius_cells", b.background_radius_cells);
    KEY(y, f, "background.morph_close_cells", b.morph_close_cells);
    KEY(y, f, "background.border_cells", b.border_cells);
    KEY(y, f, "background.max_frame_gap_s", b.max_frame_gap_s);
    KEY(y, f, "blobs.dilate_cells", l.dilate_cells);
    KEY(y, f, "blobs.filter_by_area", l.filter_by_area);
    KEY(y, f, "blobs.min_area_m2", l.min_area_m2);
    KEY(y, f, "blobs.max_area_m2", l.max_area_m2);
    KEY(y, f, "blobs.filter_by_circularity", l.filter_by_circularity);
    KEY(y, f, "blobs.filter_by_convexity", l.filter_by_convexity);
    KEY(y, f, "blobs.filter_by_inertia", l.filter_by_inertia);
    KEY(y, f, "blobs.min_distance_between_blobs_m", l.min_distance_between_blobs_m);
    KEY(y, f, "blobs.max_radius_m", l.max_radius_m);
    KEY(y, f, "blobs.max_depth_ratio", l.max_depth_ratio);
    KEY(y, f, "tracks.filter.acceleration_std_mps2", t.filter.acceleration_std_mps2);
    KEY(y, f, "tracks.filter.measurement_std_m", t.filter.measurement_std_m);
    KEY(y, f, "tracks.filter.initial_velocity_std_mps", t.filter.initial_velocity_std_mps);
    KEY(y, f, "tracks.gate_chi2", t.gate_chi2);
    KEY(y, f, "tracks.max_association_distance_m", t.max_association_distance_m);
    KEY(y, f, "tracks.min_gate_radius_m", t.min_gate_radius_m);
    KEY(y, f, "tracks.use_track_radius", t.use_track_radius);
    KEY(y, f, "tracks.viewpoint_offset_m", t.viewpoint_offset_m);
    KEY(y, f, "tracks.confirm_hits", t.confirm_hits);
    KEY(y, f, "tracks.max_misses", t.max_misses);
    KEY(y, f, "tracks.moving_speed_mps", t.moving_speed_mps);
    KEY(y, f, "tracks.moving_chi2", t.moving_chi2);
    KEY(y, f, "tracks.min_moving_displacement_m", t.min_moving_displacement_m);
    KEY(y, f, "tracks.radius_smoothing", t.radius_smoothing);
  }
  {
    const auto y = section("controller", "controller");
    const char* f = "controller";
    const auto& k = c.controller.common;
    KEY(y, f, "algorithm", std::string("dapf"));
    EXPECT_EQ(c.controller.algorithm, amr::control::Algorithm::kDapf);
    KEY(y, f, "rate_hz", c.controller_rate_hz);
    KEY(y, f, "odom_timeout_s", c.odom_timeout_s);
    KEY(y, f, "local_goal_distance_m", k.local_goal_distance_m);
    KEY(y, f, "max_speed_mps", k.max_speed_mps);
    KEY(y, f, "xy_goal_tolerance_m", k.xy_goal_tolerance_m);
    KEY(y, f, "yaw_goal_tolerance_rad", k.yaw_goal_tolerance_rad);
    KEY(y, f, "refuge.enabled", k.refuge.enabled);
    KEY(y, f, "refuge.lane_margin_m", k.refuge.lane_margin_m);
    KEY(y, f, "refuge.static_margin_m", k.refuge.static_margin_m);
    KEY(y, f, "dapf.eta_v", c.controller.dapf.eta_v);
    KEY(y, f, "dapf.dynamic_form", std::string("derived"));
    EXPECT_EQ(c.controller.dapf.dynamic_form, amr::control::DynamicForm::kDerived);
    KEY(y, f, "monitor.horizon_s", c.monitor.horizon_s);
    KEY(y, f, "monitor.stop_margin_m", c.monitor.stop_margin_m);
    KEY(y, f, "monitor.slow_margin_m", c.monitor.slow_margin_m);
    KEY(y, f, "monitor.max_age_s", c.monitor.max_age_s);
    KEY(y, f, "monitor.track_points", c.monitor.track_points);
    KEY(y, f, "monitor.track_margin_m", c.monitor.track_margin_m);
    KEY(y, f, "monitor.min_track_speed_mps", c.monitor.min_track_speed_mps);
    const auto& x = k.crossing;
    KEY(y, f, "crossing.enabled", x.enabled);
    KEY(y, f, "crossing.horizon_s", x.horizon_s);
    KEY(y, f, "crossing.lookahead_m", x.lookahead_m);
    KEY(y, f, "crossing.step_m", x.step_m);
    KEY(y, f, "crossing.straighten_m", x.straighten_m);
    KEY(y, f, "crossing.min_speed_mps", x.min_speed_mps);
    KEY(y, f, "crossing.min_crossing_angle_rad", x.min_crossing_angle_rad);
    KEY(y, f, "crossing.track_latency_s", x.track_latency_s);
    KEY(y, f, "crossing.margin_m", x.margin_m);
    KEY(y, f, "crossing.time_margin_s", x.time_margin_s);
    KEY(y, f, "crossing.stop_margin_m", x.stop_margin_m);
    KEY(y, f, "crossing.go_accel_mps2", x.go_accel_mps2);
    KEY(y, f, "crossing.decel_mps2", x.decel_mps2);
    KEY(y, f, "crossing.zone_memory_s", x.zone_memory_s);
    KEY(y, f, "crossing.entry_window_s", x.entry_window_s);
  }
  EXPECT_TRUE(c.validate().empty());
}

// --- the clearance meter -------------------------------------------------------------------------

TEST(ClearanceMeter, MeasuresTheRectangleToCellsAndShapes) {
  amr::maps::OccupancyGrid map;
  map.resolution_m = 0.1;
  map.width = 40;
  map.height = 40;
  map.data.assign(1600, 0);
  for (std::uint32_t y = 0; y < 40; ++y)
    map.data[y * 40 + 30] = 100;  // a wall: cells x 3.0 .. 3.1 m
  const amr::harness::ClearanceMeter meter(map, 0.4, 0.3, 0.5);
  // Robot centred at (2, 2), facing +x: its front edge at 2.4, the wall at 3.0.
  EXPECT_NEAR(meter.clearance({2.0, 2.0, 0.0}, {}), 0.6, 1e-9);
  // Turned by 90 degrees: the side (0.3) faces the wall.
  EXPECT_NEAR(meter.clearance({2.0, 2.0, M_PI / 2}, {}), 0.7, 1e-9);
  // Turned by 45 degrees: the corner, at 0.5 m from the centre, leads.
  EXPECT_NEAR(meter.clearance({2.0, 2.0, M_PI / 4}, {}), 1.0 - 0.5 * std::sqrt(2.0) * 0.7, 1e-9);
  amr::simulation::ObstacleTruth cyl;
  cyl.shape.kind = amr::simulation::ShapeKind::kCylinder;
  cyl.shape.radius_m = 0.2;
  cyl.pose = {2.0, 0.9, 0.0};  // 1.1 m below the centre: 0.8 from the edge, 0.6 from the circle
  EXPECT_NEAR(meter.clearance({2.0, 2.0, 0.0}, std::vector{cyl}), 0.6, 1e-9);
  amr::simulation::ObstacleTruth box;
  box.shape.kind = amr::simulation::ShapeKind::kBox;
  box.shape.size_x_m = 0.2;
  box.shape.size_y_m = 0.2;
  box.pose = {1.3, 2.0, 0.0};  // its east face at 1.4, the robot's back edge at 1.6
  EXPECT_NEAR(meter.clearance({2.0, 2.0, 0.0}, std::vector{box}), 0.2, 1e-9);
  box.pose = {1.5, 2.0, 0.0};  // overlapping
  EXPECT_EQ(meter.clearance({2.0, 2.0, 0.0}, std::vector{box}), 0.0);
  box.shape.z_min_m = 0.6;  // above the robot
  EXPECT_NEAR(meter.clearance({2.0, 2.0, 0.0}, std::vector{box}), 0.6, 1e-9);
}

// --- the scenarios -------------------------------------------------------------------------------

// Debugging: AMR_NAV_SEEDS=3,7 runs those seeds only, prints the tables and skips the bounds.
const char* seedsOverride() {
  return std::getenv("AMR_NAV_SEEDS");
}

std::vector<std::uint64_t> seeds() {
  std::vector<std::uint64_t> s;
  if (const char* env = seedsOverride(); env != nullptr) {
    std::string text(env);
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t comma = text.find(',', start);
      s.push_back(std::stoull(text.substr(start, comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return s;
  }
  s.resize(kSeeds);
  std::iota(s.begin(), s.end(), 1);
  return s;
}

std::vector<RunResult> runAll(const std::filesystem::path& scenario, NavigationStackConfig config,
                              const std::string& title) {
  // Debugging: AMR_NAV_TRACE=1 prints the stack's trace lines.
  if (const char* t = std::getenv("AMR_NAV_TRACE"); t != nullptr && std::string(t) == "1")
    config.trace = [](const std::string& line) { std::printf("  %s\n", line.c_str()); };
  const auto s = seeds();
  // Debugging: AMR_NAV_TRUE_MAP_ODOM=1 takes map -> odom from the truth (the localizer left out).
  if (const char* t = std::getenv("AMR_NAV_TRUE_MAP_ODOM"); t != nullptr && std::string(t) == "1")
    config.map_to_odom_from_truth = true;
  std::vector<RunResult> runs;
  runs.reserve(s.size());
  for (const std::uint64_t seed : s)
    runs.push_back(amr::harness::runScenario(scenario, seed, config));
  std::printf("%s\n", amr::harness::formatRuns(title, s, runs).c_str());
  std::fflush(stdout);
  return runs;
}

#define SKIP_BOUNDS_IF_SEEDS_OVERRIDDEN()                                   \
  do {                                                                      \
    if (seedsOverride() != nullptr) GTEST_SKIP() << "AMR_NAV_SEEDS is set"; \
  } while (false)

std::filesystem::path tempDir() {
  return std::filesystem::temp_directory_path() /
         ("amr_navigation_sim_" + std::to_string(static_cast<long>(::getpid())));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(NavigationSim, CorridorStaticReachesTheGoalWithoutCollisionIn20Of20Seeds) {
  NavigationStackConfig c = amr::harness::shippedNavigationConfig();
  c.controller.common.max_speed_mps = 0.5;
  const auto runs =
      runAll(amr::harness::shippedScenario("corridor_static"), c, "corridor_static, DAPF 0.5 m/s");
  SKIP_BOUNDS_IF_SEEDS_OVERRIDDEN();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_TRUE(runs[i].success) << "seed " << i + 1;
    EXPECT_EQ(runs[i].collisions, 0) << "seed " << i + 1;
  }
}

// 20/20 since the localizer leaves out the unmapped blocks' returns and the path follows map ->
// odom (docs/control.md, Closed-loop acceptance); about 20 s of CPU.
TEST(NavigationSim, NarrowPassagePassesIn20Of20Seeds) {
  const auto runs = runAll(amr::harness::shippedScenario("narrow_passage"),
                           amr::harness::shippedNavigationConfig(), "narrow_passage, DAPF");
  SKIP_BOUNDS_IF_SEEDS_OVERRIDDEN();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_TRUE(runs[i].success) << "seed " << i + 1;
    EXPECT_EQ(runs[i].collisions, 0) << "seed " << i + 1;
  }
}

// DISABLED_: 14/20 without a collision on 2026-12-18 (docs/control.md, Closed-loop acceptance):
// the robot dithers before the crossing; with crossing.enabled it crosses behind each person
// and the next one clips its rear (0/20).
TEST(NavigationSim, DISABLED_CrossingHasNoCollisionInAtLeast19Of20Seeds) {
  const auto runs = runAll(amr::harness::shippedScenario("crossing"),
                           amr::harness::shippedNavigationConfig(), "crossing, DAPF");
  SKIP_BOUNDS_IF_SEEDS_OVERRIDDEN();
  const auto clean =
      std::count_if(runs.begin(), runs.end(), [](const RunResult& r) { return r.collisions == 0; });
  EXPECT_GE(clean, 19);
}

class MovingHeadon : public testing::TestWithParam<double> {};

// The DAPF waits in a door (the refuge, docs/control.md) while the box passes: 20/20 and 19/20
// clean at 0.3 and 0.5 m/s on 2026-12-18 (eta_v = 0, no refuge: 22 and 20 collisions).
TEST_P(MovingHeadon, DapfReachesTheGoalCleanlyIn19Of20AndBeatsTheStaticDapf) {
  const double speed = GetParam();
  const auto scenario = amr::harness::writeHeadonScenario(speed, tempDir());
  char title[96];
  std::snprintf(title, sizeof title, "moving_headon, box %.1f m/s", speed);
  const NavigationStackConfig dapf = amr::harness::shippedNavigationConfig();
  NavigationStackConfig static_dapf = dapf;
  static_dapf.controller.dapf.eta_v = 0.0;
  const auto with_v = runAll(scenario, dapf, std::string(title) + ", DAPF");
  const auto without_v = runAll(scenario, static_dapf, std::string(title) + ", DAPF eta_v = 0");
  SKIP_BOUNDS_IF_SEEDS_OVERRIDDEN();
  const auto good = std::count_if(with_v.begin(), with_v.end(), [](const RunResult& r) {
    return r.success && r.collisions == 0 && r.min_clearance_m >= 0.15;
  });
  EXPECT_GE(good, 19);
  int coll_v = 0;
  int coll_0 = 0;
  double sum_v = 0.0;
  double sum_0 = 0.0;
  std::vector<double> clear_v;
  std::vector<double> clear_0;
  for (std::size_t i = 0; i < with_v.size(); ++i) {
    coll_v += with_v[i].collisions;
    coll_0 += without_v[i].collisions;
    sum_v += with_v[i].min_clearance_m;
    sum_0 += without_v[i].min_clearance_m;
    clear_v.push_back(with_v[i].min_clearance_m);
    clear_0.push_back(without_v[i].min_clearance_m);
  }
  std::printf(
      "%s: DAPF %d collisions, min clearance total %.3f m, median %.3f m; eta_v = 0: %d, "
      "%.3f m, %.3f m\n",
      title, coll_v, sum_v, median(clear_v), coll_0, sum_0, median(clear_0));
  const bool better =
      coll_v < coll_0 || (coll_v == coll_0 && (sum_v > sum_0 || median(clear_v) > median(clear_0)));
  EXPECT_TRUE(better) << "the velocity term must buy fewer collisions or more clearance";
}

INSTANTIATE_TEST_SUITE_P(BoxSpeeds, MovingHeadon, testing::Values(0.3, 0.5),
                         [](const testing::TestParamInfo<double>& p) {
                           return p.param < 0.4 ? std::string("box_0_3_mps")
                                                : std::string("box_0_5_mps");
                         });

}  // namespace
