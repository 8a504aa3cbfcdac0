#pragma once

// Obstacle layer: marks the returns of the range sensors and clears by ray tracing from the
// sensor to each return, as costmap_2d's ObstacleLayer (its own grid of 254 / 0 / default, kept
// between cycles; all clearing of a cycle before all marking). What a ray means comes from scan
// fusion (docs/fusion.md): a return marks its cell and clears the cells before it; a "+inf" ray
// (nothing within range) clears up to its range; a ray without information (NaN, -inf, a blocked
// sector) is not given to the layer at all, so it never clears.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/costmap/layer.hpp"
#include "amr/geometry/laser_scan.hpp"
#include "amr/geometry/se2.hpp"

namespace amr::costmap {

/// "+inf": the sensor saw nothing along `direction` (costmap frame, any length > 0) up to range_m.
struct FreeRay {
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
  double range_m = 0.0;  // may be +inf: clears up to raytrace_max_range_m
};

/// One sensor reading in the costmap frame (a node transforms /scan_points and the "+inf" bins of
/// /scan into it).
struct Observation {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // where every ray starts (the sensor)
  std::vector<Eigen::Vector3f> points;                 // returns; z above the floor
  std::vector<FreeRay> free_rays;

  void clear() {
    points.clear();
    free_rays.clear();
  }
};

/// Adds a planar scan taken by a sensor at `sensor_pose` (costmap frame), its plane `z_m` above
/// the floor, and sets out.origin_m to the sensor: a finite range in [range_min, range_max] is a
/// return, +inf a free ray up to range_max; NaN, -inf and finite ranges out of bounds carry no
/// information and are left out.
void appendScan(const geometry::LaserScanData& scan, const geometry::Pose2& sensor_pose, double z_m,
                Observation& out);

enum class CombinationMethod {
  kMax,        // master = max(master, layer), the layer's unknown cells left out (costmap_2d's 1)
  kOverwrite,  // master = layer where the layer knows the cell (costmap_2d's 0)
};

struct ObstacleLayerParams {
  // Planar distance from the observation's origin within which a return marks.
  double obstacle_min_range_m = 0.0;
  double obstacle_max_range_m = 2.5;
  // Cells between these distances along a ray are cleared (beyond: the ray stops clearing).
  double raytrace_min_range_m = 0.0;
  double raytrace_max_range_m = 3.0;
  // Returns outside this band (z above the floor) neither mark nor clear (costmap_2d).
  double min_obstacle_height_m = 0.0;
  double max_obstacle_height_m = 2.0;
  bool track_unknown_space = false;  // cells never seen are unknown (255) instead of free (0)
  CombinationMethod combination_method = CombinationMethod::kMax;

  std::vector<std::string> validate() const;
};

struct ObstacleLayerCounters {
  std::uint64_t observations = 0;
  std::uint64_t points_marked = 0;
  std::uint64_t points_out_of_range = 0;  // beyond [obstacle_min, obstacle_max]: clear only
  std::uint64_t points_out_of_band = 0;   // outside the height band: ignored
  std::uint64_t points_outside_map = 0;   // the cell is outside the grid: not marked
  std::uint64_t points_invalid = 0;       // non-finite: ignored
  std::uint64_t free_rays = 0;
  std::uint64_t free_rays_invalid = 0;  // zero or non-finite direction, NaN range: ignored
};

class ObstacleLayer final : public Layer {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit ObstacleLayer(ObstacleLayerParams params = {});

  std::string_view name() const override { return "obstacle_layer"; }
  /// Queued (copied) and applied by the next update; observations persist as marks until a later
  /// ray clears them.
  void addObservation(const Observation& observation);
  /// Forgets every mark (all cells back to the default) and the queued observations.
  void reset();

  /// The layer's own grid (254 marked, 0 cleared, the default where never seen).
  const Costmap& grid() const { return grid_; }
  const ObstacleLayerCounters& counters() const { return counters_; }
  const ObstacleLayerParams& params() const { return params_; }

  void matchGeometry(const CostmapGeometry& geometry) override;
  void updateBounds(CellBox& bounds) override;
  void updateCosts(Costmap& master, const CellBox& box) override;

 private:
  void set(std::int64_t x, std::int64_t y, std::uint8_t cost);
  bool inBand(const Eigen::Vector3f& p) const;
  void clearAlong(const Eigen::Vector2d& origin, const Eigen::Vector2d& unit, double length_m,
                  bool spare_end_cell, const grid::Cell& end_cell);
  void raytrace(const Observation& observation);
  void mark(const Observation& observation);

  ObstacleLayerParams params_;
  std::uint8_t default_value_;
  Costmap grid_;
  grid::GridGeometry lattice_;
  std::vector<Observation> pending_;  // reused: [0, pending_count_) are queued
  std::size_t pending_count_ = 0;
  CellBox changed_;
  ObstacleLayerCounters counters_;
};

}  // namespace amr::costmap
