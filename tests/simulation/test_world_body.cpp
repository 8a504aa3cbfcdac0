#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "amr/geometry/angles.hpp"
#include "world_fixture.hpp"

namespace amr::simulation {
namespace {

using geometry::kPi;
using testing::box;
using testing::corridorScenario;
using testing::labMap;
using testing::scoutMini;

std::vector<SimEvent> eventsOf(const std::vector<SimEvent>& events, EventKind kind) {
  std::vector<SimEvent> out;
  for (const auto& e : events) {
    if (e.kind == kind) out.push_back(e);
  }
  return out;
}

TEST(WorldBody, FollowsTheCommandWithinAccelerationAndVelocityLimits) {
  World world(WorldParams{}, scoutMini(), labMap(), corridorScenario({2.0, 0.0, 0.0}));
  double previous_vx = 0.0;
  for (int i = 0; i < 200; ++i) {
    world.setCommand({3.0, 0.0, 0.0});  // above max_vx_mps (1.0)
    world.step(0.01);
    const double vx = world.truth().twist_body.vx;
    EXPECT_LE(vx - previous_vx, 1.0 * 0.01 + 1e-12);  // max_linear_accel_mps2 1.0
    EXPECT_LE(vx, 1.0 + 1e-12);
    previous_vx = vx;
  }
  EXPECT_NEAR(world.truth().twist_body.vx, 1.0, 1e-12);
  // 1 s ramp (0.5 m) then 1 s at 1 m/s.
  EXPECT_NEAR(world.truth().pose.x, 2.0 + 1.5, 0.011);
  EXPECT_NEAR(world.truth().pose.y, 0.0, 1e-12);
  EXPECT_EQ(world.timeNs(), 2'000'000'000);
}

TEST(WorldBody, BrakesAtTheBrakingLimitAndAcceleratesAtTheAccelerationLimit) {
  WorldParams params;
  params.body.max_linear_accel_mps2 = 1.0;
  params.body.max_linear_decel_mps2 = 2.0;
  World world(params, scoutMini(), labMap(), corridorScenario({2.0, 0.0, 0.0}));
  for (int i = 0; i < 100; ++i) {  // 1 s at 1 m/s^2: 0.5 m/s after 0.5 s
    world.setCommand({0.5, 0.0, 0.0});
    world.step(0.01);
  }
  ASSERT_NEAR(world.truth().twist_body.vx, 0.5, 1e-12);
  // A zero command: 2 m/s^2 brings 0.5 m/s to rest in 0.25 s.
  int steps_to_rest = 0;
  double previous_vx = 0.5;
  while (world.truth().twist_body.vx > 0.0 && steps_to_rest < 100) {
    world.setCommand({0.0, 0.0, 0.0});
    world.step(0.01);
    const double vx = world.truth().twist_body.vx;
    EXPECT_GE(vx, previous_vx - 2.0 * 0.01 - 1e-12);
    previous_vx = vx;
    ++steps_to_rest;
  }
  EXPECT_EQ(steps_to_rest, 25);
  // Reversing is no braking: from rest to -0.3 m/s at the acceleration limit (0.3 s).
  for (int i = 0; i < 10; ++i) {
    world.setCommand({-0.3, 0.0, 0.0});
    world.step(0.01);
  }
  EXPECT_NEAR(world.truth().twist_body.vx, -0.1, 1e-9);
}

TEST(WorldBody, DrivingIntoAWallRaisesOneCollisionAndStops) {
  // East end wall at x = 28; the footprint front is at x + length / 2.
  World world(WorldParams{}, scoutMini(), labMap(), corridorScenario({26.5, 0.0, 0.0}));
  for (int i = 0; i < 500; ++i) {
    world.setCommand({0.5, 0.0, 0.0});
    world.step(0.01);
  }
  const auto events = world.takeEvents();
  const auto collisions = eventsOf(events, EventKind::kCollision);
  ASSERT_EQ(collisions.size(), 1U);
  EXPECT_EQ(collisions[0].detail, "wall");
  const RobotTruth truth = world.truth();
  EXPECT_TRUE(truth.in_collision);
  EXPECT_EQ(truth.twist_body, geometry::Twist2{});
  const double front = truth.pose.x + 0.5 * scoutMini().footprint_length_m;
  EXPECT_LE(front, 28.0);
  EXPECT_GT(front, 28.0 - 0.01);
  EXPECT_NEAR(collisions[0].robot_pose.x, truth.pose.x, 0.01);

  // Backing off ends the contact; driving in again is a second episode.
  for (int i = 0; i < 100; ++i) {
    world.setCommand({-0.3, 0.0, 0.0});
    world.step(0.01);
  }
  EXPECT_FALSE(world.truth().in_collision);
  for (int i = 0; i < 300; ++i) {
    world.setCommand({0.3, 0.0, 0.0});
    world.step(0.01);
  }
  EXPECT_EQ(eventsOf(world.takeEvents(), EventKind::kCollision).size(), 1U);
}

TEST(WorldBody, CollidesWithScenarioObstaclesByName) {
  ScenarioSpec s = corridorScenario({5.0, 0.0, 0.0});
  s.obstacles = {box("crate", 6.5, 0.0, 0.4)};
  World world(WorldParams{}, scoutMini(), labMap(), s);
  for (int i = 0; i < 300; ++i) {
    world.setCommand({0.5, 0.0, 0.0});
    world.step(0.01);
  }
  const auto collisions = eventsOf(world.takeEvents(), EventKind::kCollision);
  ASSERT_EQ(collisions.size(), 1U);
  EXPECT_EQ(collisions[0].detail, "crate");
  EXPECT_NEAR(world.truth().pose.x + 0.5 * scoutMini().footprint_length_m, 6.25, 0.01);

  // An overhang above the robot (z_min above its height) is driven under.
  ScenarioSpec over = corridorScenario({5.0, 0.0, 0.0});
  over.obstacles = {box("shelf", 6.5, 0.0, 0.3)};
  over.obstacles[0].shape.z_min_m = 1.0;
  World under(WorldParams{}, scoutMini(), labMap(), over);
  for (int i = 0; i < 500; ++i) {
    under.setCommand({0.5, 0.0, 0.0});
    under.step(0.01);
  }
  EXPECT_TRUE(eventsOf(under.takeEvents(), EventKind::kCollision).empty());
  EXPECT_GT(under.truth().pose.x, 7.0);  // past the far side (6.75)
}

// A moving box drives into the standing robot; while it overlaps, the robot may drive out of it
// but not through the north wall (y = 1.0) 0.2 m to its left.
TEST(WorldBody, AnOverlappingObstacleDoesNotLetTheRobotThroughAWall) {
  const double half_width = 0.5 * scoutMini().footprint_width_m;
  const double y = 1.0 - half_width - 0.2;
  ScenarioSpec s = corridorScenario({10.0, y, 0.0});
  ObstacleSpec crate = box("crate", 11.2, y, 0.5);
  crate.motion.kind = MotionKind::kConstantVelocity;
  crate.motion.velocity_mps = {-0.4, 0.0};
  s.obstacles = {crate};
  World world(WorldParams{}, scoutMini(), labMap(), s);
  for (int i = 0; i < 300 && !world.truth().in_collision; ++i)
    world.step(0.01);
  ASSERT_TRUE(world.truth().in_collision);
  const auto collisions = eventsOf(world.takeEvents(), EventKind::kCollision);
  ASSERT_EQ(collisions.size(), 1U);
  EXPECT_EQ(collisions[0].detail, "crate");
  for (int i = 0; i < 200; ++i) {
    world.setCommand({0.0, 0.5, 0.0});
    world.step(0.01);
    ASSERT_LE(world.truth().pose.y + half_width, 1.0) << "step " << i;
  }
  EXPECT_GT(world.truth().pose.y + half_width, 1.0 - 0.01);  // it did drive, up to the wall
  EXPECT_EQ(world.truth().twist_body, geometry::Twist2{});
}

TEST(WorldBody, CommandTimeoutStopsTheRobotOnce) {
  WorldParams params;
  params.body.cmd_timeout_s = 0.2;
  World world(params, scoutMini(), labMap(), corridorScenario({2.0, 0.0, 0.0}));
  world.setCommand({0.5, 0.0, 0.0});
  for (int i = 0; i < 150; ++i)
    world.step(0.01);
  const auto events = world.takeEvents();
  const auto timeouts = eventsOf(events, EventKind::kCommandTimeout);
  ASSERT_EQ(timeouts.size(), 1U);
  EXPECT_EQ(timeouts[0].stamp_ns, 200'000'000);  // exactly cmd_timeout after the command
  const RobotTruth truth = world.truth();
  EXPECT_EQ(truth.twist_body, geometry::Twist2{});
  // Accelerated for 0.2 s (to 0.2 m/s), then braked at 1 m/s^2 (max_linear_decel_mps2's
  // default): 0.02 + 0.02 m.
  EXPECT_NEAR(truth.pose.x, 2.04, 1e-3);
  // A new command restarts the base and arms the timeout again.
  world.setCommand({0.5, 0.0, 0.0});
  world.step(0.1);
  EXPECT_GT(world.truth().twist_body.vx, 0.0);
  world.step(1.0);
  EXPECT_EQ(eventsOf(world.takeEvents(), EventKind::kCommandTimeout).size(), 1U);
  EXPECT_EQ(world.truth().twist_body, geometry::Twist2{});
}

TEST(WorldBody, RejectsNonFiniteCommands) {
  World world(WorldParams{}, scoutMini(), labMap(), corridorScenario({2.0, 0.0, 0.0}));
  world.setCommand({0.3, 0.0, 0.0});
  world.step(0.1);
  world.setCommand({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  world.setCommand({0.0, std::numeric_limits<double>::infinity(), 0.0});
  EXPECT_EQ(world.rejectedCommands(), 2U);
  world.step(0.05);
  EXPECT_GT(world.truth().twist_body.vx, 0.0);  // the last good command still holds
  EXPECT_TRUE(world.truth().pose.isFinite());
}

TEST(WorldBody, ReportsEachGoalOnceInOrder) {
  ScenarioSpec s = corridorScenario({1.0, 0.0, 0.0});
  s.goals = {{2.0, 0.0, 0.0}, {3.0, 0.0, 0.0}};
  s.goal_tolerance_m = 0.2;
  World world(WorldParams{}, scoutMini(), labMap(), s);
  for (int i = 0; i < 600; ++i) {
    world.setCommand({0.5, 0.0, 0.0});
    world.step(0.01);
  }
  const auto goals = eventsOf(world.takeEvents(), EventKind::kGoalReached);
  ASSERT_EQ(goals.size(), 2U);
  EXPECT_EQ(goals[0].detail, "goal 0");
  EXPECT_EQ(goals[1].detail, "goal 1");
  EXPECT_NEAR(goals[0].robot_pose.x, 1.8, 0.01);
  EXPECT_NEAR(goals[1].robot_pose.x, 2.8, 0.01);
}

TEST(WorldSampling, SensorsSampleAtExactTimesWhateverTheStep) {
  World world(WorldParams{}, scoutMini(), labMap(), corridorScenario({5.0, 0.0, 0.0}));
  for (int i = 0; i < 130; ++i)
    world.step(1.0 / 130.0);  // 1 s in odd steps
  world.step(1e-6);
  const auto scans = world.takeScans();
  // A scan is complete (and taken) at publication time k / rate; its stamp is its first beam,
  // one scan_time earlier. The rear lidar runs half a period earlier; its first scan starts
  // at 0.
  std::vector<std::int64_t> front_end;
  std::vector<std::int64_t> rear_end;
  for (const auto& s : scans) {
    const std::int64_t end = s.stamp_ns + std::llround(static_cast<double>(s.scan_time_s) * 1e9);
    (s.frame_id == "lidar_front" ? front_end : rear_end).push_back(end);
    EXPECT_NEAR(s.time_increment_s * 360.0, s.scan_time_s, 1e-6);
  }
  ASSERT_EQ(front_end.size(), 7U);
  ASSERT_EQ(rear_end.size(), 7U);
  EXPECT_EQ(scans[0].stamp_ns, 0);
  for (std::size_t k = 0; k < 7; ++k) {
    const std::int64_t front = std::llround(static_cast<double>(k + 1) * 1e9 / 7.0);
    const std::int64_t rear = -std::llround(0.5e9 / 7.0) + front;
    EXPECT_NEAR(static_cast<double>(front_end[k]), static_cast<double>(front), 200.0);
    EXPECT_NEAR(static_cast<double>(rear_end[k]), static_cast<double>(rear), 200.0);
  }
  EXPECT_EQ(world.takeDepthImages().size(), 30U);  // two cameras at 15 Hz
  EXPECT_EQ(world.takeOdometry().size(), 50U);
  const auto imu = world.takeImu();
  ASSERT_EQ(imu.size(), 100U);
  EXPECT_EQ(imu.back().stamp_ns, 1'000'000'000);
}

std::vector<geometry::Pose2> drive(World& world, std::vector<float>* ranges) {
  std::vector<geometry::Pose2> trajectory;
  for (int i = 0; i < 300; ++i) {
    world.setCommand({0.6, 0.2 * std::sin(i * 0.05), 0.3 * std::cos(i * 0.03)});
    world.step(0.01);
    trajectory.push_back(world.truth().pose);
    for (const auto& scan : world.takeScans()) {
      ranges->insert(ranges->end(), scan.ranges_m.begin(), scan.ranges_m.end());
    }
    for (const auto& o : world.obstacles())
      trajectory.push_back(o.pose);
  }
  return trajectory;
}

bool sameBits(const std::vector<geometry::Pose2>& a, const std::vector<geometry::Pose2>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].x != b[i].x || a[i].y != b[i].y || a[i].yaw != b[i].yaw) return false;
  }
  return true;
}

TEST(WorldDeterminism, SameSeedSameRunDifferentSeedDifferentNoise) {
  ScenarioSpec s = corridorScenario({2.0, 0.0, 0.0});
  ObstacleSpec walker = box("walker", 4.0, -0.5, 1.0);
  walker.motion.kind = MotionKind::kWaypoints;
  walker.motion.waypoints = {{4.0, -0.5}, {4.0, 0.5}};
  walker.motion.speed_mps = 0.4;
  walker.motion.ping_pong = true;
  s.obstacles = {walker};
  World a(WorldParams{}, scoutMini(), labMap(), s);
  World b(WorldParams{}, scoutMini(), labMap(), s);
  s.seed = 8;
  World c(WorldParams{}, scoutMini(), labMap(), s);
  std::vector<float> ra;
  std::vector<float> rb;
  std::vector<float> rc;
  const auto ta = drive(a, &ra);
  const auto tb = drive(b, &rb);
  const auto tc = drive(c, &rc);
  EXPECT_TRUE(sameBits(ta, tb));
  ASSERT_EQ(ra.size(), rb.size());
  EXPECT_EQ(0, std::memcmp(ra.data(), rb.data(), ra.size() * sizeof(float)));
  EXPECT_EQ(a.takeImu().back().angular_velocity_radps, b.takeImu().back().angular_velocity_radps);
  // The truth does not depend on the noise; the sensors do.
  EXPECT_TRUE(sameBits(ta, tc));
  ASSERT_EQ(ra.size(), rc.size());
  EXPECT_NE(0, std::memcmp(ra.data(), rc.data(), ra.size() * sizeof(float)));
}

TEST(WorldParamsValidation, InvalidParametersThrow) {
  const auto expectInvalid = [](const WorldParams& params, const std::string& key) {
    const auto errors = params.validate();
    ASSERT_FALSE(errors.empty()) << key;
    EXPECT_EQ(errors[0].rfind(key, 0), 0U) << errors[0];
    EXPECT_THROW(World(params, scoutMini(), labMap(), corridorScenario()), std::invalid_argument);
  };
  EXPECT_TRUE(WorldParams{}.validate().empty());
  WorldParams p;
  p.lidar.rate_hz = 0.0;
  expectInvalid(p, "lidar.rate_hz");
  p = {};
  p.lidar.range_noise_std_m = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(p, "lidar.range_noise_std_m");
  p = {};
  p.lidar.range_max_m = 0.1;
  expectInvalid(p, "lidar.range_max_m");
  p = {};
  p.lidar.dropout_probability = 1.5;
  expectInvalid(p, "lidar.dropout_probability");
  p = {};
  p.camera.width_px = 0;
  expectInvalid(p, "camera.width_px");
  p = {};
  p.camera.hfov_rad = 4.0;
  expectInvalid(p, "camera.hfov_rad");
  p = {};
  p.imu.gyro_bias_time_constant_s = -1.0;
  expectInvalid(p, "imu.gyro_bias_time_constant_s");
  p = {};
  p.imu.initial_gyro_bias_radps = 1.0;
  expectInvalid(p, "imu.initial_gyro_bias_radps");
  p = {};
  p.odometry.covariance.translation_variance_m2_per_m = -1.0;
  expectInvalid(p, "odometry.covariance.translation_variance_m2_per_m");
  p = {};
  p.body.cmd_timeout_s = 0.0;
  expectInvalid(p, "body.cmd_timeout_s");
  p = {};
  p.body.limits.max_vx_mps = -1.0;
  expectInvalid(p, "body.limits.max_vx_mps");
  p = {};
  p.wall_height_m = 0.0;
  expectInvalid(p, "wall_height_m");
  for (const double step_s : {0.0, -0.01, 0.5, std::numeric_limits<double>::quiet_NaN()}) {
    p = {};
    p.max_internal_step_s = step_s;
    expectInvalid(p, "max_internal_step_s");
  }

  maps::OccupancyGrid broken = labMap();
  broken.data.pop_back();
  EXPECT_THROW(World(WorldParams{}, scoutMini(), broken, corridorScenario()),
               std::invalid_argument);
  EXPECT_THROW(World(WorldParams{}, RobotConfig{}, labMap(), corridorScenario()),
               std::invalid_argument);
}

TEST(WorldParamsValidation, InvalidScenarioSpecsThrow) {
  const auto expectInvalid = [](const ScenarioSpec& s, const char* what) {
    EXPECT_THROW(World(WorldParams{}, scoutMini(), labMap(), s), std::invalid_argument) << what;
  };
  ScenarioSpec s = corridorScenario();
  s.start.x = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(s, "start");
  s = corridorScenario();
  s.goal_tolerance_m = 0.0;
  expectInvalid(s, "tolerance");
  s = corridorScenario();
  s.obstacles = {box("flat", 5.0, 0.0, 0.0)};
  expectInvalid(s, "zero height");
  s = corridorScenario();
  s.obstacles = {box("walker", 5.0, 0.0, 0.5)};
  s.obstacles[0].motion.kind = MotionKind::kWaypoints;
  s.obstacles[0].motion.waypoints = {{5.0, 0.0}};
  s.obstacles[0].motion.speed_mps = 0.5;
  expectInvalid(s, "one waypoint");
  s.obstacles[0].motion.kind = MotionKind::kKeyframes;
  s.obstacles[0].motion.keyframes = {{1.0, {5.0, 0.0, 0.0}}, {1.0, {6.0, 0.0, 0.0}}};
  expectInvalid(s, "keyframe times");
  s.obstacles[0].motion.keyframes[1].t_s = 2.0;
  EXPECT_NO_THROW(World(WorldParams{}, scoutMini(), labMap(), s));
}

TEST(WorldScenario, RunsAScenarioLoadedFromAFile) {
  const ScenarioSpec s =
      loadScenario(testing::kSourceDir / "tests/simulation/data/corridor_walker.yaml");
  World world(WorldParams{}, scoutMini(), maps::loadMap(s.map_yaml), s);
  ASSERT_EQ(world.obstacles().size(), 2U);
  EXPECT_EQ(world.obstacles()[1].name, "walker");
  for (int i = 0; i < 200; ++i) {
    world.setCommand({0.5, 0.0, 0.0});
    world.step(0.01);
  }
  EXPECT_TRUE(world.obstacles()[1].pose.isApprox(evaluateMotion(s.obstacles[1], 2.0).pose, 1e-12));
  EXPECT_NEAR(world.obstacles()[1].pose.y, -0.5 + 2.0 * 0.4, 1e-12);
  // From the file's start (1, 0): a 0.5 s ramp (0.125 m) then 1.5 s at 0.5 m/s, past the crate.
  EXPECT_NEAR(world.truth().pose.x, 1.0 + 0.125 + 0.75, 0.006);
  EXPECT_NEAR(world.truth().pose.y, 0.0, 1e-12);
  EXPECT_TRUE(eventsOf(world.takeEvents(), EventKind::kCollision).empty());
}

// Nothing pushes the robot: a walker crossing through the standing robot (noisy sensors on)
// is a collision, and the robot stays exactly where it stands while the walker passes.
TEST(WorldBody, AnObstaclePassingThroughTheStandingRobotDoesNotMoveIt) {
  ScenarioSpec s = corridorScenario({6.0, 0.0, 0.3});
  ObstacleSpec walker;
  walker.name = "walker";
  walker.shape.kind = ShapeKind::kCylinder;
  walker.shape.radius_m = 0.2;
  walker.shape.height_m = 1.7;
  walker.pose = {6.0, -0.9, 0.0};
  walker.motion.kind = MotionKind::kConstantVelocity;
  walker.motion.velocity_mps = {0.0, 0.6};
  s.obstacles = {walker};
  World world(WorldParams{}, scoutMini(), labMap(), s);
  ASSERT_FALSE(world.truth().in_collision);
  bool overlapped = false;
  for (int i = 0; i < 300; ++i) {  // 3 s: the walker crosses y = -0.9 .. 0.9
    world.step(0.01);
    overlapped = overlapped || world.truth().in_collision;
    ASSERT_TRUE(world.truth().pose.isApprox(s.start, 0.0)) << "step " << i;
    ASSERT_EQ(world.truth().twist_body, geometry::Twist2{});
  }
  EXPECT_TRUE(overlapped);
  const auto collisions = eventsOf(world.takeEvents(), EventKind::kCollision);
  ASSERT_EQ(collisions.size(), 1U);
  EXPECT_EQ(collisions[0].detail, "walker");
  EXPECT_FALSE(world.truth().in_collision);  // it has walked on
}

// The internal step is capped: one 1 s step integrates like 100 steps of 10 ms (sensors off,
// so nothing else cuts the step), in free motion and into a wall.
TEST(WorldBody, MotionDoesNotDependOnTheCallersStep) {
  WorldParams params;
  params.lidar.enabled = false;
  params.camera.enabled = false;
  params.imu.enabled = false;
  params.odometry.enabled = false;
  params.body.cmd_timeout_s = 5.0;  // one command drives the whole second
  const auto run = [&](geometry::Pose2 start, geometry::Twist2 cmd, int steps) {
    World world(params, scoutMini(), labMap(), corridorScenario(start));
    world.setCommand(cmd);
    for (int i = 0; i < steps; ++i)
      world.step(1.0 / steps);
    EXPECT_EQ(world.timeNs(), 1'000'000'000);
    return std::make_pair(world.truth(), world.takeEvents());
  };
  const auto [free_one, free_one_events] = run({10.0, 0.0, 0.0}, {0.8, 0.3, 0.5}, 1);
  const auto [free_many, free_many_events] = run({10.0, 0.0, 0.0}, {0.8, 0.3, 0.5}, 100);
  EXPECT_TRUE(free_one.pose.isApprox(free_many.pose, 1e-9));
  EXPECT_NEAR(free_one.pose.x, free_many.pose.x, 1e-9);
  EXPECT_NEAR(free_one.pose.y, free_many.pose.y, 1e-9);
  EXPECT_NEAR(free_one.pose.yaw, free_many.pose.yaw, 1e-9);
  EXPECT_GT(free_one.pose.x, 10.3);  // it did move (ramp to 0.8 m/s in 0.8 s: 0.48 m ahead)
  EXPECT_TRUE(free_one_events.empty());

  // The east wall (x = 28) 0.3 m ahead of the front: contact after about 0.7 s.
  const double half_length = 0.5 * scoutMini().footprint_length_m;
  const geometry::Pose2 start{28.0 - 0.3 - half_length, 0.0, 0.0};
  const auto [wall_one, wall_one_events] = run(start, {0.8, 0.0, 0.0}, 1);
  const auto [wall_many, wall_many_events] = run(start, {0.8, 0.0, 0.0}, 100);
  for (const auto* t : {&wall_one, &wall_many}) {
    EXPECT_TRUE(t->in_collision);
    EXPECT_EQ(t->twist_body, geometry::Twist2{});
    EXPECT_LE(t->pose.x + half_length, 28.0);
    EXPECT_GT(t->pose.x + half_length, 28.0 - 0.01);
  }
  EXPECT_NEAR(wall_one.pose.x, wall_many.pose.x, 1e-9);
  for (const auto* events : {&wall_one_events, &wall_many_events}) {
    const auto collisions = eventsOf(*events, EventKind::kCollision);
    ASSERT_EQ(collisions.size(), 1U);
    EXPECT_EQ(collisions[0].detail, "wall");
  }
  EXPECT_EQ(wall_one_events.front().stamp_ns, wall_many_events.front().stamp_ns);
}

TEST(WorldBody, TeleportClearsTheContact) {
  WorldParams params;
  params.strict_scenario = false;  // the start overlaps a wall on purpose
  World world(params, scoutMini(), labMap(), corridorScenario({27.8, 0.0, 0.0}));
  ASSERT_EQ(world.scenarioWarnings().size(), 1U);
  EXPECT_TRUE(world.truth().in_collision);  // starts overlapping the east wall
  ASSERT_EQ(world.takeEvents().size(), 1U);
  world.setRobotPose({10.0, 0.0, kPi});
  EXPECT_FALSE(world.truth().in_collision);
  world.step(0.1);
  EXPECT_FALSE(world.truth().in_collision);
  EXPECT_TRUE(world.takeEvents().empty());
}

// A scenario that cannot be right on its map is refused at construction with the key path
// (issue 10): the start outside the map or overlapping a wall or an obstacle, a goal outside
// the map or in a wall, an obstacle that never comes near the map.
std::string scenarioError(const ScenarioSpec& s) {
  try {
    World world(WorldParams{}, scoutMini(), labMap(), s);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return {};
}

TEST(WorldScenarioFit, ImpossibleScenariosAreRefusedWithTheKeyPath) {
  EXPECT_NE(scenarioError(corridorScenario({-500.0, 3.0, 0.0}))
                .find("start: (-500.00, 3.00) is outside the map"),
            std::string::npos);
  EXPECT_NE(
      scenarioError(corridorScenario({27.8, 0.0, 0.0}))
          .find("start: the robot's footprint at (27.80, 0.00) overlaps an occupied map cell"),
      std::string::npos);
  ScenarioSpec on_box = corridorScenario({5.0, 0.0, 0.0});
  on_box.obstacles.push_back(box("crate", 5.2, 0.0, 0.5));
  EXPECT_NE(scenarioError(on_box).find(
                "start: the robot's footprint at (5.00, 0.00) overlaps obstacles[0] 'crate'"),
            std::string::npos);
  ScenarioSpec far_goal = corridorScenario();
  far_goal.goals.push_back({900.0, 0.0, 0.0});
  EXPECT_NE(scenarioError(far_goal).find("goals[1]: (900.00, 0.00) is outside the map"),
            std::string::npos);
  ScenarioSpec wall_goal = corridorScenario();
  wall_goal.goals = {{28.02, 0.0, 0.0}};  // on the corridor's east wall
  EXPECT_NE(scenarioError(wall_goal).find("goals[0]: (28.02, 0.00) is in an occupied map cell"),
            std::string::npos);
  ScenarioSpec lost_box = corridorScenario();
  lost_box.obstacles.push_back(box("lost", 300.0, 300.0, 0.5));
  EXPECT_NE(scenarioError(lost_box).find(
                "obstacles[0] 'lost': at (300.00, 300.00) it never reaches the map"),
            std::string::npos);
  // Every problem is named, not just the first.
  ScenarioSpec both = lost_box;
  both.start = {-500.0, 0.0, 0.0};
  const std::string err = scenarioError(both);
  EXPECT_NE(err.find("start:"), std::string::npos) << err;
  EXPECT_NE(err.find("obstacles[0]"), std::string::npos) << err;
}

// A resolution that shrinks the map (the same cells at a tenth of the size) puts the whole
// scenario outside it.
TEST(WorldScenarioFit, AMapTooSmallForTheScenarioIsRefused) {
  maps::OccupancyGrid tiny = labMap();
  tiny.resolution_m /= 10.0;
  ScenarioSpec s = corridorScenario({20.0, 0.0, 0.0});
  std::string err;
  try {
    World world(WorldParams{}, scoutMini(), tiny, s);
  } catch (const ScenarioError& e) {
    err = e.what();
  }
  EXPECT_NE(err.find("start: (20.00, 0.00) is outside the map"), std::string::npos) << err;
  EXPECT_NE(err.find("goals[0]"), std::string::npos) << err;
}

// A crossing obstacle may start outside the map: what counts is that it comes near it.
TEST(WorldScenarioFit, MovingObstacleThatEntersTheMapIsFineAndNonStrictWarns) {
  ScenarioSpec s = corridorScenario();
  ObstacleSpec walker = box("walker", 10.5, -80.0, 1.7);
  walker.motion.kind = MotionKind::kConstantVelocity;
  walker.motion.velocity_mps = {0.0, 1.0};
  s.obstacles.push_back(walker);
  EXPECT_EQ(scenarioError(s), "");
  WorldParams lenient;
  lenient.strict_scenario = false;
  World world(lenient, scoutMini(), labMap(), corridorScenario({-500.0, 0.0, 0.0}));
  ASSERT_EQ(world.scenarioWarnings().size(), 1U);
  EXPECT_NE(world.scenarioWarnings()[0].find("start:"), std::string::npos);
}

}  // namespace
}  // namespace amr::simulation