#include "amr/slam/log_odds_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "amr/grid/raycast.hpp"

namespace amr::slam {

namespace {
bool finite(double v) {
  return std::isfinite(v);
}
}  // namespace

std::vector<std::string> LogOddsParams::validate() const {
  std::vector<std::string> e;
  if (!finite(resolution_m) || resolution_m < 0.005 || resolution_m > 1.0)
    e.emplace_back("map.resolution_m must be in [0.005, 1]");
  if (!finite(initial_size_m) || initial_size_m < 10.0 * resolution_m)
    e.emplace_back("map.initial_size_m must be >= 10 cells");
  if (!finite(grow_margin_m) || grow_margin_m < resolution_m)
    e.emplace_back("map.grow_margin_m must be >= one cell");
  if (!finite(max_side_m) || max_side_m < initial_size_m || max_side_m / resolution_m > 20000.0)
    e.emplace_back("map.max_side_m must be >= initial_size_m and at most 20000 cells");
  if (!finite(log_odds_hit) || log_odds_hit <= 0.0) e.emplace_back("map.log_odds_hit must be > 0");
  if (!finite(log_odds_miss) || log_odds_miss >= 0.0)
    e.emplace_back("map.log_odds_miss must be < 0");
  if (!finite(log_odds_min) || !finite(log_odds_max) || log_odds_min >= 0.0 || log_odds_max <= 0.0)
    e.emplace_back("map.log_odds_min must be < 0 < map.log_odds_max");
  if (!finite(occupied_log_odds) || !finite(free_log_odds) || free_log_odds >= occupied_log_odds ||
      occupied_log_odds >= log_odds_max || free_log_odds <= log_odds_min)
    e.emplace_back(
        "map.log_odds_min < map.free_log_odds < map.occupied_log_odds < map.log_odds_max required");
  return e;
}

LogOddsMap::LogOddsMap(LogOddsParams params) : params_(params) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument("LogOddsParams: " + errors.front());
  reset(Eigen::Vector2d::Zero());
}

void LogOddsMap::reset(const Eigen::Vector2d& centre) {
  const double res = params_.resolution_m;
  const auto n = static_cast<std::int64_t>(std::ceil(params_.initial_size_m / res));
  geometry_ = grid::GridGeometry{};
  geometry_.resolution_m = res;
  // Origins on multiples of the resolution: growth then only shifts whole cells.
  geometry_.origin_x_m = std::floor((centre.x() - 0.5 * static_cast<double>(n) * res) / res) * res;
  geometry_.origin_y_m = std::floor((centre.y() - 0.5 * static_cast<double>(n) * res) / res) * res;
  geometry_.size = {n, n};
  cells_.assign(static_cast<std::size_t>(n * n), 0.0F);
  clipped_rays_ = 0;
}

void LogOddsMap::ensureContains(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  if (!lo.allFinite() || !hi.allFinite()) return;
  const double res = params_.resolution_m;
  const Eigen::Vector2d a = geometry_.worldToCells(lo);
  const Eigen::Vector2d b = geometry_.worldToCells(hi);
  const std::int64_t w = geometry_.size.width;
  const std::int64_t h = geometry_.size.height;
  const auto margin = static_cast<std::int64_t>(std::ceil(params_.grow_margin_m / res));
  const auto max_cells = static_cast<std::int64_t>(std::floor(params_.max_side_m / res));
  // Cells to add on each side (0 when it fits), each growth at least the margin.
  auto need = [&](double below_zero) {
    return below_zero < 0.0 ? std::max(margin, static_cast<std::int64_t>(std::ceil(-below_zero)))
                            : std::int64_t{0};
  };
  std::int64_t left = need(a.x());
  std::int64_t bottom = need(a.y());
  std::int64_t right = need(static_cast<double>(w) - b.x());
  std::int64_t top = need(static_cast<double>(h) - b.y());
  if (left + right + bottom + top == 0) return;
  const auto cap = [&](std::int64_t size, std::int64_t& first, std::int64_t& second) {
    while (size + first + second > max_cells && (first > 0 || second > 0)) {
      const std::int64_t over = size + first + second - max_cells;
      std::int64_t& larger = first >= second ? first : second;
      larger -= std::min(over, larger);
    }
  };
  cap(w, left, right);
  cap(h, bottom, top);
  if (left + right + bottom + top == 0) return;
  const std::int64_t nw = w + left + right;
  const std::int64_t nh = h + bottom + top;
  std::vector<float> grown(static_cast<std::size_t>(nw * nh), 0.0F);
  for (std::int64_t y = 0; y < h; ++y) {
    std::copy_n(cells_.begin() + y * w, w, grown.begin() + (y + bottom) * nw + left);
  }
  cells_ = std::move(grown);
  geometry_.origin_x_m -= static_cast<double>(left) * res;
  geometry_.origin_y_m -= static_cast<double>(bottom) * res;
  geometry_.size = {nw, nh};
}

void LogOddsMap::integrateRay(const Eigen::Vector2d& origin, const Eigen::Vector2d& end, bool hit) {
  const Eigen::Vector2d e = geometry_.worldToCells(end);
  const grid::Cell end_cell{static_cast<std::int64_t>(std::floor(e.x())),
                            static_cast<std::int64_t>(std::floor(e.y()))};
  const bool end_inside = geometry_.size.contains(end_cell);
  if (!end_inside) ++clipped_rays_;
  const auto lo = static_cast<float>(params_.log_odds_min);
  const auto hi = static_cast<float>(params_.log_odds_max);
  const auto miss = static_cast<float>(params_.log_odds_miss);
  const std::int64_t w = geometry_.size.width;
  grid::traverse(geometry_, origin, end, [&](const grid::CellVisit& v) {
    if (hit && v.cell == end_cell) return;
    float& c = cells_[static_cast<std::size_t>(v.cell.y * w + v.cell.x)];
    c = std::clamp(c + miss, lo, hi);
  });
  if (hit && end_inside) {
    float& c = cells_[static_cast<std::size_t>(end_cell.y * w + end_cell.x)];
    c = std::clamp(c + static_cast<float>(params_.log_odds_hit), lo, hi);
  }
}

void LogOddsMap::integrateFree(const Eigen::Vector2d& origin, const Eigen::Vector2d& end) {
  const Eigen::Vector2d e = geometry_.worldToCells(end);
  const grid::Cell end_cell{static_cast<std::int64_t>(std::floor(e.x())),
                            static_cast<std::int64_t>(std::floor(e.y()))};
  if (!geometry_.size.contains(end_cell)) ++clipped_rays_;
  const auto lo = static_cast<float>(params_.log_odds_min);
  const auto hi = static_cast<float>(params_.log_odds_max);
  const auto miss = static_cast<float>(params_.log_odds_miss);
  const std::int64_t w = geometry_.size.width;
  grid::traverse(geometry_, origin, end, [&](const grid::CellVisit& v) {
    if (v.cell == end_cell) return grid::Visit::kStop;
    float& c = cells_[static_cast<std::size_t>(v.cell.y * w + v.cell.x)];
    c = std::clamp(c + miss, lo, hi);
    return grid::Visit::kContinue;
  });
}

void LogOddsMap::integrateHit(const Eigen::Vector2d& point) {
  const Eigen::Vector2d e = geometry_.worldToCells(point);
  const grid::Cell cell{static_cast<std::int64_t>(std::floor(e.x())),
                        static_cast<std::int64_t>(std::floor(e.y()))};
  if (!geometry_.size.contains(cell)) {
    ++clipped_rays_;
    return;
  }
  float& c = cells_[static_cast<std::size_t>(cell.y * geometry_.size.width + cell.x)];
  c = std::clamp(c + static_cast<float>(params_.log_odds_hit),
                 static_cast<float>(params_.log_odds_min),
                 static_cast<float>(params_.log_odds_max));
}

maps::OccupancyGrid LogOddsMap::toOccupancyGrid() const {
  maps::OccupancyGrid g;
  g.resolution_m = geometry_.resolution_m;
  g.origin = {geometry_.origin_x_m, geometry_.origin_y_m, 0.0};
  g.width = static_cast<std::uint32_t>(geometry_.size.width);
  g.height = static_cast<std::uint32_t>(geometry_.size.height);
  g.data.assign(cells_.size(), maps::OccupancyGrid::kUnknown);
  const auto occ = static_cast<float>(params_.occupied_log_odds);
  const auto free = static_cast<float>(params_.free_log_odds);
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const float l = cells_[i];
    g.data[i] = l > occ    ? maps::OccupancyGrid::kOccupied
                : l < free ? maps::OccupancyGrid::kFree
                           : maps::OccupancyGrid::kUnknown;
  }
  return g;
}

}  // namespace amr::slam
