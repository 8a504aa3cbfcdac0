#pragma once

// Recovery behaviours of the navigator (docs/navigation.md, Recoveries), in the order of Nav2's
// default behaviour tree: clear the local costmap, rotate in place, back off, wait for a moving
// obstacle to pass. Each is a small step object: start() with the robot's state, then step()
// until it is no longer kRunning; a step gives the body twist to send (the controller is off
// while a recovery runs) and, for the clearing one, a "clear the local costmap" request. No
// clock, no DDS: times are the caller's seconds, poses come from odom (continuous), obstacle
// points and tracks are in the body frame (base_footprint).

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/se2.hpp"

namespace amr::navigation {

enum class RecoveryKind : std::uint8_t { kClearCostmap, kRotate, kBackOff, kWait };
std::string_view toString(RecoveryKind kind);

enum class RecoveryStatus : std::uint8_t {
  kRunning,
  kSucceeded,  // did what it was for
  kFailed,     // could not (reason says why); the navigator goes on with a fresh plan anyway
};
std::string_view toString(RecoveryStatus status);

/// A tracked obstacle in the body frame.
struct MovingObstacle {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  bool moving = true;  // the tracker's flag
};

struct RecoveryInput {
  double now_s = 0.0;
  geometry::Pose2 odom_pose;                       // the robot in odom
  std::span<const Eigen::Vector2d> points_body;    // obstacle points, base_footprint
  std::span<const MovingObstacle> obstacles_body;  // tracks, base_footprint
};

struct RecoveryStep {
  RecoveryStatus status = RecoveryStatus::kRunning;
  geometry::Twist2 twist;            // body frame; zero once done
  bool clear_local_costmap = false;  // ask the local costmap to clear (once)
  std::string reason;                // what happened, when done
};

struct RotateParams {
  double angle_rad = 1.57;        // turn this far (Nav2's spin_dist), counter-clockwise
  double speed_radps = 0.6;       // at most
  double min_speed_radps = 0.15;  // the slow-down near the end never goes below this
  double tolerance_rad = 0.02;    // done within this of the angle
  double max_duration_s = 10.0;   // failed when not turned by then

  std::vector<std::string> validate() const;
};

struct BackOffParams {
  double distance_m = 0.3;      // drive straight back this far
  double speed_mps = 0.1;       // at most
  double min_speed_mps = 0.03;  // the slow-down near the end never goes below this
  double tolerance_m = 0.005;   // done within this of the distance
  double rear_extent_m = 0.31;  // base_footprint to the rear edge of the footprint
  double half_width_m = 0.29;   // half the footprint's width
  double clearance_m = 0.05;    // keep at least this between the rear edge and a point
  double max_duration_s = 10.0;

  std::vector<std::string> validate() const;
};

struct WaitParams {
  double radius_m = 1.5;        // a moving obstacle this close keeps the robot waiting
  double min_speed_mps = 0.05;  // a track slower than this does not count as moving
  double max_wait_s = 10.0;     // give up waiting after this (kFailed)

  std::vector<std::string> validate() const;
};

class RecoveryBehavior {
 public:
  virtual ~RecoveryBehavior() = default;
  virtual RecoveryKind kind() const = 0;
  std::string_view name() const { return toString(kind()); }
  /// Begins a run (forgets an earlier one).
  virtual void start(const RecoveryInput& input) = 0;
  /// One step; after a step that is not kRunning, further steps repeat that result.
  virtual RecoveryStep step(const RecoveryInput& input) = 0;
};

/// Asks once for the local costmap to be cleared and succeeds in the same step.
class ClearCostmapRecovery final : public RecoveryBehavior {
 public:
  RecoveryKind kind() const override { return RecoveryKind::kClearCostmap; }
  void start(const RecoveryInput& input) override;
  RecoveryStep step(const RecoveryInput& input) override;

 private:
  bool done_ = false;
};

/// Turns in place by angle_rad, measured from the odom yaw (accumulated, so a full turn counts).
class RotateRecovery final : public RecoveryBehavior {
 public:
  explicit RotateRecovery(const RotateParams& params);
  RecoveryKind kind() const override { return RecoveryKind::kRotate; }
  void start(const RecoveryInput& input) override;
  RecoveryStep step(const RecoveryInput& input) override;
  double turnedRad() const { return turned_rad_; }

 private:
  RotateParams params_;
  double start_s_ = 0.0;
  double last_yaw_ = 0.0;
  double turned_rad_ = 0.0;
  RecoveryStep done_;
  bool finished_ = false;
};

/// Drives straight back by distance_m, stopping earlier when an obstacle point is behind the
/// footprint (within half_width_m + clearance_m to the side) closer than the rest of the way.
class BackOffRecovery final : public RecoveryBehavior {
 public:
  explicit BackOffRecovery(const BackOffParams& params);
  RecoveryKind kind() const override { return RecoveryKind::kBackOff; }
  void start(const RecoveryInput& input) override;
  RecoveryStep step(const RecoveryInput& input) override;
  double travelledM() const { return travelled_m_; }
  /// Free distance behind the rear edge (minus clearance_m) given points in the body frame;
  /// infinity when nothing is behind.
  double rearFreeDistance(std::span<const Eigen::Vector2d> points_body) const;

 private:
  BackOffParams params_;
  double start_s_ = 0.0;
  geometry::Pose2 start_pose_;
  double travelled_m_ = 0.0;
  RecoveryStep done_;
  bool finished_ = false;
};

/// Stands still until no moving obstacle is within radius_m (kSucceeded), at most max_wait_s
/// (kFailed).
class WaitRecovery final : public RecoveryBehavior {
 public:
  explicit WaitRecovery(const WaitParams& params);
  RecoveryKind kind() const override { return RecoveryKind::kWait; }
  void start(const RecoveryInput& input) override;
  RecoveryStep step(const RecoveryInput& input) override;

 private:
  WaitParams params_;
  double start_s_ = 0.0;
  RecoveryStep done_;
  bool finished_ = false;
};

}  // namespace amr::navigation
