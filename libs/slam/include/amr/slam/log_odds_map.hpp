#pragma once

// Log-odds occupancy grid that grows as the robot explores: a hit adds log_odds_hit to the cell
// holding the return, every cell the ray crossed before it adds log_odds_miss, clamped to
// [log_odds_min, log_odds_max]. Rays go through the shared ray caster (amr/grid/raycast.hpp).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/grid/grid_geometry.hpp"
#include "amr/maps/occupancy_grid.hpp"

namespace amr::slam {

struct LogOddsParams {
  double resolution_m = 0.05;      // cell edge
  double initial_size_m = 20.0;    // side of the first square, centred on the first pose
  double grow_margin_m = 5.0;      // the map grows by at least this on a side that is too small
  double max_side_m = 400.0;       // never larger (cells beyond are not updated, counted)
  double log_odds_hit = 0.85;      // p = 0.70 per hit
  double log_odds_miss = -0.4;     // p = 0.40 per pass
  double log_odds_min = -2.0;      // clamp: a cell can turn occupied again after few hits
  double log_odds_max = 3.5;       // clamp: and free again after a moved obstacle
  double occupied_log_odds = 0.6;  // above: 100 in map() and used for matching
  double free_log_odds = -0.6;     // below: 0 in map(); in between: -1 (unknown)

  std::vector<std::string> validate() const;
};

class LogOddsMap {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit LogOddsMap(LogOddsParams params);

  /// Square of initial_size_m around `centre` (map frame), all unknown. Clears the map.
  void reset(const Eigen::Vector2d& centre);
  /// Grows the grid (keeping its contents) so that the box [lo, hi] fits, up to max_side_m.
  void ensureContains(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

  /// One ray from `origin`: the cells crossed before `end` get a miss; the cell of `end` gets a
  /// hit when `hit` (a return), a miss as well when not (a free "+inf" ray ending at range_max).
  void integrateRay(const Eigen::Vector2d& origin, const Eigen::Vector2d& end, bool hit);
  /// A miss for every cell the ray crosses before the cell of `end` (not that cell).
  void integrateFree(const Eigen::Vector2d& origin, const Eigen::Vector2d& end);
  /// A hit for the cell of `point` (nothing outside the grid: counted as clipped).
  void integrateHit(const Eigen::Vector2d& point);

  const grid::GridGeometry& geometry() const { return geometry_; }
  const LogOddsParams& params() const { return params_; }
  float logOdds(const grid::Cell& c) const {
    return cells_[static_cast<std::size_t>(c.y * geometry_.size.width + c.x)];
  }
  bool occupied(const grid::Cell& c) const { return logOdds(c) > params_.occupied_log_odds; }
  /// 0 / 100 / -1 as nav_msgs/OccupancyGrid (origin yaw 0).
  maps::OccupancyGrid toOccupancyGrid() const;
  /// Cells a ray would have updated outside max_side_m.
  std::uint64_t clippedRays() const { return clipped_rays_; }

 private:
  LogOddsParams params_;
  grid::GridGeometry geometry_;
  std::vector<float> cells_;
  std::uint64_t clipped_rays_ = 0;
};

}  // namespace amr::slam
