#include "amr/robot_model/blocked_sectors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <variant>

namespace amr::robot_model {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// a - b wrapped into (-pi, pi], as amr::geometry::angleDifference (not linked here).
double angleDifference(double a, double b) {
  double wrapped = std::remainder(a - b, kTwoPi);
  if (wrapped <= -kPi) wrapped += kTwoPi;
  return wrapped;
}

}  // namespace

std::vector<AngularSector> lidarBlockedSectors(const RobotModel& model,
                                               const Eigen::Isometry3d& base_to_sensor,
                                               std::string_view chassis_link) {
  std::vector<AngularSector> sectors;
  const Eigen::Isometry3d sensor_to_base = base_to_sensor.inverse();
  const double scan_z = base_to_sensor.translation().z();
  for (const auto& collision : model.collisions(chassis_link)) {
    const auto* box = std::get_if<Box>(&collision.geometry);
    if (box == nullptr) continue;
    const Eigen::Isometry3d base_to_box = collision.origin.toIsometry();
    const Eigen::Vector3d half = box->size / 2.0;
    const Eigen::Vector3d centre = base_to_box.translation();
    if (scan_z <= centre.z() - half.z() || scan_z >= centre.z() + half.z()) continue;
    const Eigen::Vector3d lidar_in_box = base_to_box.inverse() * base_to_sensor.translation();
    if (std::abs(lidar_in_box.x()) < half.x() && std::abs(lidar_in_box.y()) < half.y()) {
      sectors.emplace_back(-kPi, kPi);
      continue;
    }
    const Eigen::Vector3d c_sensor =
        sensor_to_base * Eigen::Vector3d(centre.x(), centre.y(), scan_z);
    const double ref = std::atan2(c_sensor.y(), c_sensor.x());
    double lo = 0.0;
    double hi = 0.0;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d corner_base =
            base_to_box * Eigen::Vector3d(sx * half.x(), sy * half.y(), 0.0);
        const Eigen::Vector3d p =
            sensor_to_base * Eigen::Vector3d(corner_base.x(), corner_base.y(), scan_z);
        const double rel = angleDifference(std::atan2(p.y(), p.x()), ref);
        lo = std::min(lo, rel);
        hi = std::max(hi, rel);
      }
    }
    const double from = ref + lo;
    const double to = ref + hi;
    if (from < -kPi) {
      sectors.emplace_back(from + kTwoPi, kPi);
      sectors.emplace_back(-kPi, to);
    } else if (to > kPi) {
      sectors.emplace_back(from, kPi);
      sectors.emplace_back(-kPi, to - kTwoPi);
    } else {
      sectors.emplace_back(from, to);
    }
  }
  return sectors;
}

}  // namespace amr::robot_model
