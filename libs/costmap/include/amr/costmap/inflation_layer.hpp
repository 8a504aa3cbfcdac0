#pragma once

// Inflation layer: costs that fall off with the distance to the nearest lethal cell, exactly as
// costmap_2d's InflationLayer::computeCost defines them, with d the Euclidean distance between
// cell centres in cells (exact: a distance transform, not an approximate wavefront):
//   d == 0                         -> 254 (lethal)
//   d * resolution <= inscribed    -> 253 (inscribed)
//   d <= inflation radius in cells -> (uint8) (252 * exp(-cost_scaling_factor *
//                                                        (d * resolution - inscribed)))
//   farther                        -> untouched (0 once the master was reset)
// The inflation radius in cells is ceil(inflation_radius_m / resolution) as costmap_2d's
// cellDistance (with a 1e-9 guard, so 0.55 m at 0.05 m is 11 cells, not 12 by the rounding of
// 0.55 / 0.05). Inflation never lowers a cost; an unknown cell takes an inflated cost only when it
// is >= 253 (or > 0 with inflate_unknown), as costmap_2d.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/costmap/footprint.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

struct InflationLayerParams {
  double inflation_radius_m = 0.55;  // costs reach this far from a lethal cell (nav2_params.yaml)
  double cost_scaling_factor = 3.0;  // 1/m: the exponential's rate (nav2_params.yaml)
  bool inflate_unknown = false;      // unknown cells take any inflated cost
  bool inflate_around_unknown = false;  // unknown cells are inflated like lethal ones

  std::vector<std::string> validate() const;
};

class InflationLayer final : public Layer {
 public:
  /// The radii come from the footprint polygon (base_footprint frame). Throws
  /// std::invalid_argument when params.validate() or validateFootprint() report errors.
  InflationLayer(InflationLayerParams params, const std::vector<Eigen::Vector2d>& footprint);

  std::string_view name() const override { return "inflation_layer"; }
  const FootprintRadii& radii() const { return radii_; }
  const InflationLayerParams& params() const { return params_; }
  /// ceil(inflation_radius_m / resolution) of the current master.
  std::int64_t inflationRadiusCells() const { return radius_cells_; }

  /// The cost at `distance_cells` from a lethal cell for the current resolution (computeCost).
  std::uint8_t computeCost(double distance_cells) const;

  void matchGeometry(const CostmapGeometry& geometry) override;
  void updateBounds(CellBox& bounds) override;
  void updateCosts(Costmap& master, const CellBox& box) override;

 private:
  InflationLayerParams params_;
  FootprintRadii radii_;
  double resolution_m_ = 0.05;
  std::int64_t radius_cells_ = 0;
  std::vector<std::uint8_t> cost_by_d2_;  // cost for each squared distance 0..radius_cells^2
  // Distance transform scratch (reused).
  std::vector<std::int64_t> column_;  // per cell: squared distance along its column
  std::vector<std::int64_t> d2_;
  std::vector<std::int64_t> envelope_f_;
  std::vector<std::int64_t> envelope_s_;
  std::vector<std::int64_t> envelope_t_;
};

}  // namespace amr::costmap
