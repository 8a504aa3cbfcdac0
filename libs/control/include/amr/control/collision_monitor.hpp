#pragma once

// The collision monitor (docs/control.md): independent of the controller's field, it predicts
// the command it is given over horizon_s (constant body twist, exact SE(2) motion) against the
// raw obstacle points and the footprint polygon, as Nav2's collision_monitor does with its
// polygons: the stop zone (footprint grown by stop_margin_m) stops the command, the slow-down
// zone (grown by slow_margin_m) scales it, and points older than max_age_s stop it. A point the
// motion moves away from never stops it, so the robot can leave a tight spot.

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/control/footprint_distance.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/perception/obstacle_tracker.hpp"

namespace amr::control {

struct CollisionMonitorParams {
  double horizon_s = 0.5;       // how far ahead the command is predicted
  double time_step_s = 0.05;    // prediction step (horizon / step <= 400)
  double stop_margin_m = 0.05;  // stop zone: the footprint grown by this
  double slow_margin_m = 0.15;  // slow-down zone: grown by this (>= stop_margin_m)
  double slow_factor = 0.4;     // command scale when the slow-down zone is entered, (0, 1]
  double max_age_s = 0.5;       // points older than this stop the robot
  // Points within a moving track's radius + track_margin_m of its centre move with it in the
  // prediction (constant velocity): a person walking away neither stops nor slows the robot,
  // one walking into its path does. Tracks slower than min_track_speed_mps stay still.
  bool track_points = true;
  double track_margin_m = 0.15;
  double min_track_speed_mps = 0.3;
  std::vector<Eigen::Vector2d> footprint = defaultFootprint();  // base_footprint, m

  std::vector<std::string> validate() const;
};

enum class MonitorState : std::uint8_t { kPass, kSlow, kStop };
enum class MonitorReason : std::uint8_t {
  kNone,
  kCollisionAhead,  // the stop zone meets a point within the horizon
  kSlowZone,        // the slow-down zone meets a point within the horizon
  kStaleData,       // the points are older than max_age_s (or never came: age +inf)
  kInvalidCommand,  // non-finite command
};
std::string_view toString(MonitorState state);
std::string_view toString(MonitorReason reason);

struct MonitorResult {
  geometry::Twist2 twist;  // what may go out
  MonitorState state = MonitorState::kPass;
  MonitorReason reason = MonitorReason::kNone;
  double time_to_collision_s = std::numeric_limits<double>::infinity();  // stop zone, predicted
  double min_distance_m = std::numeric_limits<double>::infinity();       // footprint now
};

/// A moving track for the monitor, in base_footprint now.
struct MovingDisc {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
};

/// The tracks flagged moving, from odom into base_footprint at odom_to_base (out is cleared).
void movingDiscsInBody(std::span<const perception::Track> tracks_odom,
                       const geometry::Pose2& odom_to_base, std::vector<MovingDisc>& out);

class CollisionMonitor {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors.
  explicit CollisionMonitor(CollisionMonitorParams params);

  /// `points_body`: obstacle points in base_footprint now; `points_age_s`: now minus their
  /// stamp. Allocates nothing.
  MonitorResult check(const geometry::Twist2& command, std::span<const Eigen::Vector2d> points_body,
                      double points_age_s) const;
  /// The same, the points near a moving track moving with it (track_points).
  MonitorResult check(const geometry::Twist2& command, std::span<const Eigen::Vector2d> points_body,
                      double points_age_s, std::span<const MovingDisc> tracks_body) const;

  const CollisionMonitorParams& params() const { return params_; }

 private:
  CollisionMonitorParams params_;
  FootprintDistance footprint_;
};

}  // namespace amr::control
