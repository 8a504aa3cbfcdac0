#include "amr/costmap/obstacle_layer.hpp"

#include <cmath>
#include <stdexcept>

#include "amr/grid/raycast.hpp"

namespace amr::costmap {

void appendScan(const geometry::LaserScanData& scan, const geometry::Pose2& sensor_pose, double z_m,
                Observation& out) {
  out.origin_m = sensor_pose.translation();
  const auto z = static_cast<float>(z_m);
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const float r = scan.ranges_m[i];
    const double bearing =
        sensor_pose.yaw + scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const Eigen::Vector2d dir(std::cos(bearing), std::sin(bearing));
    if (std::isfinite(r)) {
      if (r < scan.range_min_m || r > scan.range_max_m) continue;  // out of bounds: no information
      const Eigen::Vector2d p = out.origin_m + static_cast<double>(r) * dir;
      out.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), z);
    } else if (r > 0.0F) {  // +inf: nothing within range_max
      out.free_rays.push_back({dir, scan.range_max_m});
    }  // NaN, -inf: no information
  }
}

std::vector<std::string> ObstacleLayerParams::validate() const {
  std::vector<std::string> errors;
  const auto range = [&errors](const char* lo_name, double lo, const char* hi_name, double hi) {
    if (!std::isfinite(lo) || lo < 0.0) errors.push_back(std::string(lo_name) + " must be >= 0");
    if (!std::isfinite(hi) || !(hi > 0.0)) errors.push_back(std::string(hi_name) + " must be > 0");
    if (lo > hi) errors.push_back(std::string(lo_name) + " must be <= " + hi_name);
  };
  range("obstacle_min_range_m", obstacle_min_range_m, "obstacle_max_range_m", obstacle_max_range_m);
  range("raytrace_min_range_m", raytrace_min_range_m, "raytrace_max_range_m", raytrace_max_range_m);
  if (!std::isfinite(min_obstacle_height_m) || !std::isfinite(max_obstacle_height_m) ||
      min_obstacle_height_m > max_obstacle_height_m) {
    errors.emplace_back(
        "min_obstacle_height_m and max_obstacle_height_m must be finite, min <= max");
  }
  return errors;
}

ObstacleLayer::ObstacleLayer(ObstacleLayerParams params)
    : params_(params), default_value_(params.track_unknown_space ? kNoInformation : kFreeSpace) {
  if (const auto errors = params_.validate(); !errors.empty()) {
    std::string text = "invalid obstacle layer parameters:";
    for (const auto& e : errors)
      text += " " + e + ";";
    throw std::invalid_argument(text);
  }
  grid_ = Costmap({}, default_value_);
}

void ObstacleLayer::addObservation(const Observation& observation) {
  if (pending_count_ < pending_.size()) {
    pending_[pending_count_] = observation;  // reuses the vectors' capacity
  } else {
    pending_.push_back(observation);
  }
  ++pending_count_;
}

void ObstacleLayer::reset() {
  grid_.fill(default_value_);
  changed_.expand(grid_.fullBox());
  pending_count_ = 0;
}

void ObstacleLayer::matchGeometry(const CostmapGeometry& geometry) {
  if (grid_.width() == 0 && grid_.height() == 0) {
    grid_ = Costmap(geometry, default_value_);
  } else {
    grid_.reframe(geometry);
  }
  lattice_ = geometry.grid();
}

void ObstacleLayer::set(std::int64_t x, std::int64_t y, std::uint8_t cost) {
  std::uint8_t& cell = grid_.data()[grid_.index(x, y)];
  if (cell == cost) return;
  cell = cost;
  changed_.expand(x, y);
}

bool ObstacleLayer::inBand(const Eigen::Vector3f& p) const {
  const auto z = static_cast<double>(p.z());
  return z >= params_.min_obstacle_height_m && z <= params_.max_obstacle_height_m;
}

void ObstacleLayer::clearAlong(const Eigen::Vector2d& origin, const Eigen::Vector2d& unit,
                               double length_m, bool spare_end_cell, const grid::Cell& end_cell) {
  const double to = std::min(length_m, params_.raytrace_max_range_m);
  const bool spare = spare_end_cell && length_m <= params_.raytrace_max_range_m;
  const double from = params_.raytrace_min_range_m;
  if (!(to > from)) return;
  grid::traverseRay(lattice_, origin, unit, to, [&](const grid::CellVisit& v) {
    if (spare && v.cell == end_cell) return grid::Visit::kStop;  // the return's own cell
    if (v.t_exit > from) set(v.cell.x, v.cell.y, kFreeSpace);
    return grid::Visit::kContinue;
  });
}

void ObstacleLayer::raytrace(const Observation& obs) {
  if (!obs.origin_m.allFinite()) return;
  for (const auto& p : obs.points) {
    if (!p.allFinite() || !inBand(p)) continue;
    const Eigen::Vector2d end(static_cast<double>(p.x()), static_cast<double>(p.y()));
    const Eigen::Vector2d d = end - obs.origin_m;
    const double length = d.norm();
    if (!(length > 0.0)) continue;
    const Eigen::Vector2d g = lattice_.worldToCells(end);
    const grid::Cell end_cell{static_cast<std::int64_t>(std::floor(g.x())),
                              static_cast<std::int64_t>(std::floor(g.y()))};
    clearAlong(obs.origin_m, d / length, length, true, end_cell);
  }
  for (const auto& ray : obs.free_rays) {
    const double n = ray.direction.norm();
    if (!std::isfinite(n) || !(n > 0.0) || std::isnan(ray.range_m) || !(ray.range_m > 0.0)) {
      ++counters_.free_rays_invalid;
      continue;
    }
    ++counters_.free_rays;
    clearAlong(obs.origin_m, ray.direction / n, ray.range_m, false, {});
  }
}

void ObstacleLayer::mark(const Observation& obs) {
  if (!obs.origin_m.allFinite()) {
    counters_.points_invalid += obs.points.size();
    return;
  }
  const double min2 = params_.obstacle_min_range_m * params_.obstacle_min_range_m;
  const double max2 = params_.obstacle_max_range_m * params_.obstacle_max_range_m;
  for (const auto& p : obs.points) {
    if (!p.allFinite()) {
      ++counters_.points_invalid;
      continue;
    }
    if (!inBand(p)) {
      ++counters_.points_out_of_band;
      continue;
    }
    const Eigen::Vector2d end(static_cast<double>(p.x()), static_cast<double>(p.y()));
    const double d2 = (end - obs.origin_m).squaredNorm();
    if (d2 < min2 || d2 > max2) {
      ++counters_.points_out_of_range;
      continue;
    }
    const auto cell = grid_.worldToCell(end.x(), end.y());
    if (!cell) {
      ++counters_.points_outside_map;
      continue;
    }
    ++counters_.points_marked;
    set(cell->x, cell->y, kLethalObstacle);
  }
}

void ObstacleLayer::updateBounds(CellBox& bounds) {
  for (std::size_t i = 0; i < pending_count_; ++i)
    raytrace(pending_[i]);
  for (std::size_t i = 0; i < pending_count_; ++i)
    mark(pending_[i]);
  counters_.observations += pending_count_;
  pending_count_ = 0;
  bounds.expand(changed_);
  changed_ = {};
}

void ObstacleLayer::updateCosts(Costmap& master, const CellBox& box) {
  for (std::int64_t y = box.min_y; y <= box.max_y; ++y) {
    const std::uint8_t* in = grid_.data().data() + grid_.index(box.min_x, y);
    std::uint8_t* out = master.data().data() + master.index(box.min_x, y);
    for (std::int64_t i = 0; i < box.width(); ++i) {
      const std::uint8_t cost = in[i];
      if (cost == kNoInformation) continue;
      if (params_.combination_method == CombinationMethod::kOverwrite) {
        out[i] = cost;
      } else if (out[i] == kNoInformation || out[i] < cost) {
        out[i] = cost;
      }
    }
  }
}

}  // namespace amr::costmap
