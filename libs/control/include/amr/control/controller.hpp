#pragma once

// The local controller interface (docs/control.md): one step API for every algorithm (DAPF, APF,
// DWA), as OMPL gives planners one interface and PX4 its modules a step: setState, setPath,
// setObstacles, setTracks, then update(dt) returns the command and what led to it. The base
// class owns what every algorithm shares: the local goal, the goal check, the progress monitor,
// the speed scaling and the velocity / acceleration / jerk limits (libs/kinematics). No clock,
// no DDS.

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/control/footprint_distance.hpp"
#include "amr/control/local_goal.hpp"
#include "amr/control/refuge.hpp"
#include "amr/control/track_gate.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/kinematics/limits.hpp"
#include "amr/kinematics/mecanum.hpp"
#include "amr/perception/obstacle_tracker.hpp"

namespace amr::control {

using geometry::Pose2;
using geometry::Twist2;

enum class ControlStatus : std::uint8_t {
  kNoPath,        // no path (or an empty one): zero command
  kNoState,       // no pose yet: zero command
  kInvalidInput,  // dt <= 0 or non-finite state: zero command
  kFollowing,
  kEscaping,     // a trap was detected, the escape is running
  kStuck,        // escapes did not help (more than max_escapes in a row): ask for a replan
  kGoalReached,  // within the xy and yaw tolerances: zero command
  kYielding,     // waiting for (or stepping aside from) a moving obstacle: no trap detection
};
std::string_view toString(ControlStatus status);

enum class TrapReason : std::uint8_t { kNone, kNoProgress, kOscillation };
std::string_view toString(TrapReason reason);

enum class HeadingMode : std::uint8_t {
  kPathDirection,  // turn towards the direction of the path at the local goal
  kHold,           // keep the heading the robot had when the path came
};

/// The terms of the field, in odom (N-less "force" units of the thesis), for the status topic.
/// APF fills attraction_goal and repulsion; DWA fills none.
struct ForceTerms {
  Eigen::Vector2d attraction_local = Eigen::Vector2d::Zero();       // (4.12) -2p (X_R - X_PG)
  Eigen::Vector2d attraction_goal = Eigen::Vector2d::Zero();        // (4.12) -2g (X_R - X_G); (4.5)
  Eigen::Vector2d repulsion = Eigen::Vector2d::Zero();              // (4.15) first term; (4.7)
  Eigen::Vector2d repulsion_goal = Eigen::Vector2d::Zero();         // (4.15) second term
  Eigen::Vector2d dynamic_perpendicular = Eigen::Vector2d::Zero();  // (4.17) eta_V V_perp / rho
  Eigen::Vector2d dynamic_along = Eigen::Vector2d::Zero();          // (4.17) eta_V e_iR
  Eigen::Vector2d escape = Eigen::Vector2d::Zero();  // trap points and the tangential field
  Eigen::Vector2d total = Eigen::Vector2d::Zero();
};

struct ControlOutput {
  Twist2 twist;  // body frame (base_footprint), limited
  ControlStatus status = ControlStatus::kNoPath;
  TrapReason trap = TrapReason::kNone;                     // why the last escape started
  Eigen::Vector2d local_goal_m = Eigen::Vector2d::Zero();  // odom
  double local_goal_arc_m = 0.0;                           // along the path
  ForceTerms forces;
  double min_clearance_m = 0.0;  // footprint to the nearest obstacle point (inf: none)
  double goal_distance_m = 0.0;  // robot to the final goal, straight
  // Along the path: robot to the local goal, then the path from there to its end.
  double distance_remaining_m = 0.0;
  double speed_scale = 1.0;                 // obstacle and goal slow-down applied (0..1)
  bool limited = false;                     // the velocity, acceleration or jerk limits changed it
  int escapes = 0;                          // escapes in a row without progress
  RefugeState refuge = RefugeState::kIdle;  // the refuge planner's (refuge.hpp)
  Eigen::Vector2d refuge_m = Eigen::Vector2d::Zero();  // odom, while one is active
};

struct ProgressParams {
  // Trapped: over window_s the robot moved less than min_progress_m (net displacement);
  // TrapReason::kOscillation when it travelled more than oscillation_travel_m meanwhile.
  double window_s = 4.0;
  // 0.10 m: 40 % of the 0.06 m/s crawl through a tight gap (max speed x min_speed_factor x the
  // monitor's slow_factor); 0.15 m took 62 % of it and stopped narrow_passage's crawl as a trap.
  double min_progress_m = 0.10;
  double oscillation_travel_m = 0.4;
  double escape_duration_s = 3.0;  // the escape terms stay on this long after a detection
  int max_escapes = 3;             // more in a row: kStuck
  // No trap is detected within this distance of the final goal (the final approach is slow).
  double goal_exempt_distance_m = 0.3;
  // Nor while a track closes in within this distance of the robot (centre to its disc): the
  // robot may wait on purpose. 0 (the default): off, since in the head-on runs of
  // tests/control/test_moving_sim.cpp the escapes helped more often than they hurt.
  double track_hold_distance_m = 0.0;

  std::vector<std::string> validate() const;
};

struct ControllerParams {
  double local_goal_distance_m = 1.5;  // radius of the window whose boundary gives the local goal
  double xy_goal_tolerance_m = 0.10;
  double yaw_goal_tolerance_rad = 0.15;
  HeadingMode heading_mode = HeadingMode::kPathDirection;
  double heading_gain_per_s = 1.5;  // wz = gain * yaw error (before the limits)
  double max_speed_mps = 0.5;       // translation |(vx, vy)|
  // Obstacle slow-down: full speed at a clearance >= slow_distance_m, min_speed_factor at
  // <= stop_distance_m, linear between.
  double slow_distance_m = 0.6;
  double stop_distance_m = 0.1;
  double min_speed_factor = 0.3;
  // Goal slow-down: speed <= max_speed * distance / goal_slow_distance_m, >= min_goal_speed_mps.
  double goal_slow_distance_m = 0.8;
  double min_goal_speed_mps = 0.05;
  // Approach-speed limit of the field controllers: towards the nearest point of each of 8
  // directions (within slow_distance_m) at most (clearance - approach_margin_m) /
  // approach_time_s, so the robot brakes before the monitor has to stop it; 0: off.
  double approach_time_s = 1.0;
  double approach_margin_m = 0.03;
  kinematics::VelocityLimits velocity_limits{.max_vx_mps = 1.0,
                                             .max_vy_mps = 1.0,
                                             .max_wz_radps = 1.0,
                                             .max_wheel_speed_radps = 20.0,
                                             .max_accel_x_mps2 = 1.0,
                                             .max_accel_y_mps2 = 1.0,
                                             .max_accel_wz_radps2 = 2.0};
  kinematics::JerkLimits jerk_limits;
  kinematics::MecanumGeometry geometry;
  std::vector<Eigen::Vector2d> footprint = defaultFootprint();  // base_footprint, m
  bool moving_tracks_only = true;  // setTracks keeps only tracks flagged moving
  // setTracks(Track) also drops tracks slower than this: a static object the tracker flags
  // moving with a noisy velocity (about 0.1 m/s) must not push the robot about; 0: keep all.
  double min_track_speed_mps = 0.15;
  ProgressParams progress;
  RefugeParams refuge;      // head-on in a narrow corridor: step aside into a refuge (refuge.hpp)
  CrossingParams crossing;  // the crossing gate (track_gate.hpp)

  std::vector<std::string> validate() const;
};

/// What one update knows, for the algorithm (all odom unless named body).
struct ControlContext {
  Pose2 pose;
  Twist2 body_twist;
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();  // the robot's, in odom
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();
  double goal_yaw_rad = 0.0;
  LocalGoal local_goal;
  double target_yaw_rad = 0.0;  // the heading wanted now (HeadingMode, goal yaw near the goal)
  double dt_s = 0.0;
  bool escaping = false;
  int escape_side = 1;  // +1: tangential field turns the repulsion counter-clockwise
};

/// A moving obstacle as the controllers use it (from perception::Track).
struct Obstacle {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
};

/// What an algorithm proposes before the shared speed scaling and limits.
struct Proposal {
  Twist2 twist;                  // body frame
  ForceTerms forces;             // field controllers
  double min_clearance_m = 0.0;  // footprint to the nearest point
};

class Controller {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit Controller(ControllerParams params);
  virtual ~Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  Controller(Controller&&) = delete;
  Controller& operator=(Controller&&) = delete;

  virtual std::string_view name() const = 0;

  /// The robot in odom and its measured body twist.
  void setState(const Pose2& odom_to_base, const Twist2& body_twist);
  /// The global path in odom (the node transforms /plan). A new path resets the local goal, the
  /// goal latch and the progress monitor; an empty one stops the robot (kNoPath).
  void setPath(std::span<const Pose2> path);
  /// Moves the current path by `correction` (odom to odom) and keeps the local goal's place,
  /// the goal latch and the progress monitor: the node put the path into odom with the map ->
  /// odom of its arrival, and moves it as map -> odom changes (docs/control.md).
  void transformPath(const Pose2& correction);
  /// Obstacle points in odom (from /scan_points or the local costmap's lethal cells). Copied
  /// into a buffer that only grows.
  void setObstacles(std::span<const Eigen::Vector2d> points_odom);
  /// Tracks in odom (from /tracked_obstacles); only moving ones unless moving_tracks_only is off.
  void setTracks(std::span<const perception::Track> tracks);
  void setTracks(std::span<const Obstacle> obstacles);

  ControlOutput update(double dt_s);
  /// Forgets the path, the state and the limiter's memory.
  void reset();

  const ControllerParams& params() const { return params_; }
  const LocalGoalTracker& localGoal() const { return local_goal_; }
  std::span<const Eigen::Vector2d> traps() const { return {traps_.data(), trap_count_}; }

 protected:
  /// The algorithm's step: a body twist (pre-limits) for the context.
  virtual Proposal propose(const ControlContext& context) = 0;
  /// Turns a field force (odom) into a body twist: direction of the force, speed max_speed_mps
  /// scaled by the clearance unless the force leads away from the nearest point (within 60
  /// degrees of nearest_e_ir, the unit vector from that point to the robot; zero: always
  /// scaled), so backing off from an oncoming obstacle is not slowed; wz towards
  /// context.target_yaw_rad.
  Twist2 forceToTwist(const Eigen::Vector2d& force_odom, const ControlContext& context,
                      double min_clearance_m, const Eigen::Vector2d& nearest_e_ir) const;
  double headingRate(const ControlContext& context) const;
  double clearanceFactor(double min_clearance_m) const;

  std::span<const Eigen::Vector2d> obstacles() const { return {points_.data(), point_count_}; }
  /// None while a refuge is active: the refuge has taken the track into account.
  std::span<const Obstacle> tracks() const {
    return {tracks_.data(), refuge_.output().active() ? 0 : tracks_.size()};
  }
  /// Whether this algorithm steps aside into refuges (refuge.hpp); the base: no.
  virtual bool yieldsToTracks() const { return false; }
  const FootprintDistance& footprint() const { return footprint_; }

 private:
  ControlOutput stop(ControlStatus status);
  void monitorProgress(const ControlContext& context, ControlOutput& out);

  ControllerParams params_;
  kinematics::MecanumKinematics kinematics_;
  FootprintDistance footprint_;
  TrackGate gate_;
  LocalGoalTracker local_goal_;
  RefugePlanner refuge_;
  std::vector<RefugeTrack> refuge_tracks_;
  std::vector<Eigen::Vector2d> points_;
  std::size_t point_count_ = 0;
  std::vector<Obstacle> tracks_;

  Pose2 pose_;
  Twist2 body_twist_;
  bool have_state_ = false;
  bool have_path_ = false;
  bool xy_reached_ = false;  // latched, as Nav2's stateful goal checker: then only rotate
  double hold_yaw_rad_ = 0.0;

  Twist2 last_command_;
  Twist2 last_acceleration_;

  // Progress monitor: robot positions over the window, a ring buffer of fixed capacity.
  struct Sample {
    double t_s = 0.0;
    Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
    double odometer_m = 0.0;
  };
  static constexpr std::size_t kSamples = 128;
  std::array<Sample, kSamples> samples_{};
  std::size_t sample_head_ = 0;
  std::size_t sample_count_ = 0;
  double time_s_ = 0.0;
  double odometer_m_ = 0.0;
  Eigen::Vector2d last_position_m_ = Eigen::Vector2d::Zero();
  bool have_last_position_ = false;
  double trap_arc_m_ = 0.0;
  double escape_left_s_ = 0.0;
  int escapes_ = 0;
  int escape_side_ = 1;
  TrapReason trap_reason_ = TrapReason::kNone;
  static constexpr std::size_t kMaxTraps = 8;
  std::array<Eigen::Vector2d, kMaxTraps> traps_{};
  std::size_t trap_count_ = 0;
  std::size_t trap_next_ = 0;
};

enum class Algorithm : std::uint8_t { kDapf, kApf, kDwa };
std::string_view toString(Algorithm algorithm);

}  // namespace amr::control
