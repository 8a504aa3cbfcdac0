#include "amr/costmap/static_layer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amr::costmap {

namespace {

// Master cell offset of map cell (0, 0) when both lattices coincide (same resolution, origins a
// whole number of cells apart), as in a global costmap; nullopt otherwise.
std::optional<std::pair<std::int64_t, std::int64_t>> alignedOffset(const CostmapGeometry& map,
                                                                   const CostmapGeometry& master) {
  if (map.resolution_m != master.resolution_m) return std::nullopt;
  const double fx = (map.origin_x_m - master.origin_x_m) / master.resolution_m;
  const double fy = (map.origin_y_m - master.origin_y_m) / master.resolution_m;
  const double rx = std::round(fx);
  const double ry = std::round(fy);
  if (std::abs(fx - rx) > 1e-6 || std::abs(fy - ry) > 1e-6) return std::nullopt;
  return std::pair{static_cast<std::int64_t>(rx), static_cast<std::int64_t>(ry)};
}

}  // namespace

std::vector<std::string> StaticLayerParams::validate() const {
  std::vector<std::string> errors;
  if (lethal_threshold < 1 || lethal_threshold > 100) {
    errors.emplace_back("lethal_threshold must be in [1, 100]");
  }
  return errors;
}

std::string_view toString(MapStatus status) {
  switch (status) {
    case MapStatus::kAccepted:
      return "accepted";
    case MapStatus::kInvalid:
      return "invalid";
    case MapStatus::kRotated:
      return "rotated";
  }
  return "?";
}

StaticLayer::StaticLayer(StaticLayerParams params) : params_(params) {
  if (const auto errors = params_.validate(); !errors.empty()) {
    throw std::invalid_argument("invalid static layer parameters: " + errors.front());
  }
}

std::uint8_t StaticLayer::interpretValue(std::int8_t occupancy) const {
  if (occupancy < 0) {  // nav_msgs unknown; Nav2 compares the unsigned 255
    return params_.track_unknown_space ? kNoInformation : kFreeSpace;
  }
  if (occupancy >= params_.lethal_threshold) return kLethalObstacle;
  if (params_.trinary_costmap) return kFreeSpace;
  const double scale = static_cast<double>(occupancy) / params_.lethal_threshold;
  return static_cast<std::uint8_t>(scale * kLethalObstacle);
}

MapStatus StaticLayer::setMap(const maps::OccupancyGrid& map) {
  if (!map.validate().empty()) return MapStatus::kInvalid;
  if (map.origin.yaw != 0.0) return MapStatus::kRotated;
  CostmapGeometry g;
  g.resolution_m = map.resolution_m;
  g.origin_x_m = map.origin.x;
  g.origin_y_m = map.origin.y;
  g.width = map.width;
  g.height = map.height;
  const bool same_geometry = has_map_ && map_.geometry() == g;
  if (!same_geometry) {
    // Master cells the old map covered may change too: everything is redone once.
    whole_master_ = has_map_;
    map_ = Costmap(g, kNoInformation);
    changed_ = map_.fullBox();
  }
  auto& cells = map_.data();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::uint8_t cost = interpretValue(map.data[i]);
    if (same_geometry && cells[i] != cost) {
      changed_.expand(static_cast<std::int64_t>(i % g.width),
                      static_cast<std::int64_t>(i / g.width));
    }
    cells[i] = cost;
  }
  has_map_ = true;
  return MapStatus::kAccepted;
}

void StaticLayer::matchGeometry(const CostmapGeometry& geometry) {
  master_ = geometry;
}

std::optional<CostmapGeometry> StaticLayer::wantedGeometry() const {
  if (!has_map_ || !params_.map_sets_geometry) return std::nullopt;
  return map_.geometry();
}

void StaticLayer::updateBounds(CellBox& bounds) {
  if (whole_master_) {
    bounds.expand(
        CellBox::of(0, 0, std::int64_t{master_.width} - 1, std::int64_t{master_.height} - 1));
    whole_master_ = false;
  }
  if (changed_.empty()) return;
  const CostmapGeometry& g = map_.geometry();
  if (const auto offset = alignedOffset(g, master_)) {
    bounds.expand(CellBox::of(changed_.min_x + offset->first, changed_.min_y + offset->second,
                              changed_.max_x + offset->first, changed_.max_y + offset->second));
  } else {  // another lattice: the master cells the changed map box overlaps
    const double res = master_.resolution_m;
    const auto cell = [&](double world, double origin) {
      return static_cast<std::int64_t>(std::floor((world - origin) / res));
    };
    bounds.expand(CellBox::of(
        cell(g.origin_x_m + changed_.min_x * g.resolution_m, master_.origin_x_m),
        cell(g.origin_y_m + changed_.min_y * g.resolution_m, master_.origin_y_m),
        cell(g.origin_x_m + (changed_.max_x + 1) * g.resolution_m, master_.origin_x_m),
        cell(g.origin_y_m + (changed_.max_y + 1) * g.resolution_m, master_.origin_y_m)));
  }
  changed_ = {};
}

void StaticLayer::updateCosts(Costmap& master, const CellBox& box) {
  if (!has_map_) return;
  const auto offset = alignedOffset(map_.geometry(), master.geometry());
  for (std::int64_t y = box.min_y; y <= box.max_y; ++y) {
    for (std::int64_t x = box.min_x; x <= box.max_x; ++x) {
      std::int64_t mx = 0;
      std::int64_t my = 0;
      if (offset) {
        mx = x - offset->first;
        my = y - offset->second;
        if (!map_.inBounds(mx, my)) continue;
      } else {  // sample the map at the master cell's centre
        const Eigen::Vector2d c = master.cellCentre(x, y);
        const auto cell = map_.worldToCell(c.x(), c.y());
        if (!cell) continue;
        mx = cell->x;
        my = cell->y;
      }
      const std::uint8_t cost = map_.cost(mx, my);
      if (!params_.use_maximum) {
        master.setCost(x, y, cost);  // costmap_2d's updateWithTrueOverwrite
      } else if (cost != kNoInformation) {
        const std::uint8_t old = master.cost(x, y);
        if (old == kNoInformation || old < cost) master.setCost(x, y, cost);
      }
    }
  }
}

}  // namespace amr::costmap
