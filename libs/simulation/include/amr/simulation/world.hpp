#pragma once

// The embedded simulated world: a Mecanum robot in an occupancy-grid map with added static and
// moving obstacles, two 2D lidars, two depth cameras, an IMU and wheel odometry. Stepped with a
// fixed dt by its owner (the simulator node, tests, closed-loop benchmarks): no clock, no DDS,
// all randomness from one seeded std::mt19937_64, so the same seed and the same commands give
// the same run bit for bit.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/laser_scan.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/kinematics/limits.hpp"
#include "amr/kinematics/wheel_odometry.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "amr/simulation/robot_config.hpp"
#include "amr/simulation/scenario.hpp"

namespace amr::simulation {

inline constexpr double kDegToRad = 0.017453292519943295;

struct LidarParams {
  double rate_hz = 7.0;  // RPLIDAR A1: 5.5 .. 10 Hz
  double range_min_m = 0.15;
  double range_max_m = 12.0;
  double angle_increment_rad = 1.0 * kDegToRad;
  double range_noise_std_m = 0.01;
  double dropout_probability = 0.01;  // per beam: no return (+inf)
  bool enabled = true;

  std::vector<std::string> validate() const;
};

struct CameraParams {
  int width_px = 160;
  int height_px = 120;
  double hfov_rad = 87.0 * kDegToRad;
  double vfov_rad = 58.0 * kDegToRad;
  double rate_hz = 15.0;
  double range_min_m = 0.3;  // closer or farther: 0 (no data)
  double range_max_m = 3.0;
  double noise_std_m_at_1m = 0.005;  // depth noise std grows with z^2
  bool sees_floor = true;            // a real D435i sees the floor
  bool enabled = true;

  std::vector<std::string> validate() const;
};

struct ImuParams {
  double rate_hz = 100.0;
  double gyro_noise_std_radps = 0.003;
  // Gyro bias: first-order Gauss-Markov (a random walk pulled back with time constant
  // gyro_bias_time_constant_s), clamped to +-gyro_bias_limit_radps, so it drifts but stays bounded.
  // 3e-5 rad/s/sqrt(s): a consumer MEMS gyro (BMI055) at steady temperature, a few tens of
  // deg/h over minutes; 2e-4 (the old default) drifted ~300 deg/h within a minute.
  double gyro_bias_walk_std_radps_sqrt_s = 3e-5;
  double gyro_bias_time_constant_s = 600.0;
  double gyro_bias_limit_radps = 0.02;
  double initial_gyro_bias_radps = 0.002;  // on z
  double accel_noise_std_mps2 = 0.02;
  double gravity_mps2 = 9.80665;
  bool enabled = true;

  std::vector<std::string> validate() const;
};

struct OdometryParams {
  double rate_hz = 50.0;
  // Per wheel and per sample, the encoder sees its true rotation times (1 + N(0, std)).
  double slip_noise_std_fraction = 0.01;
  // Systematic part (Mecanum rollers under load, wear, tyre pressure): each encoder also reads
  // its wheel's rotation times (1 + e_i), e_i ~ N(0, std) drawn once per run from the seed, so
  // the wheel odometry drifts in heading while driving straight, as a real Mecanum base does.
  // 2 % by default: what a Mecanum base's wheel odometry shows in heading; 0 draws nothing.
  double wheel_scale_error_std_fraction = 0.02;
  kinematics::OdometryParams covariance;  // growth of the reported pose covariance
  bool enabled = true;

  std::vector<std::string> validate() const;
};

struct BodyParams {
  double max_linear_accel_mps2 = 1.0;  // on body x and y (overrides limits.max_accel_*)
  // Braking on body x and y (the command slows the body without reversing it: a zero command,
  // the command timeout). The default is the acceleration limit (what the in-process harness and
  // its acceptance figures use); the simulator node's configs set a base's harder braking, 2 m/s^2
  // (Nav2's velocity smoother's default decel is 2.5): from 0.5 m/s, 0.25 s.
  double max_linear_decel_mps2 = 1.0;
  double max_angular_accel_radps2 = 2.0;  // overrides limits.max_accel_wz_radps2
  double cmd_timeout_s = 0.2;             // base stops when no command for this long
  kinematics::VelocityLimits limits;

  std::vector<std::string> validate() const;
};

struct WorldParams {
  LidarParams lidar;
  CameraParams camera;
  ImuParams imu;
  OdometryParams odometry;
  BodyParams body;
  double wall_height_m = 2.0;  // occupied cells are extruded to this height (cameras)
  // Longest body/collision integration step, whatever dt the caller steps with; steps end on
  // multiples of it (absolute sim time), so any split of the same span integrates the same.
  double max_internal_step_s = 0.01;
  // A scenario that cannot be right on its map (start outside the map or overlapping a wall
  // or an obstacle, a goal outside the map or in an occupied cell, an obstacle that never
  // comes near the map) is a ScenarioError at construction; false: World::scenarioWarnings().
  bool strict_scenario = true;

  std::vector<std::string> validate() const;
};

/// Scans are amr_geometry's LaserScanData (shared with the RPLIDAR driver). A simulated scan is
/// taken when complete: beam i was cast at stamp_ns + i * time_increment_s from the robot pose
/// at that time (motion distortion); frame_id tells which lidar.
using LaserScanData = geometry::LaserScanData;

/// sensor_msgs/Image (16UC1, mm) + CameraInfo equivalent.
struct DepthImageData {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> depth_mm;  // row-major, 0 = no data
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;  // pinhole (plumb_bob, zero distortion)
};

struct ImuData {
  std::string frame_id;
  std::int64_t stamp_ns = 0;
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_acceleration_mps2 = Eigen::Vector3d::Zero();  // gravity incl., +z up
  double gyro_variance = 0.0;
  double accel_variance = 0.0;
};

struct OdometryData {
  std::int64_t stamp_ns = 0;
  geometry::Pose2 pose;    // odom frame (starts at identity), from the simulated encoders
  geometry::Twist2 twist;  // body frame
  std::array<double, 9> pose_covariance_xyyaw{};
  std::array<double, 9> twist_covariance{};
  std::array<double, 4> wheel_position_rad{};  // FL FR RL RR, encoder readings
  std::array<double, 4> wheel_velocity_radps{};
};

struct RobotTruth {
  std::int64_t stamp_ns = 0;
  geometry::Pose2 pose;  // base_footprint in the map frame
  geometry::Twist2 twist_body;
  bool in_collision = false;
};

struct ObstacleTruth {
  std::string name;
  ShapeSpec shape;
  geometry::Pose2 pose;
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
};

enum class EventKind { kCollision, kGoalReached, kCommandTimeout };
std::string_view toString(EventKind kind);

struct SimEvent {
  std::int64_t stamp_ns = 0;
  EventKind kind = EventKind::kCollision;
  std::string detail;  // collision: "wall" or the obstacle name; goal: "goal <index>"
  geometry::Pose2 robot_pose;
};

class World {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors or the map is invalid,
  /// and ScenarioError (key paths) for a scenario that does not fit its map, unless
  /// params.strict_scenario is false.
  World(const WorldParams& params, const RobotConfig& robot, maps::OccupancyGrid map,
        const ScenarioSpec& scenario);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Latest /cmd_vel (body frame), stamped at the current sim time. Non-finite commands are
  /// rejected (counted) and do not refresh the timeout.
  void setCommand(const geometry::Twist2& cmd_body);
  /// Advances by dt_s (> 0; clamped to 1 s): body, obstacles, collisions, goals, then every
  /// sensor sample that falls due inside the step. Internally the step is cut at each sample
  /// time, at the command-timeout deadline and at every multiple of max_internal_step_s, so
  /// every sample sees the state at its stamp and the motion does not depend on dt_s.
  void step(double dt_s);
  std::int64_t timeNs() const;

  std::vector<LaserScanData> takeScans();  // frame_id tells which lidar
  std::vector<DepthImageData> takeDepthImages();
  std::vector<ImuData> takeImu();
  std::vector<OdometryData> takeOdometry();
  std::vector<SimEvent> takeEvents();

  RobotTruth truth() const;
  std::vector<ObstacleTruth> obstacles() const;
  const ScenarioSpec& scenario() const;
  const RobotConfig& robot() const;
  const maps::OccupancyGrid& map() const;
  const WorldParams& params() const;
  std::uint64_t rejectedCommands() const;
  /// What strict_scenario would have refused (empty when strict, or when nothing is wrong).
  const std::vector<std::string>& scenarioWarnings() const;

  /// Direct rendering at the current state (tests, benchmarks); uses the noise RNG.
  LaserScanData renderLidar(std::size_t lidar_index);
  DepthImageData renderDepth(std::size_t camera_index);
  /// Tests: teleport the robot (twist zeroed, collision state cleared).
  void setRobotPose(const geometry::Pose2& pose);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace amr::simulation
