#include "simulator_node.hpp"

#include <algorithm>
#include <cmath>
#include <system_error>
#include <utility>

#include "amr/maps/map_io.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/runtime/config_path.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/simulation/robot_config.hpp"
#include "amr/simulation/scenario.hpp"

namespace amr::simulator {

namespace {

using namespace std::chrono_literals;

// At most this many steps per executor wake-up, so /cmd_vel is read between bursts.
constexpr int kMaxStepsPerTick = 20;
// When the CPU cannot keep up by more than this much wall time, the lost time is let go (the
// run slows down instead of bursting to catch up).
constexpr std::chrono::milliseconds kMaxLag = 100ms;
constexpr std::chrono::milliseconds kMinTickPeriod = 1ms;
// A real-time factor measured over less wall time than this (a forced /diagnostics update right
// after a periodic one) is too noisy: the previous measurement is kept.
constexpr double kMinRateWindowS = 0.2;
constexpr Duration kProgressPeriod = 5s;

void declareWorld(params::Registry& r, simulation::WorldParams& w) {
  r.declare("strict_scenario", w.strict_scenario,
            {.description = "refuse a scenario that does not fit its map (start outside it or in "
                            "a wall or obstacle, a goal outside it or in a wall, an obstacle "
                            "that never reaches it); false: warn and run"});
  auto lidar = r.group("lidar");
  lidar.declare("enabled", w.lidar.enabled, {.description = "publish /scan_front and /scan_rear"});
  lidar.declare(
      "rate_hz", w.lidar.rate_hz,
      {.description = "scans per second per lidar", .unit = "Hz", .min = 0.1, .max = 100.0});
  lidar.declare(
      "range_min_m", w.lidar.range_min_m,
      {.description = "closer hits read -inf (REP-117)", .unit = "m", .min = 0.0, .max = 10.0});
  lidar.declare(
      "range_max_m", w.lidar.range_max_m,
      {.description = "farther: no return (+inf)", .unit = "m", .min = 0.1, .max = 100.0});
  lidar.declare("angle_increment_rad", w.lidar.angle_increment_rad,
                {.description = "beam spacing", .unit = "rad", .min = 1e-4, .max = 0.5});
  lidar.declare("range_noise_std_m", w.lidar.range_noise_std_m,
                {.description = "Gaussian range noise", .unit = "m", .min = 0.0, .max = 1.0});
  lidar.declare("dropout_probability", w.lidar.dropout_probability,
                {.description = "per beam chance of no return", .min = 0.0, .max = 1.0});

  auto camera = r.group("camera");
  camera.declare("enabled", w.camera.enabled,
                 {.description = "publish the front and rear depth images"});
  camera.declare("width_px", w.camera.width_px,
                 {.description = "image width", .unit = "px", .min = 2, .max = 1280});
  camera.declare("height_px", w.camera.height_px,
                 {.description = "image height", .unit = "px", .min = 2, .max = 720});
  camera.declare(
      "hfov_rad", w.camera.hfov_rad,
      {.description = "horizontal field of view", .unit = "rad", .min = 0.1, .max = 3.0});
  camera.declare("vfov_rad", w.camera.vfov_rad,
                 {.description = "vertical field of view", .unit = "rad", .min = 0.1, .max = 3.0});
  camera.declare(
      "rate_hz", w.camera.rate_hz,
      {.description = "images per second per camera", .unit = "Hz", .min = 0.1, .max = 90.0});
  camera.declare("range_min_m", w.camera.range_min_m,
                 {.description = "closer: 0 (no data)", .unit = "m", .min = 0.0, .max = 10.0});
  camera.declare("range_max_m", w.camera.range_max_m,
                 {.description = "farther: 0 (no data)", .unit = "m", .min = 0.1, .max = 65.0});
  camera.declare("noise_std_m_at_1m", w.camera.noise_std_m_at_1m,
                 {.description = "depth noise std at 1 m (grows with z^2)",
                  .unit = "m",
                  .min = 0.0,
                  .max = 1.0});
  camera.declare("sees_floor", w.camera.sees_floor,
                 {.description = "render the floor like a real D435i"});

  auto imu = r.group("imu");
  imu.declare("enabled", w.imu.enabled, {.description = "publish /imu"});
  imu.declare("rate_hz", w.imu.rate_hz,
              {.description = "IMU samples per second", .unit = "Hz", .min = 1.0, .max = 1000.0});
  imu.declare("gyro_noise_std_radps", w.imu.gyro_noise_std_radps,
              {.description = "white gyro noise", .unit = "rad/s", .min = 0.0, .max = 1.0});
  imu.declare(
      "gyro_bias_walk_std_radps_sqrt_s", w.imu.gyro_bias_walk_std_radps_sqrt_s,
      {.description = "gyro bias random walk", .unit = "rad/s/sqrt(s)", .min = 0.0, .max = 1.0});
  imu.declare("gyro_bias_time_constant_s", w.imu.gyro_bias_time_constant_s,
              {.description = "bias pull-back time constant", .unit = "s", .min = 1.0, .max = 1e6});
  imu.declare("gyro_bias_limit_radps", w.imu.gyro_bias_limit_radps,
              {.description = "bias clamp", .unit = "rad/s", .min = 0.0, .max = 1.0});
  imu.declare(
      "initial_gyro_bias_radps", w.imu.initial_gyro_bias_radps,
      {.description = "z gyro bias at the start", .unit = "rad/s", .min = -1.0, .max = 1.0});
  imu.declare(
      "accel_noise_std_mps2", w.imu.accel_noise_std_mps2,
      {.description = "white accelerometer noise", .unit = "m/s^2", .min = 0.0, .max = 10.0});
  imu.declare(
      "gravity_mps2", w.imu.gravity_mps2,
      {.description = "gravity in the accelerometer", .unit = "m/s^2", .min = 0.0, .max = 20.0});

  auto odom = r.group("odometry");
  odom.declare("enabled", w.odometry.enabled, {.description = "publish /odom, /joint_states, tf"});
  odom.declare(
      "rate_hz", w.odometry.rate_hz,
      {.description = "encoder samples per second", .unit = "Hz", .min = 1.0, .max = 1000.0});
  odom.declare("slip_noise_std_fraction", w.odometry.slip_noise_std_fraction,
               {.description = "per wheel rotation error (fraction)", .min = 0.0, .max = 0.5});
  odom.declare("wheel_scale_error_std_fraction", w.odometry.wheel_scale_error_std_fraction,
               {.description = "per wheel systematic scale error, drawn once per run (fraction)",
                .min = 0.0,
                .max = 0.2});
  auto cov = odom.group("covariance");
  cov.declare(
      "translation_variance_m2_per_m", w.odometry.covariance.translation_variance_m2_per_m,
      {.description = "pose variance growth per metre", .unit = "m^2/m", .min = 0.0, .max = 1.0});
  cov.declare("rotation_variance_rad2_per_rad",
              w.odometry.covariance.rotation_variance_rad2_per_rad,
              {.description = "heading variance growth per radian turned",
               .unit = "rad^2/rad",
               .min = 0.0,
               .max = 1.0});
  cov.declare("rotation_variance_rad2_per_m", w.odometry.covariance.rotation_variance_rad2_per_m,
              {.description = "heading variance growth per metre",
               .unit = "rad^2/m",
               .min = 0.0,
               .max = 1.0});

  auto body = r.group("body");
  body.declare(
      "max_linear_accel_mps2", w.body.max_linear_accel_mps2,
      {.description = "body x/y acceleration limit", .unit = "m/s^2", .min = 0.01, .max = 20.0});
  body.declare("max_linear_decel_mps2", w.body.max_linear_decel_mps2,
               {.description = "body x/y braking limit (slower, not reversing)",
                .unit = "m/s^2",
                .min = 0.01,
                .max = 20.0});
  body.declare(
      "max_angular_accel_radps2", w.body.max_angular_accel_radps2,
      {.description = "yaw acceleration limit", .unit = "rad/s^2", .min = 0.01, .max = 50.0});
  body.declare("cmd_timeout_s", w.body.cmd_timeout_s,
               {.description = "the base stops when /cmd_vel is older",
                .unit = "s",
                .min = 0.01,
                .max = 10.0});
  auto limits = body.group("limits");
  limits.declare("max_vx_mps", w.body.limits.max_vx_mps,
                 {.description = "forward speed limit", .unit = "m/s", .min = 0.01, .max = 10.0});
  limits.declare("max_vy_mps", w.body.limits.max_vy_mps,
                 {.description = "sideways speed limit", .unit = "m/s", .min = 0.01, .max = 10.0});
  limits.declare("max_wz_radps", w.body.limits.max_wz_radps,
                 {.description = "yaw rate limit", .unit = "rad/s", .min = 0.01, .max = 20.0});
  limits.declare("max_wheel_speed_radps", w.body.limits.max_wheel_speed_radps,
                 {.description = "wheel speed limit", .unit = "rad/s", .min = 0.01, .max = 200.0});

  r.declare("wall_height_m", w.wall_height_m,
            {.description = "map walls are extruded to this height (cameras)",
             .unit = "m",
             .min = 0.01,
             .max = 20.0});
}

robot_model::RobotModel loadModel(const std::string& configured) {
  const std::filesystem::path path = resolveConfigPath(configured, AMR_SOURCE_DIR);
  try {
    return robot_model::loadUrdfFile(path);
  } catch (const robot_model::RobotModelError& e) {
    throw ConfigError(std::string("robot_description_file: ") + e.what());
  }
}

simulation::World makeWorld(const Simulator::Params& p) {
  simulation::ScenarioSpec scenario;
  try {
    scenario = simulation::loadScenario(resolveConfigPath(p.scenario_file, AMR_SOURCE_DIR));
  } catch (const simulation::ScenarioError& e) {
    throw ConfigError(std::string("scenario_file: ") + e.what());
  }
  if (p.seed >= 0) scenario.seed = static_cast<std::uint64_t>(p.seed);
  const robot_model::RobotModel model = loadModel(p.robot_description_file);
  simulation::RobotConfig robot;
  try {
    robot = simulation::robotConfigFromModel(model);
  } catch (const robot_model::RobotModelError& e) {
    throw ConfigError(std::string("robot_description_file: ") + e.what());
  }
  maps::OccupancyGrid map;
  try {
    map = maps::loadMap(scenario.map_yaml);
  } catch (const maps::MapError& e) {
    throw ConfigError(std::string("scenario map: ") + e.what());
  }
  try {
    return simulation::World(p.world, robot, std::move(map), scenario);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("world: ") + e.what());
  } catch (const simulation::ScenarioError& e) {
    throw ConfigError(std::string("scenario_file ") + p.scenario_file + ": " + e.what());
  }
}

std::int64_t periodNs(double hz) {
  return std::llround(1e9 / hz);
}

}  // namespace

std::vector<std::string> rewriteRateFlag(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  out.reserve(args.size());
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--") {  // everything after belongs to the node as is
      out.insert(out.end(), args.begin() + static_cast<std::ptrdiff_t>(i), args.end());
      break;
    }
    if (a == "--rate" && i + 1 >= args.size()) {
      throw UsageError("--rate needs a value: the real-time factor, e.g. --rate 4");
    }
    if (a == "--rate") {
      out.emplace_back("--param");
      out.push_back("rate:=" + args[++i]);
    } else if (a.rfind("--rate=", 0) == 0) {
      out.emplace_back("--param");
      out.push_back("rate:=" + a.substr(7));
    } else {
      out.push_back(a);
    }
  }
  return out;
}

std::vector<std::string> Simulator::Params::validate() const {
  std::vector<std::string> errors = world.validate();
  if (scenario_file.empty()) errors.emplace_back("scenario_file must not be empty");
  if (robot_description_file.empty()) {
    errors.emplace_back("robot_description_file must not be empty");
  }
  if (use_sim_time) errors.emplace_back("use_sim_time must be false: the simulator is the clock");
  if (map_frame_id.empty() || odom_frame_id.empty() || base_frame_id.empty()) {
    errors.emplace_back("map_frame_id, odom_frame_id and base_frame_id must not be empty");
  }
  if (odom_frame_id == base_frame_id || map_frame_id == odom_frame_id) {
    errors.emplace_back("map_frame_id, odom_frame_id and base_frame_id must differ");
  }
  const double fastest_sensor_hz =
      std::max({world.lidar.rate_hz, world.camera.rate_hz, world.imu.rate_hz,
                world.odometry.rate_hz, ground_truth_rate_hz, obstacles_rate_hz});
  if (step_hz < fastest_sensor_hz) {
    errors.emplace_back("step_hz must be at least the fastest sensor or truth rate");
  }
  return errors;
}

void Simulator::declareParams(params::Registry& r, Params& p) {
  r.declare("scenario_file", p.scenario_file,
            {.description = "scenario YAML (config/scenarios); relative paths are tried against "
                            "the working directory, then the repository"});
  r.declare("robot_description_file", p.robot_description_file,
            {.description = "URDF with the sensor mounts; relative paths as scenario_file"});
  r.declare("step_hz", p.step_hz,
            {.description = "fixed world steps per simulated second",
             .unit = "Hz",
             .min = 10.0,
             .max = 2000.0});
  r.declare("rate", p.rate,
            {.description = "real-time factor: simulated seconds per wall second (also --rate X); "
                            "the CPU may make it slower, never faster",
             .min = 0.01,
             .max = 1000.0});
  r.declare("publish_clock", p.publish_clock, {.description = "publish /clock every step"});
  r.declare("clock_start_s", p.clock_start_s,
            {.description = "sim time of the scenario start; every stamp is clock_start_s + t",
             .unit = "s",
             .min = 0.0,
             .max = 2e9});
  r.declare("seed", p.seed,
            {.description = "noise seed; -1 uses the scenario's seed", .min = -1.0, .max = 9e15});
  r.declare("ground_truth_rate_hz", p.ground_truth_rate_hz,
            {.description = "/sim/ground_truth rate (sim time)",
             .unit = "Hz",
             .min = 0.1,
             .max = 1000.0});
  r.declare(
      "obstacles_rate_hz", p.obstacles_rate_hz,
      {.description = "/sim/obstacles rate (sim time)", .unit = "Hz", .min = 0.1, .max = 1000.0});
  r.declare("publish_odom_tf", p.publish_odom_tf,
            {.description = "publish odom -> base_footprint on /tf from the encoder odometry"});
  r.declare("map_frame_id", p.map_frame_id, {.description = "frame of the ground truth"});
  r.declare("odom_frame_id", p.odom_frame_id, {.description = "frame of /odom"});
  r.declare("base_frame_id", p.base_frame_id, {.description = "robot frame of /odom and truth"});
  r.declare("use_sim_time", p.use_sim_time,
            {.description = "must stay false: the simulator publishes /clock"});
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
  declareWorld(r, p.world);
}

Simulator::Simulator(Node& node, const Params& params)
    : node_(node),
      params_(params),
      world_(makeWorld(params)),
      dt_ns_(periodNs(params.step_hz)),
      clock_offset_ns_(std::llround(params.clock_start_s * 1e9)),
      truth_period_ns_(periodNs(params.ground_truth_rate_hz)),
      obstacles_period_ns_(periodNs(params.obstacles_rate_hz)),
      diagnostics_(node, params.diagnostics_period_s, "simulation") {
  for (const auto& problem : world_.scenarioWarnings())
    node.log().warn("scenario: {} (strict_scenario is false)", problem);
  scan_pubs_[0] = node.createPublisher(topics::kScanFront);
  scan_pubs_[1] = node.createPublisher(topics::kScanRear);
  depth_pubs_[0] = node.createPublisher(topics::kDepthFront);
  depth_pubs_[1] = node.createPublisher(topics::kDepthRear);
  info_pubs_[0] = node.createPublisher(topics::kDepthFrontInfo);
  info_pubs_[1] = node.createPublisher(topics::kDepthRearInfo);
  imu_pub_ = node.createPublisher(topics::kImu);
  odom_pub_ = node.createPublisher(topics::kOdom);
  joint_pub_ = node.createPublisher(topics::kJointStates);
  if (params_.publish_clock) clock_pub_ = node.createPublisher(topics::kClock);
  truth_pub_ = node.createPublisher(topics::kSimGroundTruth);
  obstacles_pub_ = node.createPublisher(topics::kSimObstacles);
  events_pub_ = node.createPublisher(topics::kSimEvents);
  if (params_.publish_odom_tf)
    tf_broadcaster_ = std::make_unique<tf_ros::TransformBroadcaster>(node);
  cmd_sub_ = node.createSubscription(
      topics::kCmdVel, [this](const msg::Twist& t, const dds::SampleInfo&) { onCmdVel(t); });
  // Status "<node>: simulation", stamped in sim time like everything the simulator publishes.
  diagnostics_.setStampClock([this] { return stamp(world_.timeNs()); });
  diagnostics_.add("simulation", [this](DiagnosticStatusBuilder& s) { diagnose(s); });

  const auto tick = std::max<Duration>(
      kMinTickPeriod, Duration(std::llround(static_cast<double>(dt_ns_) / params_.rate)));
  node.createTimer(tick, [this] { onTick(); });
  node.createTimer(kProgressPeriod, [this] { logProgress(); });

  const simulation::ScenarioSpec& s = world_.scenario();
  node_.log().info("scenario '{}' ({} obstacles, map {}), seed {}: {} Hz steps at x{} real time",
                   s.name, s.obstacles.size(), s.map_yaml.string(), s.seed, params_.step_hz,
                   params_.rate);
  node_.log().info("start ({:.2f}, {:.2f}, {:.2f}), {} goal(s); sim time starts at {} s", s.start.x,
                   s.start.y, s.start.yaw, s.goals.size(), params_.clock_start_s);
  // Time 0 is published at once so use_sim_time nodes start from the scenario start.
  if (clock_pub_) clock_pub_->publish(toClockMsg(stamp(world_.timeNs())));
  publishTruth(world_.timeNs());
}

void Simulator::onCmdVel(const msg::Twist& twist) {
  ++counters_.commands;
  const tf_ros::PlanarCommand command = tf_ros::fromMsg(twist);
  if (!command.twist) {
    ++counters_.rejected_commands;
    const bool changed = !last_command_rejected_ || command.rejection != last_command_rejection_;
    last_command_rejected_ = true;
    last_command_rejection_ = command.rejection;
    if (changed) {
      node_.log().warn("/cmd_vel rejected: {} (the robot keeps its last valid command)",
                       command.rejection);
      diagnostics_.forceUpdate();
    }
    return;
  }
  world_.setCommand(*command.twist);
  if (last_command_rejected_) {
    last_command_rejected_ = false;
    diagnostics_.forceUpdate();
  }
}

void Simulator::onTick() {
  const auto now = std::chrono::steady_clock::now();
  if (!anchored_) {
    anchored_ = true;
    wall_anchor_ = now;
    sim_anchor_ns_ = world_.timeNs();
    window_wall_ = now;
    window_sim_ns_ = sim_anchor_ns_;
  }
  const auto wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now - wall_anchor_);
  const std::int64_t target =
      sim_anchor_ns_ + std::llround(static_cast<double>(wall_ns.count()) * params_.rate);
  for (int i = 0; i < kMaxStepsPerTick && world_.timeNs() + dt_ns_ <= target; ++i)
    stepOnce();
  const double lag_wall_ns = static_cast<double>(target - world_.timeNs()) / params_.rate;
  if (lag_wall_ns > static_cast<double>(std::chrono::nanoseconds(kMaxLag).count())) {
    // Slower than asked: re-anchor instead of bursting (the run stays deterministic; it is
    // only the pace that changes).
    ++counters_.overruns;
    wall_anchor_ = now;
    sim_anchor_ns_ = world_.timeNs();
  }
}

void Simulator::stepOnce() {
  world_.step(1e-9 * static_cast<double>(dt_ns_));
  ++counters_.steps;
  const std::int64_t now_ns = world_.timeNs();
  publishSensors();
  publishTruth(now_ns);
  if (clock_pub_) clock_pub_->publish(toClockMsg(stamp(now_ns)));
  const double t_s = 1e-9 * static_cast<double>(now_ns);
  if (!time_limit_logged_ && t_s >= world_.scenario().time_limit_s) {
    time_limit_logged_ = true;
    node_.log().warn("scenario time limit {} s reached (the simulation goes on)",
                     world_.scenario().time_limit_s);
  }
}

void Simulator::publishSensors() {
  const simulation::RobotConfig& robot = world_.robot();
  for (auto& scan : world_.takeScans()) {
    for (std::size_t i = 0; i < robot.lidars.size() && i < 2; ++i) {
      if (scan.frame_id != robot.lidars[i].frame_id) continue;
      toMsg(scan, clock_offset_ns_, scan_msg_);
      scan_pubs_[i]->publish(scan_msg_);
      ++counters_.scans;
    }
  }
  for (const auto& image : world_.takeDepthImages()) {
    for (std::size_t i = 0; i < robot.cameras.size() && i < 2; ++i) {
      if (image.frame_id != robot.cameras[i].frame_id) continue;
      toMsg(image, clock_offset_ns_, depth_msgs_);
      depth_pubs_[i]->publish(depth_msgs_.image);
      info_pubs_[i]->publish(depth_msgs_.info);
      ++counters_.images;
    }
  }
  for (const auto& imu : world_.takeImu())
    imu_pub_->publish(toMsg(imu, clock_offset_ns_));
  for (const auto& odom : world_.takeOdometry()) {
    odom_pub_->publish(toMsg(odom, clock_offset_ns_, params_.odom_frame_id, params_.base_frame_id));
    toMsg(odom, clock_offset_ns_, robot.wheel_joint_names, joint_msg_);
    joint_pub_->publish(joint_msg_.msg);
    if (tf_broadcaster_) {
      tf_broadcaster_->send(
          toOdomTransform(odom, clock_offset_ns_, params_.odom_frame_id, params_.base_frame_id));
    }
  }
  for (const auto& event : world_.takeEvents()) {
    events_pub_->publish(toMsg(event, clock_offset_ns_, params_.map_frame_id));
    const double t_s = 1e-9 * static_cast<double>(event.stamp_ns);
    switch (event.kind) {
      case simulation::EventKind::kCollision:
        ++counters_.collisions;
        node_.log().warn("t={:.2f} s: collision with {} at ({:.2f}, {:.2f})", t_s, event.detail,
                         event.robot_pose.x, event.robot_pose.y);
        break;
      case simulation::EventKind::kGoalReached:
        ++counters_.goals_reached;
        node_.log().info("t={:.2f} s: {} reached at ({:.2f}, {:.2f})", t_s, event.detail,
                         event.robot_pose.x, event.robot_pose.y);
        break;
      case simulation::EventKind::kCommandTimeout:
        node_.log().info("t={:.2f} s: no /cmd_vel for {} s, base stopped", t_s,
                         params_.world.body.cmd_timeout_s);
        break;
    }
  }
}

void Simulator::publishTruth(std::int64_t now_ns) {
  if (now_ns >= next_truth_ns_) {
    next_truth_ns_ = now_ns + truth_period_ns_;
    truth_pub_->publish(toGroundTruthMsg(world_.truth(), clock_offset_ns_, params_.map_frame_id,
                                         params_.base_frame_id));
  }
  if (now_ns >= next_obstacles_ns_) {
    next_obstacles_ns_ = now_ns + obstacles_period_ns_;
    obstacles_ = world_.obstacles();
    toMsg(obstacles_, stamp(now_ns), params_.map_frame_id, obstacles_msg_);
    obstacles_pub_->publish(obstacles_msg_.msg);
  }
}

void Simulator::diagnose(DiagnosticStatusBuilder& st) {
  const auto now = std::chrono::steady_clock::now();
  const std::int64_t sim_ns = world_.timeNs();
  if (anchored_) {
    const double wall_s = std::chrono::duration<double>(now - window_wall_).count();
    if (wall_s >= kMinRateWindowS) {
      measured_rate_ = 1e-9 * static_cast<double>(sim_ns - window_sim_ns_) / wall_s;
      rate_known_ = true;
      window_wall_ = now;
      window_sim_ns_ = sim_ns;
    }
  }
  // No ground truth here (collisions, goals, contact): that is /sim/*, which navigation nodes
  // never read. Behind by more than 10 %: the CPU does not keep up with the requested rate.
  st.summary(DiagnosticLevel::Ok, "ok");
  if (rate_known_ && measured_rate_ < 0.9 * params_.rate) {
    st.mergeSummary(DiagnosticLevel::Warn, "slower than the requested rate");
  }
  if (last_command_rejected_) {
    st.mergeSummary(DiagnosticLevel::Warn, "/cmd_vel rejected: " + last_command_rejection_);
  }
  st.add("scenario", world_.scenario().name);
  st.add("sim_time_s", 1e-9 * static_cast<double>(sim_ns));
  st.add("rate_requested", params_.rate);
  st.add("rate_measured", measured_rate_);
  st.add("steps", counters_.steps);
  st.add("overruns", counters_.overruns);
  st.add("commands", counters_.commands);
  st.add("rejected_commands", counters_.rejected_commands + world_.rejectedCommands());
  st.add("last_command_rejection",
         last_command_rejection_.empty() ? "none" : last_command_rejection_);
}

void Simulator::logProgress() {
  const simulation::RobotTruth truth = world_.truth();
  node_.log().info(
      "sim {:.1f} s (x{:.2f}), robot at ({:.2f}, {:.2f}, {:.2f}), {} collisions, {} goals, {} "
      "commands",
      1e-9 * static_cast<double>(world_.timeNs()), measured_rate_, truth.pose.x, truth.pose.y,
      truth.pose.yaw, counters_.collisions, counters_.goals_reached, counters_.commands);
}

}  // namespace amr::simulator
