#include "amr/simulation/robot_config.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include "amr/robot_model/blocked_sectors.hpp"
#include "amr/robot_model/mecanum.hpp"

namespace amr::simulation {

namespace {

using robot_model::RobotModel;
using robot_model::RobotModelError;

constexpr const char* kBaseLink = "base_link";

Eigen::Isometry3d requireFixed(const RobotModel& model, const std::string& from,
                               const std::string& to) {
  const auto t = model.fixedTransform(from, to);
  if (!t) {
    throw RobotModelError(model.source() + ": no fixed transform " + from + " -> " + to +
                          " (frame missing or behind a moving joint)");
  }
  return *t;
}

// Link pose in base_link: through fixed joints, or one moving joint (wheels) at position 0.
std::optional<Eigen::Isometry3d> linkInBase(const RobotModel& model, const std::string& link) {
  if (link == kBaseLink) return Eigen::Isometry3d::Identity();
  if (auto t = model.fixedTransform(kBaseLink, link)) return t;
  for (const auto& joint : model.movingJoints()) {
    if (joint.child != link) continue;
    if (auto parent = linkInBase(model, joint.parent)) {
      return *parent * model.jointTransform(joint.name, 0.0);
    }
  }
  return std::nullopt;
}

// Local axis-aligned half extents of a collision primitive (conservative for cylinders).
std::optional<Eigen::Vector3d> halfExtents(const robot_model::Geometry& geometry) {
  if (const auto* box = std::get_if<robot_model::Box>(&geometry)) return box->size / 2.0;
  if (const auto* cyl = std::get_if<robot_model::Cylinder>(&geometry)) {
    return Eigen::Vector3d(cyl->radius_m, cyl->radius_m, cyl->length_m / 2.0);
  }
  if (const auto* sph = std::get_if<robot_model::Sphere>(&geometry)) {
    return Eigen::Vector3d::Constant(sph->radius_m);
  }
  return std::nullopt;  // meshes are not used for the footprint
}

}  // namespace

RobotConfig robotConfigFromModel(const RobotModel& model) {
  RobotConfig config;
  config.base_frame_id = kBaseLink;
  if (!model.hasLink(kBaseLink)) throw RobotModelError(model.source() + ": no link base_link");
  config.base_link_height_m = requireFixed(model, model.rootLink(), kBaseLink).translation().z();

  for (const char* frame : {"lidar_front", "lidar_rear"}) {
    LidarMount mount;
    mount.frame_id = frame;
    mount.base_to_sensor = requireFixed(model, kBaseLink, frame);
    mount.blocked_sectors_rad =
        robot_model::lidarBlockedSectors(model, mount.base_to_sensor, kBaseLink);
    config.lidars.push_back(std::move(mount));
  }
  for (const char* frame :
       {"camera_front_depth_optical_frame", "camera_rear_depth_optical_frame"}) {
    CameraMount mount;
    mount.frame_id = frame;
    mount.base_to_optical = requireFixed(model, kBaseLink, frame);
    config.cameras.push_back(std::move(mount));
  }
  config.imu_frame_id = "camera_front_imu_frame";
  config.base_to_imu = requireFixed(model, kBaseLink, config.imu_frame_id);

  const robot_model::MecanumExtractParams extract;
  const auto wheels = robot_model::extractMecanumGeometry(model, extract);
  config.wheels.wheel_radius_m = wheels.wheel_radius_m;
  config.wheels.half_length_m = wheels.half_length_m;
  config.wheels.half_width_m = wheels.half_width_m;
  config.wheel_joint_names = {extract.joints.front_left, extract.joints.front_right,
                              extract.joints.rear_left, extract.joints.rear_right};

  // Footprint and height: bounding box of every collision primitive in base_link.
  double max_x = 0.0;
  double max_y = 0.0;
  double max_z = 0.0;
  for (const auto& link : model.linkNames()) {
    const auto& collisions = model.collisions(link);
    if (collisions.empty()) continue;
    const auto base_to_link = linkInBase(model, link);
    if (!base_to_link) continue;
    for (const auto& collision : collisions) {
      const auto half = halfExtents(collision.geometry);
      if (!half) continue;
      const Eigen::Isometry3d t = *base_to_link * collision.origin.toIsometry();
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) {
          for (double sz : {-1.0, 1.0}) {
            const Eigen::Vector3d p =
                t * Eigen::Vector3d(sx * half->x(), sy * half->y(), sz * half->z());
            max_x = std::max(max_x, std::abs(p.x()));
            max_y = std::max(max_y, std::abs(p.y()));
            max_z = std::max(max_z, p.z());
          }
        }
      }
    }
  }
  if (max_x <= 0.0 || max_y <= 0.0) {
    throw RobotModelError(model.source() + ": no collision shapes for the robot footprint");
  }
  config.footprint_length_m = 2.0 * max_x;
  config.footprint_width_m = 2.0 * max_y;
  config.height_m = config.base_link_height_m + max_z;
  return config;
}

}  // namespace amr::simulation
