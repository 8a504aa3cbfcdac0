#pragma once

// The plugin interface of the layered costmap, after costmap_2d's: each cycle every layer first
// applies its new inputs and reports which master cells it may change (updateBounds), then the
// master is reset to its default in the union of those boxes and every layer, in order, writes
// its costs there (updateCosts). All layers share the master's geometry.

#include <optional>
#include <string_view>

#include "amr/costmap/costmap.hpp"

namespace amr::costmap {

class Layer {
 public:
  virtual ~Layer() = default;
  virtual std::string_view name() const = 0;

  /// The master took a new geometry (the first cycle, a new static map, a rolling window move):
  /// match it, keeping what the layer knows about the cells that stay inside.
  virtual void matchGeometry(const CostmapGeometry& geometry) = 0;

  /// The geometry this layer needs the master to have (the static layer's map in a global
  /// costmap), or nullopt. Ignored by a rolling window.
  virtual std::optional<CostmapGeometry> wantedGeometry() const { return std::nullopt; }

  /// Applies the inputs given since the last cycle and grows `bounds` (master cells, may reach
  /// outside the map) by every cell whose cost this layer may now give differently. Layers run in
  /// order: a layer sees the bounds of the ones before it (the inflation layer grows them).
  virtual void updateBounds(CellBox& bounds) = 0;

  /// Writes this layer's costs into `master` in `box` (non-empty, inside the map).
  virtual void updateCosts(Costmap& master, const CellBox& box) = 0;
};

}  // namespace amr::costmap
