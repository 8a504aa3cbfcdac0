#include "amr/costmap/costmap.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace amr::costmap {

void CellBox::expand(std::int64_t x, std::int64_t y) {
  min_x = std::min(min_x, x);
  min_y = std::min(min_y, y);
  max_x = std::max(max_x, x);
  max_y = std::max(max_y, y);
}

void CellBox::expand(const CellBox& other) {
  if (other.empty()) return;
  expand(other.min_x, other.min_y);
  expand(other.max_x, other.max_y);
}

CellBox CellBox::grown(std::int64_t cells) const {
  if (empty()) return *this;
  return {min_x - cells, min_y - cells, max_x + cells, max_y + cells};
}

CellBox CellBox::clipped(std::int64_t width, std::int64_t height) const {
  if (empty()) return {};
  CellBox out{std::max<std::int64_t>(min_x, 0), std::max<std::int64_t>(min_y, 0),
              std::min(max_x, width - 1), std::min(max_y, height - 1)};
  return out.empty() ? CellBox{} : out;
}

std::vector<std::string> CostmapGeometry::validate() const {
  std::vector<std::string> errors;
  if (!std::isfinite(resolution_m) || !(resolution_m > 0.0)) {
    errors.emplace_back("resolution_m must be finite and > 0");
  }
  if (!std::isfinite(origin_x_m) || !std::isfinite(origin_y_m)) {
    errors.emplace_back("origin must be finite");
  }
  return errors;
}

grid::GridGeometry CostmapGeometry::grid() const {
  grid::GridGeometry g;
  g.resolution_m = resolution_m;
  g.origin_x_m = origin_x_m;
  g.origin_y_m = origin_y_m;
  g.origin_yaw_rad = 0.0;
  g.size = {width, height};
  return g;
}

Costmap::Costmap(const CostmapGeometry& geometry, std::uint8_t default_value)
    : geometry_(geometry),
      default_value_(default_value),
      cells_(static_cast<std::size_t>(geometry.width) * geometry.height, default_value) {}

std::optional<grid::Cell> Costmap::worldToCell(double x_m, double y_m) const {
  const double gx = std::floor((x_m - geometry_.origin_x_m) / geometry_.resolution_m);
  const double gy = std::floor((y_m - geometry_.origin_y_m) / geometry_.resolution_m);
  // Written so that NaN fails every comparison.
  if (!(gx >= 0.0 && gy >= 0.0 && gx < static_cast<double>(geometry_.width) &&
        gy < static_cast<double>(geometry_.height))) {
    return std::nullopt;
  }
  return grid::Cell{static_cast<std::int64_t>(gx), static_cast<std::int64_t>(gy)};
}

Eigen::Vector2d Costmap::cellCentre(std::int64_t x, std::int64_t y) const {
  return {geometry_.origin_x_m + (static_cast<double>(x) + 0.5) * geometry_.resolution_m,
          geometry_.origin_y_m + (static_cast<double>(y) + 0.5) * geometry_.resolution_m};
}

CellBox Costmap::fullBox() const {
  if (geometry_.width == 0 || geometry_.height == 0) return {};
  return CellBox::of(0, 0, geometry_.width - 1, geometry_.height - 1);
}

void Costmap::fill(std::uint8_t value) {
  std::fill(cells_.begin(), cells_.end(), value);
}

void Costmap::fill(const CellBox& box, std::uint8_t value) {
  const CellBox b = box.clipped(geometry_.width, geometry_.height);
  if (b.empty()) return;
  for (std::int64_t y = b.min_y; y <= b.max_y; ++y) {
    const auto row = cells_.begin() + static_cast<std::ptrdiff_t>(index(b.min_x, y));
    std::fill(row, row + b.width(), value);
  }
}

void Costmap::reframe(const CostmapGeometry& geometry) {
  const CostmapGeometry old = geometry_;
  std::vector<std::uint8_t> old_cells = std::move(cells_);
  geometry_ = geometry;
  cells_.assign(static_cast<std::size_t>(geometry.width) * geometry.height, default_value_);
  if (old.resolution_m != geometry.resolution_m || old_cells.empty() || cells_.empty()) return;
  // New cell (x, y) is old cell (x + dx, y + dy).
  const auto dx = static_cast<std::int64_t>(
      std::llround((geometry.origin_x_m - old.origin_x_m) / geometry.resolution_m));
  const auto dy = static_cast<std::int64_t>(
      std::llround((geometry.origin_y_m - old.origin_y_m) / geometry.resolution_m));
  const CellBox keep =
      CellBox::of(-dx, -dy, std::int64_t{old.width} - 1 - dx, std::int64_t{old.height} - 1 - dy)
          .clipped(geometry.width, geometry.height);
  if (keep.empty()) return;
  for (std::int64_t y = keep.min_y; y <= keep.max_y; ++y) {
    const auto from =
        old_cells.begin() +
        static_cast<std::ptrdiff_t>((y + dy) * std::int64_t{old.width} + (keep.min_x + dx));
    std::copy(from, from + keep.width(),
              cells_.begin() + static_cast<std::ptrdiff_t>(index(keep.min_x, y)));
  }
}

namespace {

constexpr std::array<std::int8_t, 256> makeTranslationTable() {
  std::array<std::int8_t, 256> table{};
  table[kFreeSpace] = 0;
  for (int i = 1; i < 253; ++i) {
    table[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(1 + (97 * (i - 1)) / 251);
  }
  table[kInscribedInflatedObstacle] = 99;
  table[kLethalObstacle] = 100;
  table[kNoInformation] = -1;
  return table;
}

constexpr std::array<std::int8_t, 256> kTranslation = makeTranslationTable();

}  // namespace

std::int8_t toOccupancyValue(std::uint8_t cost) {
  return kTranslation[cost];
}

maps::OccupancyGrid toOccupancyGrid(const Costmap& costmap) {
  maps::OccupancyGrid grid;
  grid.resolution_m = costmap.resolution();
  grid.origin = {costmap.geometry().origin_x_m, costmap.geometry().origin_y_m, 0.0};
  grid.width = costmap.width();
  grid.height = costmap.height();
  grid.data.resize(costmap.data().size());
  std::transform(costmap.data().begin(), costmap.data().end(), grid.data.begin(),
                 [](std::uint8_t c) { return kTranslation[c]; });
  return grid;
}

void toOccupancyGridUpdate(const Costmap& costmap, const CellBox& box, OccupancyGridUpdate& out) {
  const CellBox b = box.clipped(costmap.width(), costmap.height());
  out.data.clear();
  if (b.empty()) {
    out.x = out.y = out.width = out.height = 0;
    return;
  }
  out.x = static_cast<std::uint32_t>(b.min_x);
  out.y = static_cast<std::uint32_t>(b.min_y);
  out.width = static_cast<std::uint32_t>(b.width());
  out.height = static_cast<std::uint32_t>(b.height());
  out.data.reserve(static_cast<std::size_t>(out.width) * out.height);
  for (std::int64_t y = b.min_y; y <= b.max_y; ++y) {
    for (std::int64_t x = b.min_x; x <= b.max_x; ++x) {
      out.data.push_back(kTranslation[costmap.cost(x, y)]);
    }
  }
}

}  // namespace amr::costmap
