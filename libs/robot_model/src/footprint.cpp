#include "amr/robot_model/footprint.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <variant>

#include <Eigen/Geometry>

namespace amr::robot_model {
namespace {

// Root <- link through the joints at position 0 (nullopt if the chain is broken).
std::optional<Eigen::Isometry3d> linkInRoot(const RobotModel& model, const std::string& link) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  std::string current = link;
  while (current != model.rootLink()) {
    const auto parent = model.parentLink(current);
    if (!parent) return std::nullopt;
    const std::string* joint = nullptr;
    for (const auto& j : model.fixedJoints()) {
      if (j.child == current) joint = &j.name;
    }
    for (const auto& j : model.movingJoints()) {
      if (j.child == current) joint = &j.name;
    }
    if (joint == nullptr) return std::nullopt;
    if (const auto* moving = model.findMovingJoint(*joint);
        moving != nullptr &&
        (moving->type == JointType::kFloating || moving->type == JointType::kPlanar)) {
      return std::nullopt;  // no defined position 0 transform to place it by
    }
    t = model.jointTransform(*joint, 0.0) * t;
    current = *parent;
  }
  return t;
}

std::optional<Eigen::Vector3d> halfExtents(const Geometry& geometry) {
  if (const auto* box = std::get_if<Box>(&geometry)) return box->size / 2.0;
  if (const auto* cyl = std::get_if<Cylinder>(&geometry)) {
    return Eigen::Vector3d(cyl->radius_m, cyl->radius_m, cyl->length_m / 2.0);
  }
  if (const auto* sph = std::get_if<Sphere>(&geometry)) {
    return Eigen::Vector3d::Constant(sph->radius_m);
  }
  return std::nullopt;
}

}  // namespace

std::vector<Eigen::Vector2d> footprintPolygon(const RobotModel& model,
                                              const FootprintParams& params) {
  for (const auto& link : params.links) {
    if (!model.hasLink(link)) {
      throw RobotModelError(model.source() + ": footprint link '" + link + "' is not in the model");
    }
  }
  const std::vector<std::string>& links = params.links.empty() ? model.linkNames() : params.links;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d lo(kInf, kInf);
  Eigen::Vector2d hi(-kInf, -kInf);
  for (const auto& link : links) {
    const auto& collisions = model.collisions(link);
    if (collisions.empty()) continue;
    const auto root_to_link = linkInRoot(model, link);
    if (!root_to_link) continue;
    for (const auto& collision : collisions) {
      const auto half = halfExtents(collision.geometry);
      if (!half) continue;
      const Eigen::Isometry3d t = *root_to_link * collision.origin.toIsometry();
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) {
          for (double sz : {-1.0, 1.0}) {
            const Eigen::Vector3d p =
                t * Eigen::Vector3d(sx * half->x(), sy * half->y(), sz * half->z());
            lo = lo.cwiseMin(p.head<2>());
            hi = hi.cwiseMax(p.head<2>());
          }
        }
      }
    }
  }
  if (!(lo.x() < hi.x()) || !(lo.y() < hi.y())) {
    throw RobotModelError(model.source() + ": no collision shapes for the robot footprint");
  }
  return {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
}

}  // namespace amr::robot_model
