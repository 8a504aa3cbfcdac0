#include "amr/costmap/inflation_layer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amr::costmap {

namespace {

std::int64_t floorDiv(std::int64_t a, std::int64_t b) {  // b > 0
  const std::int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}

}  // namespace

std::vector<std::string> InflationLayerParams::validate() const {
  std::vector<std::string> errors;
  if (!std::isfinite(inflation_radius_m) || inflation_radius_m < 0.0) {
    errors.emplace_back("inflation_radius_m must be finite and >= 0");
  }
  if (!std::isfinite(cost_scaling_factor) || !(cost_scaling_factor > 0.0)) {
    errors.emplace_back("cost_scaling_factor must be finite and > 0");
  }
  return errors;
}

InflationLayer::InflationLayer(InflationLayerParams params,
                               const std::vector<Eigen::Vector2d>& footprint)
    : params_(params) {
  auto errors = params_.validate();
  for (auto& e : validateFootprint(footprint))
    errors.push_back(std::move(e));
  if (!errors.empty()) {
    std::string text = "invalid inflation layer parameters:";
    for (const auto& e : errors)
      text += " " + e + ";";
    throw std::invalid_argument(text);
  }
  radii_ = footprintRadii(footprint);
  matchGeometry(CostmapGeometry{});
}

std::uint8_t InflationLayer::computeCost(double distance_cells) const {
  if (distance_cells == 0.0) return kLethalObstacle;
  if (distance_cells * resolution_m_ <= radii_.inscribed_m) return kInscribedInflatedObstacle;
  const double factor = std::exp(-1.0 * params_.cost_scaling_factor *
                                 (distance_cells * resolution_m_ - radii_.inscribed_m));
  return static_cast<std::uint8_t>((kInscribedInflatedObstacle - 1) * factor);
}

void InflationLayer::matchGeometry(const CostmapGeometry& geometry) {
  if (geometry.resolution_m == resolution_m_ && !cost_by_d2_.empty()) return;
  resolution_m_ = geometry.resolution_m;
  radius_cells_ = std::max<std::int64_t>(
      0, static_cast<std::int64_t>(std::ceil(params_.inflation_radius_m / resolution_m_ - 1e-9)));
  cost_by_d2_.resize(static_cast<std::size_t>(radius_cells_ * radius_cells_ + 1));
  for (std::size_t d2 = 0; d2 < cost_by_d2_.size(); ++d2) {
    cost_by_d2_[d2] = computeCost(std::sqrt(static_cast<double>(d2)));
  }
}

void InflationLayer::updateBounds(CellBox& bounds) {
  bounds = bounds.grown(radius_cells_);
}

void InflationLayer::updateCosts(Costmap& master, const CellBox& box) {
  // Obstacles up to radius_cells_ outside the box still reach into it.
  const CellBox e = box.grown(radius_cells_).clipped(master.width(), master.height());
  if (e.empty()) return;
  const std::int64_t w = e.width();
  const std::int64_t h = e.height();
  const auto n = static_cast<std::size_t>(w * h);
  const std::int64_t inf = w + h;  // farther than any cell of the window
  column_.resize(n);
  d2_.resize(n);
  const auto isSeed = [&](std::uint8_t c) {
    return c == kLethalObstacle || (params_.inflate_around_unknown && c == kNoInformation);
  };

  // Phase 1 (Meijster et al.): distance to the nearest seed in the same column, by rows.
  bool any_seed = false;
  for (std::int64_t y = 0; y < h; ++y) {
    const std::size_t first = master.index(e.min_x, e.min_y + y);
    const auto at = static_cast<std::size_t>(y * w);
    for (std::size_t x = 0; x < static_cast<std::size_t>(w); ++x) {
      if (isSeed(master.data()[first + x])) {
        column_[at + x] = 0;
        any_seed = true;
      } else {
        column_[at + x] =
            y > 0 ? std::min(column_[at + x - static_cast<std::size_t>(w)] + 1, inf) : inf;
      }
    }
  }
  if (!any_seed) return;
  for (std::int64_t y = h - 2; y >= 0; --y) {
    const auto at = static_cast<std::size_t>(y * w);
    for (std::size_t x = 0; x < static_cast<std::size_t>(w); ++x) {
      column_[at + x] =
          std::min(column_[at + x], column_[at + x + static_cast<std::size_t>(w)] + 1);
    }
  }

  // Phase 2: lower envelope of the parabolas (x - i)^2 + g(i)^2 along each row.
  envelope_s_.resize(static_cast<std::size_t>(w));
  envelope_t_.resize(static_cast<std::size_t>(w));
  for (std::int64_t y = 0; y < h; ++y) {
    const std::int64_t* g = column_.data() + y * w;
    std::int64_t* out = d2_.data() + y * w;
    const auto f = [g](std::int64_t x, std::int64_t i) { return (x - i) * (x - i) + g[i] * g[i]; };
    const auto sep = [g](std::int64_t i, std::int64_t u) {
      return floorDiv(u * u - i * i + g[u] * g[u] - g[i] * g[i], 2 * (u - i));
    };
    std::int64_t q = 0;
    envelope_s_[0] = 0;
    envelope_t_[0] = 0;
    for (std::int64_t u = 1; u < w; ++u) {
      while (q >= 0 &&
             f(envelope_t_[static_cast<std::size_t>(q)], envelope_s_[static_cast<std::size_t>(q)]) >
                 f(envelope_t_[static_cast<std::size_t>(q)], u)) {
        --q;
      }
      if (q < 0) {
        q = 0;
        envelope_s_[0] = u;
      } else {
        const std::int64_t wsep = 1 + sep(envelope_s_[static_cast<std::size_t>(q)], u);
        if (wsep < w) {
          ++q;
          envelope_s_[static_cast<std::size_t>(q)] = u;
          envelope_t_[static_cast<std::size_t>(q)] = wsep;
        }
      }
    }
    for (std::int64_t u = w - 1; u >= 0; --u) {
      out[u] = f(u, envelope_s_[static_cast<std::size_t>(q)]);
      if (u == envelope_t_[static_cast<std::size_t>(q)]) --q;
    }
  }

  // Costs into the box only.
  const std::int64_t r2 = radius_cells_ * radius_cells_;
  for (std::int64_t y = box.min_y; y <= box.max_y; ++y) {
    const std::int64_t* d2 = d2_.data() + (y - e.min_y) * w + (box.min_x - e.min_x);
    std::uint8_t* cell = master.data().data() + master.index(box.min_x, y);
    for (std::int64_t x = 0; x < box.width(); ++x) {
      if (d2[x] > r2) continue;
      const std::uint8_t cost = cost_by_d2_[static_cast<std::size_t>(d2[x])];
      const std::uint8_t old = cell[x];
      if (old == kNoInformation) {
        if (params_.inflate_unknown ? cost > kFreeSpace : cost >= kInscribedInflatedObstacle) {
          cell[x] = cost;
        }
      } else {
        cell[x] = std::max(old, cost);
      }
    }
  }
}

}  // namespace amr::costmap
