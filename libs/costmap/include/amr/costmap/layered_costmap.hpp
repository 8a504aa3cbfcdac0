#pragma once

// The master costmap and its layers, run in order each cycle (docs/perception.md, Costmaps). A
// global costmap (frame map) takes its geometry from the static layer's map; a rolling window
// (frame odom) stays centred on the robot, aligned with the frame's axes, and moves by whole
// cells, keeping the cells that stay inside. Each cycle reports the box of the cells whose cost
// changed, which is what /global_costmap/costmap_updates carries.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "amr/costmap/costmap.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

struct LayeredCostmapParams {
  double resolution_m = 0.05;  // cell edge (a static map's own resolution replaces it)
  // Size: the rolling window's, or a global costmap's until a layer asks for another (a static
  // map). Rounded to whole cells; need not be square.
  double width_m = 6.0;
  double height_m = 6.0;
  double origin_x_m = 0.0;  // global costmap without a static map: corner of cell (0, 0)
  double origin_y_m = 0.0;
  bool rolling_window = false;       // centred on the robot each cycle (local costmap)
  bool track_unknown_space = false;  // master default: 255 (unknown) instead of 0 (free)

  std::vector<std::string> validate() const;
};

struct UpdateResult {
  CellBox updated;  // the cells recomputed this cycle (the layers' bounds, clipped)
  CellBox changed;  // the smallest box holding every cell whose cost changed (may be empty)
  // Origin, size or resolution changed (first cycle, new map size, window moved): every cell was
  // recomputed and `changed` is the whole map; publish the whole costmap, not an update.
  bool geometry_changed = false;
};

class LayeredCostmap {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit LayeredCostmap(LayeredCostmapParams params);

  /// Layers run in the order they were added (static, obstacle, inflation).
  void addLayer(std::shared_ptr<Layer> layer);
  const std::vector<std::shared_ptr<Layer>>& layers() const { return layers_; }

  /// One cycle with the robot at (robot_x_m, robot_y_m) in the costmap frame (used by the
  /// rolling window only): move the window or take a layer's geometry, collect the bounds,
  /// reset the master there, let each layer write its costs, report what changed.
  UpdateResult update(double robot_x_m, double robot_y_m);

  const Costmap& costmap() const { return master_; }
  const LayeredCostmapParams& params() const { return params_; }
  std::uint64_t cycles() const { return cycles_; }

 private:
  void setGeometry(const CostmapGeometry& geometry);

  LayeredCostmapParams params_;
  Costmap master_;
  std::vector<std::shared_ptr<Layer>> layers_;
  std::vector<std::uint8_t> before_;  // the updated box before the cycle (reused)
  std::int64_t window_x_cells_ = 0;   // rolling window origin in whole cells of the frame
  std::int64_t window_y_cells_ = 0;
  std::uint64_t cycles_ = 0;
};

}  // namespace amr::costmap
