#include "amr/costmap/footprint.hpp"

#include <algorithm>
#include <limits>

namespace amr::costmap {

namespace {

double distanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

std::vector<std::string> validateFootprint(const std::vector<Eigen::Vector2d>& polygon) {
  std::vector<std::string> errors;
  if (polygon.size() < 3) errors.emplace_back("footprint needs at least 3 vertices");
  for (const auto& v : polygon) {
    if (!v.allFinite()) {
      errors.emplace_back("footprint vertices must be finite");
      break;
    }
  }
  return errors;
}

FootprintRadii footprintRadii(const std::vector<Eigen::Vector2d>& polygon) {
  FootprintRadii r;
  if (polygon.empty()) return r;
  r.inscribed_m = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    r.inscribed_m = std::min(r.inscribed_m, distanceToSegment(origin, a, b));
    r.circumscribed_m = std::max(r.circumscribed_m, a.norm());
  }
  return r;
}

}  // namespace amr::costmap
