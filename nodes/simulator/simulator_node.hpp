// amr_simulator: steps the embedded world (libs/simulation) with a fixed dt, paced to the wall
// clock times `rate`, and publishes what the real robot's drivers would (scans, depth images,
// IMU, encoder odometry, wheel joint states, odom -> base_footprint) plus /clock and the
// ground truth (/sim/*). It is the clock source: every stamp is simulated time.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "amr/params/registry.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/simulation/world.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "conversions.hpp"

namespace amr::simulator {

struct Counters {
  std::uint64_t steps = 0;
  std::uint64_t commands = 0;           // /cmd_vel messages received
  std::uint64_t rejected_commands = 0;  // of which NaN or inf (tf_ros::fromMsg): not applied
  std::uint64_t overruns = 0;           // times the CPU fell > kMaxLag behind and time was let slip
  // Ground truth: logged and on /sim/events (one event each), never on /diagnostics.
  std::uint64_t collisions = 0;
  std::uint64_t goals_reached = 0;
  std::uint64_t scans = 0;
  std::uint64_t images = 0;
};

class Simulator {
 public:
  struct Params {
    // Paths: relative ones are tried against the working directory, then the repository.
    std::string scenario_file = "config/scenarios/corridor_static.yaml";
    std::string robot_description_file = "config/robot/scout_mini.urdf";
    double step_hz = 100.0;  // fixed world step 1 / step_hz
    double rate = 1.0;       // real-time factor (sim seconds per wall second); --rate X
    bool publish_clock = true;
    double clock_start_s = 0.0;  // sim time at the scenario start (stamps = clock_start_s + t)
    std::int64_t seed = -1;      // noise seed; -1 = the scenario's seed
    double ground_truth_rate_hz = 50.0;
    double obstacles_rate_hz = 10.0;
    bool publish_odom_tf = true;  // odom -> base_footprint on /tf
    std::string map_frame_id = "map";
    std::string odom_frame_id = "odom";
    std::string base_frame_id = "base_footprint";
    bool use_sim_time = false;  // must stay false: the simulator is the clock
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;  // wall clock
    simulation::WorldParams world;

    std::vector<std::string> validate() const;
  };

  static void declareParams(params::Registry& r, Params& p);

  // Throws ConfigError when the scenario, map or URDF cannot be loaded.
  Simulator(Node& node, const Params& params);

  const Counters& counters() const { return counters_; }

 private:
  void onTick();
  void stepOnce();
  void publishSensors();
  void publishTruth(std::int64_t now_ns);
  void onCmdVel(const msg::Twist& twist);
  void diagnose(DiagnosticStatusBuilder& status);
  void logProgress();
  std::int64_t stamp(std::int64_t sim_ns) const { return sim_ns + clock_offset_ns_; }

  Node& node_;
  Params params_;
  simulation::World world_;
  std::int64_t dt_ns_;
  std::int64_t clock_offset_ns_;
  std::int64_t truth_period_ns_;
  std::int64_t obstacles_period_ns_;
  std::int64_t next_truth_ns_ = 0;
  std::int64_t next_obstacles_ns_ = 0;
  bool time_limit_logged_ = false;

  // Pacing: sim time follows sim_anchor_ns_ + rate * (wall - wall_anchor_).
  std::chrono::steady_clock::time_point wall_anchor_;
  std::int64_t sim_anchor_ns_ = 0;
  bool anchored_ = false;
  // Real-time factor over the last diagnostics window.
  std::chrono::steady_clock::time_point window_wall_;
  std::int64_t window_sim_ns_ = 0;
  double measured_rate_ = 0.0;
  bool rate_known_ = false;  // one window measured
  // The last /cmd_vel was rejected (WARN until a valid one comes), and why.
  bool last_command_rejected_ = false;
  std::string last_command_rejection_;

  std::shared_ptr<dds::Publisher<msg::LaserScan>> scan_pubs_[2];
  std::shared_ptr<dds::Publisher<msg::Image>> depth_pubs_[2];
  std::shared_ptr<dds::Publisher<msg::CameraInfo>> info_pubs_[2];
  std::shared_ptr<dds::Publisher<msg::Imu>> imu_pub_;
  std::shared_ptr<dds::Publisher<msg::Odometry>> odom_pub_;
  std::shared_ptr<dds::Publisher<msg::JointState>> joint_pub_;
  std::shared_ptr<dds::Publisher<msg::Clock>> clock_pub_;
  std::shared_ptr<dds::Publisher<msg::Odometry>> truth_pub_;
  std::shared_ptr<dds::Publisher<msg::SimObstacleArray>> obstacles_pub_;
  std::shared_ptr<dds::Publisher<msg::SimEvent>> events_pub_;
  std::unique_ptr<tf_ros::TransformBroadcaster> tf_broadcaster_;
  std::shared_ptr<dds::Subscription<msg::Twist>> cmd_sub_;

  // Reused message storage (no allocation per step once warm).
  msg::LaserScan scan_msg_{};
  DepthMessages depth_msgs_;
  JointStateMessage joint_msg_;
  ObstacleArrayMessage obstacles_msg_;
  std::vector<simulation::ObstacleTruth> obstacles_;
  Counters counters_;
  DiagnosticsUpdater diagnostics_;
};

// Rewrites the simulator's own `--rate X` / `--rate=X` flag into `--param rate:=X` so the
// common option parser sees only options it knows. Throws UsageError for a --rate without value.
std::vector<std::string> rewriteRateFlag(const std::vector<std::string>& args);

}  // namespace amr::simulator
