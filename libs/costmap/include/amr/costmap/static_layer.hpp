#pragma once

// Static layer: the occupancy grid on /map translated into costs as costmap_2d's StaticLayer does
// (interpretValue): unknown (-1) -> 255, or 0 without track_unknown_space; >= lethal_threshold ->
// 254; anything else -> 0 (trinary), or scaled to 0..254 when not trinary. A new map marks only
// the cells whose cost differs from the previous map's (same geometry), so a map that SLAM
// republishes gives a small update box; in a global costmap the master takes the map's geometry.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amr/costmap/layer.hpp"
#include "amr/maps/occupancy_grid.hpp"

namespace amr::costmap {

struct StaticLayerParams {
  int lethal_threshold = 100;       // occupancy (0..100) at and above which a cell is lethal
  bool track_unknown_space = true;  // -1 -> 255 (unknown); false: -1 -> 0 (free)
  bool trinary_costmap = true;      // false: 1..lethal_threshold-1 scale to 0..254 (Nav2)
  bool use_maximum = false;         // max with the master instead of overwriting it
  bool map_sets_geometry = true;    // a global costmap takes the map's origin, size, resolution

  std::vector<std::string> validate() const;
};

enum class MapStatus {
  kAccepted,
  kInvalid,  // maps::OccupancyGrid::validate() failed (size mismatch, bad resolution or origin)
  kRotated,  // origin yaw != 0: costmaps are axis-aligned with their frame (as costmap_2d)
};
std::string_view toString(MapStatus status);

class StaticLayer final : public Layer {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit StaticLayer(StaticLayerParams params = {});

  std::string_view name() const override { return "static_layer"; }
  /// Translates and keeps the map (the map frame is the costmap frame); the next update applies it.
  MapStatus setMap(const maps::OccupancyGrid& map);
  bool hasMap() const { return has_map_; }

  /// The translation of one occupancy value (interpretValue).
  std::uint8_t interpretValue(std::int8_t occupancy) const;

  void matchGeometry(const CostmapGeometry& geometry) override;
  std::optional<CostmapGeometry> wantedGeometry() const override;
  void updateBounds(CellBox& bounds) override;
  void updateCosts(Costmap& master, const CellBox& box) override;

 private:
  StaticLayerParams params_;
  Costmap map_;  // translated costs in the map's own geometry
  bool has_map_ = false;
  CellBox changed_;            // map cells changed since the last updateBounds
  bool whole_master_ = false;  // a map of another geometry replaced the previous one
  CostmapGeometry master_;
};

}  // namespace amr::costmap
