#pragma once

// Correlative scan-to-map matching (Olson, "Real-time correlative scan matching", 2009): the
// scan's points are scored on a smoothed likelihood field of the map's occupied cells, over a
// window of (x, y, yaw) around the odometry prediction; then finer passes around the best pose
// (halving steps, bilinear field). The match's covariance is the second moment of the score
// distribution over the coarse window, so a direction along which the scan says nothing (a long
// featureless corridor) comes out with a large variance and the odometry carries it.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/se2.hpp"
#include "amr/slam/log_odds_map.hpp"

namespace amr::slam {

struct MatcherParams {
  double search_xy_m = 0.25;                   // half-width of the window in x and y
  double search_yaw_rad = 0.10471975512;       // half-width in yaw (6 deg)
  double coarse_yaw_step_rad = 0.01745329252;  // 1 deg; the x/y step is one cell
  int refine_levels = 3;                       // finer passes, each halving the steps
  double sigma_m = 0.05;  // likelihood field: Gaussian of the distance to a hit
  // p(pose) ~ exp((score - best) / (temperature * points)): how sharply the score is read.
  double score_temperature = 0.002;
  double min_score = 0.35;      // mean field value at the best pose; below: no match
  std::size_t min_points = 30;  // fewer usable returns: no match
  // Returns farther are not matched. Shorter than the map's update range (SlamParams::
  // max_update_range_m), so matched points land where the map already has the walls: points
  // past the mapped end of a corridor wall would pull the estimate back.
  double max_range_m = 8.0;
  double min_std_m = 0.01;  // covariance floor (the grid's discretisation)
  double min_std_rad = 0.002;
  // A direction whose score spread reaches this fraction of the window's own (uniform) spread
  // is unconstrained: its variance becomes unconstrained_variance.
  double degenerate_fraction = 0.6;
  double unconstrained_variance_m2 = 100.0;

  std::vector<std::string> validate() const;
};

struct MatchResult {
  bool ok = false;       // false: too few points, or the best score below min_score
  geometry::Pose2 pose;  // map -> base
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // x, y, yaw
  double score = 0.0;  // mean field value of the points at `pose`, 0..1
  std::size_t points = 0;
};

class ScanMatcher {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit ScanMatcher(MatcherParams params);

  /// `points_base`: returns in the base frame. Searches around `prediction` (map -> base).
  MatchResult match(const LogOddsMap& map, const std::vector<Eigen::Vector2d>& points_base,
                    const geometry::Pose2& prediction);

  const MatcherParams& params() const { return params_; }

 private:
  // The field over the window the scan can reach, rebuilt for every match.
  void buildField(const LogOddsMap& map, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  double fieldAt(double cx, double cy) const;  // bilinear, field cell coordinates
  double fieldNearest(std::int64_t ix, std::int64_t iy) const;

  MatcherParams params_;
  std::vector<float> kernel_;  // (2r+1)^2 Gaussian
  int kernel_radius_ = 0;
  std::vector<float> field_;
  std::int64_t field_w_ = 0;
  std::int64_t field_h_ = 0;
  Eigen::Vector2d field_origin_ = Eigen::Vector2d::Zero();  // world corner of field cell (0, 0)
  double resolution_m_ = 0.05;
};

}  // namespace amr::slam
