// The shipped scenarios run in the World: a robot left standing at its start is never hit, and
// the sensor set-ups the scenarios exist for hold (the corridor box is in the lidar plane, the
// low box is invisible to the lidars and seen by the front depth camera).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "amr/maps/map_io.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/simulation/robot_config.hpp"
#include "amr/simulation/scenario.hpp"
#include "amr/simulation/world.hpp"

namespace {

namespace fs = std::filesystem;
namespace sim = amr::simulation;

sim::ScenarioSpec load(const std::string& name) {
  return sim::loadScenario(fs::path(AMR_SOURCE_DIR) / "config/scenarios" / (name + ".yaml"));
}

const sim::RobotConfig& robot() {
  static const sim::RobotConfig config = sim::robotConfigFromModel(
      amr::robot_model::loadUrdfFile(fs::path(AMR_SOURCE_DIR) / "config/robot/scout_mini.urdf"));
  return config;
}

sim::World makeWorld(const sim::ScenarioSpec& s, const sim::WorldParams& params) {
  return sim::World(params, robot(), amr::maps::loadMap(s.map_yaml), s);
}

// Noise-free sensors: exact comparisons between two renderings.
sim::WorldParams exactSensors() {
  sim::WorldParams p;
  p.lidar.range_noise_std_m = 0.0;
  p.lidar.dropout_probability = 0.0;
  p.camera.noise_std_m_at_1m = 0.0;
  return p;
}

std::size_t beamNearest(const sim::LaserScanData& scan, double angle_rad) {
  const double i = (angle_rad - scan.angle_min_rad) / scan.angle_increment_rad;
  return static_cast<std::size_t>(std::lround(i)) % scan.ranges_m.size();
}

class ShippedScenarioInWorld : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenarioInWorld, RobotStandingAtTheStartIsNeverHit) {
  const sim::ScenarioSpec s = load(GetParam());
  sim::WorldParams params;  // sensors off: only bodies and obstacles matter here
  params.lidar.enabled = false;
  params.camera.enabled = false;
  params.imu.enabled = false;
  params.odometry.enabled = false;
  sim::World world = makeWorld(s, params);
  const int steps = static_cast<int>(s.time_limit_s / 0.01);
  for (int i = 0; i < steps; ++i) {
    world.step(0.01);
    for (const auto& e : world.takeEvents()) {
      ASSERT_NE(e.kind, sim::EventKind::kCollision)
          << e.detail << " at t = " << 1e-9 * static_cast<double>(e.stamp_ns) << " s";
    }
  }
  EXPECT_FALSE(world.truth().in_collision);
}

INSTANTIATE_TEST_SUITE_P(All, ShippedScenarioInWorld,
                         ::testing::Values("corridor_static", "narrow_passage", "moving_headon",
                                           "crossing", "low_obstacle", "office_tour",
                                           "office_person", "corridor_blocked"),
                         [](const auto& param_info) { return param_info.param; });

TEST(ShippedScenarioSensors, CorridorBoxIsInTheLidarPlane) {
  const sim::ScenarioSpec s = load("corridor_static");
  sim::World world = makeWorld(s, exactSensors());
  const sim::LidarMount& front = robot().lidars.at(0);
  const double lidar_x = front.base_to_sensor.translation().x();
  const double lidar_y = front.base_to_sensor.translation().y();
  // The front lidar on the line of box_a (6.0, 0.45, 0.5 m box), 1.0 m before its face.
  world.setRobotPose({5.75 - 1.0 - lidar_x, 0.45 - lidar_y, 0.0});
  const sim::LaserScanData scan = world.renderLidar(0);
  EXPECT_NEAR(scan.ranges_m.at(beamNearest(scan, 0.0)), 1.0, 0.03);
}

TEST(ShippedScenarioSensors, LowBoxIsMissedByTheLidarsAndSeenByTheFrontCamera) {
  sim::ScenarioSpec with_box = load("low_obstacle");
  sim::ScenarioSpec without_box = with_box;
  without_box.obstacles.clear();
  sim::World world = makeWorld(with_box, exactSensors());
  sim::World empty = makeWorld(without_box, exactSensors());
  // 0.5 m from the front camera to the box face (box x 7.8 .. 8.2).
  const double camera_x = robot().cameras.at(0).base_to_optical.translation().x();
  const amr::geometry::Pose2 pose{7.8 - 0.5 - camera_x, 0.0, 0.0};
  world.setRobotPose(pose);
  empty.setRobotPose(pose);

  for (std::size_t lidar = 0; lidar < robot().lidars.size(); ++lidar) {
    const sim::LaserScanData a = world.renderLidar(lidar);
    const sim::LaserScanData b = empty.renderLidar(lidar);
    ASSERT_EQ(a.ranges_m.size(), b.ranges_m.size());
    for (std::size_t i = 0; i < a.ranges_m.size(); ++i) {
      if (std::isinf(b.ranges_m[i])) {
        EXPECT_TRUE(std::isinf(a.ranges_m[i])) << "lidar " << lidar << " beam " << i;
      } else {
        EXPECT_NEAR(a.ranges_m[i], b.ranges_m[i], 1e-4) << "lidar " << lidar << " beam " << i;
      }
    }
  }

  const sim::DepthImageData a = world.renderDepth(0);
  const sim::DepthImageData b = empty.renderDepth(0);
  ASSERT_EQ(a.depth_mm.size(), b.depth_mm.size());
  int closer = 0;
  int box_face = 0;
  for (std::size_t i = 0; i < a.depth_mm.size(); ++i) {
    if (a.depth_mm[i] == 0) continue;
    if (b.depth_mm[i] == 0 || a.depth_mm[i] + 50 < b.depth_mm[i]) ++closer;
    if (std::abs(static_cast<int>(a.depth_mm[i]) - 500) < 30) ++box_face;
  }
  // The box covers a band of rows below the horizon across much of the image width.
  EXPECT_GT(closer, a.width);
  EXPECT_GT(box_face, a.width / 2);
}

}  // namespace
