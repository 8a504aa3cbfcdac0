// The closed-loop harness: the simulated World and the navigation libraries in one process, on
// simulated time, with no DDS and no sleeping, far faster than real time. Tests and benchmarks
// build one from a scenario, a seed and the stack under test (stages), drive it, and read
// metrics. Each later library (fusion, mapping, costmaps, tracking, planner, controller,
// navigator) adds its stage; the scenario benchmark runs many seeded trials through it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amr/geometry/se2.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/simulation/world.hpp"
#include "amr/tf/transform_buffer.hpp"

namespace amr::harness {

struct HarnessConfig {
  std::filesystem::path scenario_file;           // config/scenarios/*.yaml
  std::filesystem::path robot_description_file;  // empty: the shipped config/robot/scout_mini.urdf
  std::optional<std::uint64_t> seed;             // overrides the scenario's seed
  simulation::WorldParams world;                 // sensors, noise, body (as the simulator node)
  double step_s = 0.01;                          // simulated seconds per step, (0, 0.1]
  // Publish odom -> base_footprint from the simulated wheel odometry into tf(), as
  // amr_mecanum_base does; an odometry-fusion stage sets it false and publishes its own.
  bool wheel_odom_tf = true;
  tf::BufferParams tf_buffer;  // cache_time_s etc. of tf()

  std::vector<std::string> validate() const;
};

// What the World produced during one step, in the World's own types.
struct StepOutput {
  std::int64_t time_ns = 0;
  std::vector<simulation::LaserScanData> scans;  // frame_id: lidar_front / lidar_rear
  std::vector<simulation::DepthImageData> depth;
  std::vector<simulation::ImuData> imu;
  std::vector<simulation::OdometryData> odometry;
  std::vector<simulation::SimEvent> events;
  void clear();
};

class Harness;

// One stage of the stack under test. Stages run after every World step, in the order added.
class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string_view name() const = 0;
  virtual void onStep(const StepOutput& out, Harness& harness) = 0;
};

// The body-frame command at simulated time t_s (a scripted drive, or a controller stage's).
using CommandSource = std::function<geometry::Twist2(double t_s, const Harness& harness)>;

class Harness {
 public:
  static constexpr std::string_view kOdomFrame = "odom";
  static constexpr std::string_view kBaseFrame = "base_footprint";

  // Loads the scenario, its map and the URDF, builds the World and fills tf() with the URDF's
  // fixed joints (static). Throws std::invalid_argument for a bad config, and the loaders'
  // errors (simulation::ScenarioError, maps::MapError, robot_model::RobotModelError).
  explicit Harness(HarnessConfig config);
  ~Harness();
  Harness(const Harness&) = delete;
  Harness& operator=(const Harness&) = delete;

  simulation::World& world() { return world_; }
  const simulation::World& world() const { return world_; }
  const robot_model::RobotModel& robotModel() const { return model_; }
  const HarnessConfig& config() const { return config_; }
  // Static URDF mounts and odom -> base_footprint (wheel_odom_tf), stamped in simulated time.
  tf::TransformBuffer& tf() { return tf_; }

  void addStage(std::shared_ptr<Stage> stage);
  // Queried before every step; the default commands zero.
  void setCommandSource(CommandSource source);

  // One step of step_s: command, World::step, tf update, then every stage.
  void step();
  // Steps until `duration_s` more simulated time has passed.
  void runFor(double duration_s);

  double timeS() const;
  std::int64_t timeNs() const { return world_.timeNs(); }
  const StepOutput& lastOutput() const { return out_; }
  std::uint64_t steps() const { return steps_; }

  // Counters and values: the harness counts "collisions" and "goals_reached" and the true
  // "path_length_m"; stages and tests add their own.
  std::map<std::string, double>& metrics() { return metrics_; }
  const std::map<std::string, double>& metrics() const { return metrics_; }

 private:
  HarnessConfig config_;
  robot_model::RobotModel model_;
  simulation::World world_;
  tf::TransformBuffer tf_;
  std::vector<std::shared_ptr<Stage>> stages_;
  CommandSource command_;
  StepOutput out_;
  std::uint64_t steps_ = 0;
  geometry::Pose2 last_true_pose_;
  std::map<std::string, double> metrics_;
};

// The planar odom -> base_footprint transform of a pose (z = 0, yaw about z).
geometry::Transform3 planarTransform(const geometry::Pose2& pose);

}  // namespace amr::harness
