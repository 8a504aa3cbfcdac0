#pragma once

// Online 2D SLAM, step API (no DDS, no clock): addScan() with a scan in the base frame and the
// odometry pose at its stamp; the odometry increment predicts the pose, a correlative match on
// the map so far corrects it, the two are fused by their covariances (so where the match says
// nothing, e.g. along a featureless corridor, the odometry carries the estimate), and the map
// gets the scan when the robot moved more than min_travel_m / min_rotation_rad (as gmapping and
// slam_toolbox). The map frame is fixed by `initial_pose` (the base at the first scan).
// docs/mapping.md, SLAM.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/laser_scan.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "amr/slam/log_odds_map.hpp"
#include "amr/slam/scan_matcher.hpp"

namespace amr::slam {

struct SlamParams {
  LogOddsParams map;
  MatcherParams matcher;
  geometry::Pose2 initial_pose;      // map -> base at the first scan (slam_toolbox map_start_pose)
  double min_travel_m = 0.1;         // map update when moved farther since the last one
  double min_rotation_rad = 0.1;     // or turned more
  double max_update_range_m = 12.0;  // returns farther are not integrated; +inf rays clear to here
  // Floors of the odometry increment's covariance (the reported one may be too optimistic).
  double min_odom_std_m = 0.005;
  double min_odom_std_rad = 0.002;
  // Odometry covariance grows with the increment at least this much (fraction of the distance
  // and rad per rad), whatever the odometry reports.
  double odom_std_per_m = 0.02;
  double odom_std_per_rad = 0.02;

  std::vector<std::string> validate() const;
};

enum class UpdateStatus {
  kInitialized,   // first scan: the map starts from it
  kMatched,       // match fused with the odometry
  kOdometryOnly,  // no usable match (too few returns, low score): the odometry prediction
  kRejected,      // bad input (non-finite pose/covariance, malformed scan, time backwards)
};
std::string_view toString(UpdateStatus status);

struct UpdateResult {
  UpdateStatus status = UpdateStatus::kRejected;
  geometry::Pose2 pose;                                  // map -> base after the update
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of this update's registration
  bool map_updated = false;
  MatchResult match;  // the raw match (when one was tried)
};

struct SlamCounters {
  std::uint64_t scans = 0;
  std::uint64_t matched = 0;
  std::uint64_t odometry_only = 0;
  std::uint64_t rejected = 0;
  std::uint64_t map_updates = 0;
  std::uint64_t rays_no_information = 0;  // NaN / -inf: never clear
  std::uint64_t rays_free = 0;            // +inf: cleared up to max_update_range_m
};

class Slam {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit Slam(SlamParams params);

  /// `scan` in the base frame (ray i at angle_min + i * increment, REP-117 ranges: NaN and -inf
  /// carry no information, +inf is free to range_max); `odom_pose` odom -> base at the scan's
  /// stamp, `odom_covariance` its (x, y, yaw) covariance as the odometry reports it.
  UpdateResult addScan(const geometry::LaserScanData& scan, const geometry::Pose2& odom_pose,
                       const Eigen::Matrix3d& odom_covariance, std::int64_t t_ns);
  /// As above, with every real return of the same merge in the base frame as well (the fused
  /// `/scan_points`, x and y): a `/scan` bin keeps only its nearest return, so a wall seen
  /// through a door beside its jamb, or a far wall between two near returns of the other lidar,
  /// is lost from it. The returns are matched and marked as hits; the bins only clear (up to the
  /// cell before their range; +inf as above). Non-finite returns are skipped.
  UpdateResult addScan(const geometry::LaserScanData& scan,
                       const std::vector<Eigen::Vector2d>& returns_base,
                       const geometry::Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance,
                       std::int64_t t_ns);

  bool initialized() const { return initialized_; }
  geometry::Pose2 pose() const { return pose_; }  // map -> base, last scan
  const Eigen::Matrix3d& covariance() const { return covariance_; }
  geometry::Pose2 mapToOdom() const { return map_to_odom_; }  // pose * odom_pose^-1
  maps::OccupancyGrid map() const { return map_.toOccupancyGrid(); }
  const LogOddsMap& logOddsMap() const { return map_; }
  const SlamCounters& counters() const { return counters_; }
  const SlamParams& params() const { return params_; }

 private:
  UpdateResult update(const geometry::LaserScanData& scan,
                      const std::vector<Eigen::Vector2d>* returns_base,
                      const geometry::Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance,
                      std::int64_t t_ns);
  // `returns_base` null: hits from the bins; else hits from the returns (points_), bins clear.
  void integrate(const geometry::LaserScanData& scan, const geometry::Pose2& pose,
                 bool hits_from_returns);

  SlamParams params_;
  LogOddsMap map_;
  ScanMatcher matcher_;
  bool initialized_ = false;
  std::int64_t last_t_ns_ = 0;
  geometry::Pose2 pose_;
  geometry::Pose2 last_odom_;
  Eigen::Matrix3d last_odom_cov_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();
  geometry::Pose2 map_to_odom_;
  geometry::Pose2 last_update_pose_;  // where the map last got a scan
  SlamCounters counters_;
  std::vector<Eigen::Vector2d> points_;  // the returns matched and (with returns) marked; reused
};

}  // namespace amr::slam
