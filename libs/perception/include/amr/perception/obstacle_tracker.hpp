#pragma once

// Moving obstacles from the local costmap (docs/perception.md, Moving obstacles): background
// subtraction over the rolling window (sub-cell motion compensation), blob detection, and
// constant-velocity Kalman tracks in the window's frame (odom). A step API for the
// amr_obstacle_tracker node: give it each new local costmap, the robot's pose in the same frame
// and the costmap's time; read the tracks. No clock, no DDS.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/costmap/costmap.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/perception/background_subtractor.hpp"
#include "amr/perception/blob_detector.hpp"
#include "amr/perception/track_filter.hpp"

namespace amr::perception {

struct TrackerParams {
  TrackFilterParams filter;
  // Association: a detection may update a track when its squared Mahalanobis distance to the
  // predicted position (innovation covariance) is within gate_chi2 (2 dof: 9.21 is 99 %) and it
  // lies within max_association_distance_m; pairs are taken nearest first (gated global nearest
  // neighbour), each track and detection at most once.
  double gate_chi2 = 9.21;
  double max_association_distance_m = 0.8;
  // A detection this close to the prediction is always within the gate: a settled filter's
  // innovation covariance is a few cm, and the silhouette's centre jumps by about a cell or two
  // when the faces in view change (an object passing beside the robot); 0: Mahalanobis only.
  double min_gate_radius_m = 0.25;
  int confirm_hits = 3;  // N: a track is confirmed after N associated frames
  int max_misses = 8;    // M: dropped after M frames in a row without a detection
  // "Moving": confirmed, speed above moving_speed_mps, and the velocity significantly non-zero:
  // v^T P_v^-1 v > moving_chi2 (2 dof: 9.21 is 99 %), so a static object whose blob jitters
  // while the robot drives is not reported as moving.
  double moving_speed_mps = 0.2;
  double moving_chi2 = 9.21;
  // ... and the track has travelled: its distance from where it was born exceeds
  // min_moving_displacement_m plus 3 sigma of its position (the larger axis). A static object's
  // silhouette wobbles as the viewpoint changes (its filter then briefly shows a velocity) but
  // does not travel; 0: no test.
  double min_moving_displacement_m = 0.25;
  double radius_smoothing = 0.3;  // 0..1: weight of a new detection's radius
  // A confirmed track's detection narrower than its radius is re-placed with the track's radius
  // (partly hidden), and shrinks the radius at a fifth of radius_smoothing.
  bool use_track_radius = true;
  // Silhouettes are measured as seen from the robot's centre (odom_to_base), but the returns come
  // from lidars this far from it (the Scout mini's diagonal pair: 0.41 m). Near the robot the
  // faces a lidar sees and their extent differ from the centre's view, so the measured centre
  // errs (0.1 m for a 0.5 m box passing 1 m beside): each measurement's noise gets
  // radius * (viewpoint_offset_m / range)^2 more (in quadrature), in the gate and the correction;
  // 0: off.
  double viewpoint_offset_m = 0.41;

  std::vector<std::string> validate() const;
};

struct ObstacleTrackerParams {
  BackgroundParams background;
  BlobParams blobs;
  TrackerParams tracks;

  std::vector<std::string> validate() const;
};

/// One tracked obstacle, in the costmap's frame (odom for the local window).
struct Track {
  std::uint64_t id = 0;  // unique for the tracker's lifetime, from 1
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();  // [x, y, vx, vy], the filter's
  bool confirmed = false;
  bool moving = false;
  int hits = 0;                                                // frames with a detection
  int misses = 0;                                              // frames in a row without one
  double age_s = 0.0;                                          // since the first detection
  Eigen::Vector2d birth_position_m = Eigen::Vector2d::Zero();  // its first detection
  std::int64_t last_detection_ns = 0;
};

struct TrackerCounters {
  std::uint64_t frames = 0;
  std::uint64_t invalid_frames = 0;  // empty or non-finite window, non-finite pose
  std::uint64_t restarts = 0;        // time went back, a gap, a new resolution: all forgotten
  std::uint64_t detections = 0;
  std::uint64_t tracks_created = 0;
  std::uint64_t tracks_confirmed = 0;
  std::uint64_t tracks_dropped = 0;
};

class ObstacleTracker {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit ObstacleTracker(ObstacleTrackerParams params = {});

  /// One frame: the local window at t_ns and the robot (the scans' origin) in the window's frame.
  /// Returns the confirmed tracks. An invalid frame (see counters) changes nothing.
  std::vector<Track> update(const costmap::Costmap& local_window,
                            const geometry::Pose2& odom_to_base, std::int64_t t_ns);
  void reset();

  /// Every track, tentative ones included.
  const std::vector<Track>& tracks() const { return tracks_; }
  const std::vector<Detection>& detections() const { return detections_; }
  const BackgroundSubtractor& background() const { return background_; }
  const TrackerCounters& counters() const { return counters_; }
  const ObstacleTrackerParams& params() const { return params_; }

 private:
  void associate();
  /// The position `d` measures for `track` (re-placed with the track's radius, see params).
  Eigen::Vector2d measurement(const Track& track, const Detection& d) const;
  /// The extra noise (m, std) of that measurement from the viewpoint (see viewpoint_offset_m).
  double viewpointStd(const Track& track, const Detection& d, const Eigen::Vector2d& z) const;
  void refresh(Track& track, const TrackFilter& filter) const;

  ObstacleTrackerParams params_;
  BackgroundSubtractor background_;
  BlobDetector blobs_;
  std::vector<Detection> detections_;
  std::vector<Track> tracks_;
  std::vector<TrackFilter> filters_;  // parallel to tracks_
  std::vector<int> assigned_;         // per track: detection index or -1 (scratch)
  std::vector<bool> used_;            // per detection (scratch)
  struct Pair {
    double d2;
    std::size_t track;
    std::size_t detection;
  };
  std::vector<Pair> pairs_;
  std::uint64_t next_id_ = 1;
  std::int64_t last_ns_ = 0;
  bool have_time_ = false;
  TrackerCounters counters_;
};

}  // namespace amr::perception
