#pragma once

// The refuge (docs/control.md, "Head-on in a narrow corridor: the refuge"): when a moving track
// comes head-on along the path and the room beside its swept lane is too narrow for the
// footprint plus a margin, the robot steps aside into a refuge (a pose near it: the Mecanum base
// strafes there) whose footprint keeps a margin from the static points and
// from the lane, which it reaches before the track does and sees free (at the current heading,
// or turned by 90 degrees: across a 1 m door the footprint's width fits with 0.2 m each side,
// its length with 0.13 m); it holds there until the
// track has passed (or is lost), then follows the path again. No clock, no DDS.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/control/footprint_distance.hpp"
#include "amr/geometry/se2.hpp"

namespace amr::control {

struct RefugeParams {
  bool enabled = true;
  // A track counts when it is ahead along the path by at most this (centre to centre), comes
  // against the path's direction (cos of the angle between its velocity and the path's reverse
  // >= head_on_cos) and its lane meets the footprint's.
  double trigger_distance_m = 8.0;
  double head_on_cos = 0.9;
  // The swept lane is the track's disc moved along the path; a refuge's footprint keeps
  // lane_margin_m from it (the tracker's radius of a box seen end-on is short of its half width)
  // and static_margin_m from the other points.
  double lane_margin_m = 0.25;
  double static_margin_m = 0.17;
  // Passing is possible when one side of the lane has footprint width + lane_margin_m +
  // static_margin_m free all the way to the track: then no refuge (the field steps aside).
  // Candidates: along the path from search_behind_m behind to search_ahead_m ahead of the robot,
  // every along_step_m, up to max_lateral_m beside it, every lateral_step_m.
  double search_ahead_m = 4.0;
  double search_behind_m = 4.0;
  double max_lateral_m = 1.4;
  double along_step_m = 0.1;
  double lateral_step_m = 0.05;
  // Reachable: the L-shaped way there (along the path, then across), at planning_speed_mps, ends
  // time_margin_s before the track's disc reaches the refuge; the footprint swept along it
  // keeps sweep_margin_m from the static points, and the rays to the refuge's corners pass no
  // point closer than sweep_margin_m (seen free).
  double planning_speed_mps = 0.4;
  double planning_turn_rate_radps = 0.8;  // a refuge turned by 90 degrees costs this turn too
  double time_margin_s = 1.0;
  double sweep_margin_m = 0.03;
  // Among the valid candidates, clearance beyond the margins counts up to robust_cap_m, more
  // room from the lane up to lane_preference_m, then the shorter way; ahead of the robot first,
  // then behind.
  double robust_cap_m = 0.05;
  double lane_preference_m = 0.15;
  // Passed: the track's predicted disc is pass_margin_m beyond the refuge's footprint, against
  // the path's direction, or it was not seen for lost_timeout_s (predicted meanwhile: the
  // tracker's moving flag comes and goes while a box closes in on a robot that stands); and no
  // point is in the lane (its disc's radius + 0.1 m about the line it came along) from beside
  // the refuge to lane_clear_distance_m ahead. After max_hold_s the robot leaves anyway.
  double pass_margin_m = 0.3;
  double lost_timeout_s = 3.0;
  double lane_clear_distance_m = 4.0;
  double max_hold_s = 40.0;
  // Points within the track's radius + this of its centre move with it (not static).
  double track_points_radius_m = 0.35;

  std::vector<std::string> validate() const;
};

/// A moving obstacle as the refuge sees it (odom).
struct RefugeTrack {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
};

enum class RefugeState : std::uint8_t {
  kIdle,      // no head-on track, or the lane leaves room to pass
  kApproach,  // driving to the refuge (target: first along the path, then across)
  kHold,      // at the refuge, waiting for the track to pass
  kLeave,     // the track has passed: back to where the across leg began, at the refuge's heading
  kNone,      // a head-on track, no room to pass and no refuge: the field steps aside
};
std::string_view toString(RefugeState state);

struct RefugeOutput {
  RefugeState state = RefugeState::kIdle;
  Eigen::Vector2d target_m = Eigen::Vector2d::Zero();  // where to drive now (odom)
  Eigen::Vector2d refuge_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;             // the refuge's heading
  double static_clearance_m = 0.0;  // the refuge's footprint to the static points
  double lane_clearance_m = 0.0;    // ... to the lane, when chosen
  bool active() const {
    return state == RefugeState::kApproach || state == RefugeState::kHold ||
           state == RefugeState::kLeave;
  }
};

class RefugePlanner {
 public:
  /// Throws std::invalid_argument when params.validate() or the footprint's check fails.
  RefugePlanner(RefugeParams params, const std::vector<Eigen::Vector2d>& footprint);

  /// The path in odom; a new path keeps an active refuge. Allocates here only.
  void setPath(std::span<const Eigen::Vector2d> path);
  /// One cycle: the robot, the obstacle points and the moving tracks (odom).
  const RefugeOutput& update(const geometry::Pose2& pose, std::span<const Eigen::Vector2d> points,
                             std::span<const RefugeTrack> tracks, double dt_s);
  void reset();

  const RefugeOutput& output() const { return out_; }
  const RefugeParams& params() const { return params_; }

 private:
  struct Projection {
    double arc_m = 0.0;
    Eigen::Vector2d point_m = Eigen::Vector2d::Zero();
    Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();
  };
  struct Threat {
    Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
    Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
    double radius_m = 0.0;
    Eigen::Vector2d along =
        Eigen::Vector2d::UnitX();  // the robot's way (the track comes in -along)
    // The lane's extent each side of the line through the track along `along`: its points'
    // (what moves with it), at least its radius.
    double left_m = 0.0;
    double right_m = 0.0;
  };
  struct Candidate {
    Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
    Eigen::Vector2d corner_m = Eigen::Vector2d::Zero();  // end of the along leg
    double yaw_rad = 0.0;
    double static_m = 0.0;
    double lane_m = 0.0;
    double travel_m = 0.0;
    bool ahead = false;
    double score = 0.0;
  };

  Projection project(const Eigen::Vector2d& point) const;
  Projection at(double arc_m) const;
  bool findThreat(const geometry::Pose2& pose, std::span<const RefugeTrack> tracks,
                  Threat& threat) const;
  void collectStatic(std::span<const Eigen::Vector2d> points, std::span<const RefugeTrack> tracks);
  bool passable(const geometry::Pose2& pose, const Threat& threat) const;
  bool search(const geometry::Pose2& pose, const Threat& threat);
  double staticClearance(const Eigen::Vector2d& centre, const Eigen::Matrix2d& rotation,
                         double enough_m) const;
  double laneClearance(const Eigen::Vector2d& centre, const Eigen::Matrix2d& rotation,
                       const Threat& threat) const;
  bool sweepFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                 const Eigen::Matrix2d& rotation) const;
  bool discFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const;
  bool seen(const Eigen::Vector2d& robot, const Eigen::Vector2d& centre,
            const Eigen::Matrix2d& rotation) const;
  void follow(std::span<const RefugeTrack> tracks, double dt_s);
  void measureLane(Threat& threat, std::span<const Eigen::Vector2d> points) const;
  bool passed() const;
  bool laneClear(std::span<const Eigen::Vector2d> points) const;
  Eigen::Vector2d leavePoint() const;

  RefugeParams params_;
  FootprintDistance footprint_;
  std::vector<Eigen::Vector2d> path_;
  std::vector<double> arc_;
  std::vector<Eigen::Vector2d> static_;  // this cycle's static points (grows only)
  std::vector<Candidate> candidates_;    // grows only
  RefugeOutput out_;
  Threat threat_;
  Eigen::Vector2d corner_m_ = Eigen::Vector2d::Zero();  // end of the along leg
  Eigen::Vector2d home_m_ = Eigen::Vector2d::Zero();    // the robot when the track came
  double home_yaw_rad_ = 0.0;
  Eigen::Vector2d lane_origin_m_ = Eigen::Vector2d::Zero();  // the track when the refuge was chosen
  double lane_radius_m_ = 0.0;
  double held_s_ = 0.0;
  bool across_leg_ = false;
  double lost_s_ = 0.0;
  double retry_s_ = 0.0;       // kNone: the next search
  double revalidate_s_ = 0.0;  // active and no better refuge: the next search
};

}  // namespace amr::control
