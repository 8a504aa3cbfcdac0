#include "amr/control/footprint_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace amr::control {

std::vector<std::string> validatePolygon(const std::vector<Eigen::Vector2d>& polygon) {
  std::vector<std::string> errors;
  if (polygon.size() < 3) {
    errors.push_back("footprint needs at least 3 vertices (got " + std::to_string(polygon.size()) +
                     ")");
    return errors;
  }
  double twice_area = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    if (!a.allFinite()) {
      errors.push_back("footprint vertex " + std::to_string(i) + " is not finite");
      return errors;
    }
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  if (std::abs(twice_area) < 1e-9) errors.emplace_back("footprint has zero area");
  return errors;
}

std::vector<Eigen::Vector2d> defaultFootprint() {
  return {{-0.371, -0.285}, {0.371, -0.285}, {0.371, 0.285}, {-0.371, 0.285}};
}

FootprintDistance::FootprintDistance(const std::vector<Eigen::Vector2d>& polygon)
    : vertices_(polygon) {
  const auto errors = validatePolygon(polygon);
  if (!errors.empty()) throw std::invalid_argument(errors.front());
  edges_.reserve(polygon.size());
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    const Eigen::Vector2d d = b - a;
    const double length2 = d.squaredNorm();
    edges_.push_back({a, d, length2 > 0.0 ? 1.0 / length2 : 0.0});
    circumscribed_m_ = std::max(circumscribed_m_, a.norm());
  }
}

FootprintHit FootprintDistance::query(const Eigen::Vector2d& point_body) const {
  FootprintHit hit;
  double best2 = std::numeric_limits<double>::infinity();
  bool inside = false;
  for (const Edge& edge : edges_) {
    const Eigen::Vector2d rel = point_body - edge.start;
    const double t = std::clamp(rel.dot(edge.direction) * edge.inverse_length2, 0.0, 1.0);
    const Eigen::Vector2d closest = edge.start + t * edge.direction;
    const double d2 = (point_body - closest).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      hit.closest_m = closest;
    }
    // Crossing-number test on the same pass (edge from start to start + direction).
    const double y0 = edge.start.y();
    const double y1 = y0 + edge.direction.y();
    if ((y0 > point_body.y()) != (y1 > point_body.y())) {
      const double x_cross =
          edge.start.x() + (point_body.y() - y0) / (y1 - y0) * edge.direction.x();
      if (point_body.x() < x_cross) inside = !inside;
    }
  }
  hit.inside = inside;
  hit.distance_m = inside ? 0.0 : std::sqrt(best2);
  return hit;
}

}  // namespace amr::control
