#include "amr/costmap/layered_costmap.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace amr::costmap {

namespace {

std::uint32_t cellsOf(double length_m, double resolution_m) {
  return static_cast<std::uint32_t>(std::llround(length_m / resolution_m));
}

}  // namespace

std::vector<std::string> LayeredCostmapParams::validate() const {
  std::vector<std::string> errors;
  if (!std::isfinite(resolution_m) || !(resolution_m > 0.0)) {
    errors.emplace_back("resolution_m must be finite and > 0");
    return errors;
  }
  for (const auto& [name, value] : {std::pair{"width_m", width_m}, {"height_m", height_m}}) {
    if (!std::isfinite(value) || !(value >= resolution_m)) {
      errors.push_back(std::string(name) + " must be finite and at least one cell (resolution_m)");
    } else if (value / resolution_m > 100000.0) {
      errors.push_back(std::string(name) + " must be at most 100000 cells");
    }
  }
  if (!std::isfinite(origin_x_m) || !std::isfinite(origin_y_m)) {
    errors.emplace_back("origin_x_m and origin_y_m must be finite");
  }
  return errors;
}

LayeredCostmap::LayeredCostmap(LayeredCostmapParams params) : params_(params) {
  if (const auto errors = params_.validate(); !errors.empty()) {
    std::string text = "invalid costmap parameters:";
    for (const auto& e : errors)
      text += " " + e + ";";
    throw std::invalid_argument(text);
  }
  CostmapGeometry g;
  g.resolution_m = params_.resolution_m;
  g.origin_x_m = params_.origin_x_m;
  g.origin_y_m = params_.origin_y_m;
  g.width = cellsOf(params_.width_m, params_.resolution_m);
  g.height = cellsOf(params_.height_m, params_.resolution_m);
  master_ = Costmap(g, params_.track_unknown_space ? kNoInformation : kFreeSpace);
}

void LayeredCostmap::addLayer(std::shared_ptr<Layer> layer) {
  if (!layer) throw std::invalid_argument("LayeredCostmap::addLayer: null layer");
  layer->matchGeometry(master_.geometry());
  layers_.push_back(std::move(layer));
}

void LayeredCostmap::setGeometry(const CostmapGeometry& geometry) {
  master_.reframe(geometry);
  for (const auto& layer : layers_)
    layer->matchGeometry(geometry);
}

UpdateResult LayeredCostmap::update(double robot_x_m, double robot_y_m) {
  UpdateResult result;
  result.geometry_changed = cycles_ == 0;
  ++cycles_;
  const CostmapGeometry& current = master_.geometry();
  if (params_.rolling_window) {
    if (std::isfinite(robot_x_m) && std::isfinite(robot_y_m)) {
      // Origins on the frame's lattice of whole cells, so successive windows differ by whole
      // cells exactly and no rounding accumulates.
      const double res = current.resolution_m;
      const auto kx =
          static_cast<std::int64_t>(std::llround((robot_x_m - 0.5 * res * current.width) / res));
      const auto ky =
          static_cast<std::int64_t>(std::llround((robot_y_m - 0.5 * res * current.height) / res));
      if (result.geometry_changed || kx != window_x_cells_ || ky != window_y_cells_) {
        window_x_cells_ = kx;
        window_y_cells_ = ky;
        CostmapGeometry moved = current;
        moved.origin_x_m = static_cast<double>(kx) * res;
        moved.origin_y_m = static_cast<double>(ky) * res;
        setGeometry(moved);
        result.geometry_changed = true;
      }
    }
  } else {
    for (const auto& layer : layers_) {
      if (const auto wanted = layer->wantedGeometry(); wanted && !(*wanted == current)) {
        setGeometry(*wanted);
        result.geometry_changed = true;
        break;
      }
    }
  }

  CellBox bounds;
  for (const auto& layer : layers_)
    layer->updateBounds(bounds);
  const CellBox box = result.geometry_changed ? master_.fullBox()
                                              : bounds.clipped(master_.width(), master_.height());
  result.updated = box;
  if (box.empty()) return result;

  if (!result.geometry_changed) {  // keep the box's costs to find what changed
    before_.resize(static_cast<std::size_t>(box.width() * box.height()));
    auto out = before_.begin();
    for (std::int64_t y = box.min_y; y <= box.max_y; ++y) {
      const auto row =
          master_.data().begin() + static_cast<std::ptrdiff_t>(master_.index(box.min_x, y));
      out = std::copy(row, row + box.width(), out);
    }
  }
  master_.fill(box, master_.defaultValue());
  for (const auto& layer : layers_)
    layer->updateCosts(master_, box);

  if (result.geometry_changed) {
    result.changed = box;
    return result;
  }
  auto old = before_.cbegin();
  for (std::int64_t y = box.min_y; y <= box.max_y; ++y) {
    const auto* row = master_.data().data() + master_.index(box.min_x, y);
    for (std::int64_t x = 0; x < box.width(); ++x, ++old) {
      if (row[x] != *old) result.changed.expand(box.min_x + x, y);
    }
  }
  return result;
}

}  // namespace amr::costmap
