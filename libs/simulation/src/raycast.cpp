#include "raycast.hpp"

#include <algorithm>

namespace amr::simulation::detail {

namespace {

constexpr std::int8_t kOccupiedThreshold = 50;

// Clips [t0, t1] to where o + t d lies in [lo, hi] along one axis; false when empty.
bool clipSlab(double o, double d, double lo, double hi, double& t0, double& t1) {
  if (d == 0.0) return o >= lo && o <= hi;
  double a = (lo - o) / d;
  double b = (hi - o) / d;
  if (a > b) std::swap(a, b);
  t0 = std::max(t0, a);
  t1 = std::min(t1, b);
  return t0 <= t1;
}

}  // namespace

GridMask::GridMask(const maps::OccupancyGrid& grid)
    : width_(grid.width),
      height_(grid.height),
      size_{grid.width, grid.height},
      resolution_(grid.resolution_m),
      inv_resolution_(1.0 / grid.resolution_m),
      origin_x_(grid.origin.x),
      origin_y_(grid.origin.y),
      origin_yaw_(grid.origin.yaw),
      cos_(std::cos(grid.origin.yaw)),
      sin_(std::sin(grid.origin.yaw)),
      mask_(grid.data.size(), 0) {
  for (std::size_t i = 0; i < grid.data.size(); ++i) {
    mask_[i] = grid.data[i] >= kOccupiedThreshold ? 1 : 0;
  }
}

Eigen::Vector2d GridMask::cellCentre(std::int64_t ix, std::int64_t iy) const {
  const double gx = (static_cast<double>(ix) + 0.5) * resolution_;
  const double gy = (static_cast<double>(iy) + 0.5) * resolution_;
  return {origin_x_ + cos_ * gx - sin_ * gy, origin_y_ + sin_ * gx + cos_ * gy};
}

Solid makeSolid(const ShapeSpec& shape, const geometry::Pose2& pose) {
  Solid s;
  s.kind = shape.kind;
  s.cx = pose.x;
  s.cy = pose.y;
  s.cos_yaw = std::cos(pose.yaw);
  s.sin_yaw = std::sin(pose.yaw);
  s.half_x = 0.5 * shape.size_x_m;
  s.half_y = 0.5 * shape.size_y_m;
  s.radius = shape.radius_m;
  s.z_min = shape.z_min_m;
  s.z_max = shape.zMax();
  s.sphere_cz = shape.z_min_m + shape.radius_m;
  s.bounding_radius = shape.boundingRadius();
  return s;
}

double intersect(const Solid& solid, const Eigen::Vector3d& origin,
                 const Eigen::Vector3d& direction) {
  const double ox = origin.x() - solid.cx;
  const double oy = origin.y() - solid.cy;
  double t0 = 0.0;
  double t1 = kInf;
  switch (solid.kind) {
    case ShapeKind::kBox: {
      // Into the box frame (rotation by -yaw).
      const double lx = solid.cos_yaw * ox + solid.sin_yaw * oy;
      const double ly = -solid.sin_yaw * ox + solid.cos_yaw * oy;
      const double dx = solid.cos_yaw * direction.x() + solid.sin_yaw * direction.y();
      const double dy = -solid.sin_yaw * direction.x() + solid.cos_yaw * direction.y();
      if (!clipSlab(lx, dx, -solid.half_x, solid.half_x, t0, t1)) return kInf;
      if (!clipSlab(ly, dy, -solid.half_y, solid.half_y, t0, t1)) return kInf;
      if (!clipSlab(origin.z(), direction.z(), solid.z_min, solid.z_max, t0, t1)) return kInf;
      return t0;
    }
    case ShapeKind::kCylinder: {
      if (!clipSlab(origin.z(), direction.z(), solid.z_min, solid.z_max, t0, t1)) return kInf;
      const double a = direction.x() * direction.x() + direction.y() * direction.y();
      const double c = ox * ox + oy * oy - solid.radius * solid.radius;
      if (a == 0.0) return c <= 0.0 ? t0 : kInf;
      const double b = ox * direction.x() + oy * direction.y();  // half of the usual b
      const double disc = b * b - a * c;
      if (disc < 0.0) return kInf;
      const double root = std::sqrt(disc);
      t0 = std::max(t0, (-b - root) / a);
      t1 = std::min(t1, (-b + root) / a);
      return t0 <= t1 ? t0 : kInf;
    }
    case ShapeKind::kSphere: {
      const double oz = origin.z() - solid.sphere_cz;
      const double a = direction.squaredNorm();
      const double b = ox * direction.x() + oy * direction.y() + oz * direction.z();
      const double c = ox * ox + oy * oy + oz * oz - solid.radius * solid.radius;
      if (c <= 0.0) return 0.0;
      if (a == 0.0 || b >= 0.0) return kInf;
      const double disc = b * b - a * c;
      if (disc < 0.0) return kInf;
      return (-b - std::sqrt(disc)) / a;
    }
  }
  return kInf;
}

}  // namespace amr::simulation::detail
