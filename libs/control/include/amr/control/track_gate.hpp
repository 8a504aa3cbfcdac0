#pragma once

// The crossing gate (docs/control.md, "What the code adds for a real robot"): a path-time check
// of the path ahead against moving tracks. Each track's disc is predicted at constant velocity;
// the robot's footprint swept along the path gives, per arc of the path, when the track occupies
// it. If the robot's go-profile (accelerate to max speed along the path) meets an occupied
// (arc, time) cell, the speed is capped so that the robot stops before that track's strip, never
// inside it: once in a strip the robot goes on. Where tracks crossed the path recently (a
// crossing zone, in odom, forgotten after zone_memory_s) the robot enters only right after a
// crosser left, since the next one may still be hidden behind a door. No clock: update(dt).

#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace amr::control {

struct Obstacle;  // controller.hpp: position, velocity, radius

struct CrossingParams {
  bool enabled =
      false;  // off: see docs/control.md (crossing): every run crossed, clipped at the end
  double horizon_s = 4.0;      // tracks predicted this far at constant velocity
  double lookahead_m = 4.0;    // path checked ahead of the robot's front
  double step_m = 0.05;        // arc sampling of the path
  double min_speed_mps = 0.3;  // slower tracks do not count (a static box with a noisy velocity)
  // A track crosses the path when its velocity is at least this far from the path's direction;
  // one coming along the path (head-on) is the field's (sidestep), not the gate's.
  double min_crossing_angle_rad = 0.7;
  // The path ahead is taken as the straight line from the robot to the path's point this far
  // along it (the planner's path swings around the marks a crosser leaves in the costmap);
  // 0: the path as it is.
  double straighten_m = 2.5;
  // A track is where it was this long ago (the scan, the tracker's window): it is predicted
  // from then.
  double track_latency_s = 0.15;
  double margin_m = 0.05;      // added to a track's radius (the tracker's position error)
  double time_margin_s = 0.1;  // the go-profile keeps this much time from an occupied cell
  // The robot waits with its front this far before a strip, so it enters at speed.
  double stop_margin_m = 0.2;
  // The go-profile's acceleration: below the limit (1 m/s^2), for the jerk limit and the
  // cycle's latency; the robot took 0.85 s, not 0.7, to its first 0.29 m from rest.
  double go_accel_mps2 = 0.6;
  double decel_mps2 = 0.8;     // the cap's braking, v <= sqrt(2 a d) (below the accel limit: jerk)
  double zone_memory_s = 8.0;  // a crossing zone is forgotten this long after its last crosser
  // Enter a remembered zone only if the robot's front gets there this soon after a crosser left.
  double entry_window_s = 0.3;

  std::vector<std::string> validate() const;
};

struct GateResult {
  double speed_cap_mps = std::numeric_limits<double>::infinity();  // |(vx, vy)| at most this
  bool yielding = false;  // the cap is below the max speed: waiting for a moving obstacle
  bool inside = false;    // the footprint is in an occupied strip: it goes on, no cap
  double stop_arc_m = std::numeric_limits<double>::quiet_NaN();  // robot centre, along the path
  // The gate's speed along the path (NaN: the field's command as it is): the cap while it holds
  // the robot before a strip, the max speed while it crosses one (the window is short: a
  // crossing at the field's speed, slowed by the crosser's points, does not fit).
  double drive_speed_mps = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();  // the path's direction at the robot (odom)
  // Where the crossers held for go (unit, odom; zero: none): waiting off the path on that side
  // lengthens the window behind them, so the field's push that way is kept while it holds.
  Eigen::Vector2d crosser_heading = Eigen::Vector2d::Zero();
  std::size_t zones = 0;  // crossing zones remembered
};

class TrackGate {
 public:
  /// footprint: base_footprint polygon (its x extent is the length along the path, its y the
  /// half-width); max_speed and accel: the go-profile. Throws std::invalid_argument when
  /// params.validate() reports errors.
  TrackGate(CrossingParams params, std::span<const Eigen::Vector2d> footprint, double max_speed_mps,
            double accel_mps2);

  /// One step: path (odom polyline), the robot's segment bound (the local goal's segment: the
  /// robot is projected on the path up to it), the robot's position and velocity (odom), the
  /// tracks (odom). Allocates only while its buffers grow.
  GateResult update(double dt_s, std::span<const Eigen::Vector2d> path, std::size_t last_segment,
                    const Eigen::Vector2d& robot_m, const Eigen::Vector2d& velocity_mps,
                    std::span<const Obstacle> tracks);
  /// Forgets the crossing zones.
  void reset();

  const CrossingParams& params() const { return params_; }

 private:
  struct Zone {
    Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();    // where the crosser's line met the path
    Eigen::Vector2d direction = Eigen::Vector2d::UnitY();  // the crosser's heading (unit)
    double radius_m = 0.0;
    double last_seen_s = 0.0;  // a crosser was in the strip
    double last_departure_s = -std::numeric_limits<double>::infinity();  // one left the strip
  };
  struct Sample {
    double arc_m = 0.0;
    Eigen::Vector2d point_m = Eigen::Vector2d::Zero();
    Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();
    bool occupied = false;  // by a track within the horizon
    bool conflict = false;  // ... when the go-profile is there
  };

  double goTime(double distance_m, double v0_mps) const;

  CrossingParams params_;
  double front_m_ = 0.0;
  double back_m_ = 0.0;
  double half_width_m_ = 0.0;
  double max_speed_mps_ = 0.0;
  double accel_mps2_ = 0.0;  // the go-profile's
  double brake_mps2_ = 0.0;  // the limit: can it still stop before a strip?
  double time_s_ = 0.0;
  std::vector<Sample> samples_;
  std::vector<double> cumulative_m_;
  std::vector<Zone> zones_;
};

}  // namespace amr::control
