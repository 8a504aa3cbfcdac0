#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "amr/files/limits.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/simulation/scenario.hpp"

namespace {

using amr::simulation::evaluateMotion;
using amr::simulation::MotionKind;
using amr::simulation::ObstacleSpec;
using amr::simulation::parseScenario;
using amr::simulation::ScenarioError;
using amr::simulation::ShapeKind;

const std::filesystem::path kScenarioPath =
    std::filesystem::path(AMR_SOURCE_DIR) / "tests/simulation/data/inline.yaml";

std::string mapLine() {
  return "map: " + (std::filesystem::path(AMR_SOURCE_DIR) / "config/maps/cim_lab.yaml").string() +
         "\n";
}

std::string goodScenario() {
  return "name: corridor\n"
         "description: one box and one walker\n" +
         mapLine() +
         "seed: 42\n"
         "time_limit_s: 60\n"
         "start: {x: 1.0, y: 0.0, yaw: 0.0}\n"
         "goals:\n"
         "  - {x: 27.0, y: 0.0, yaw: 3.14159}\n"
         "  - {x: 1.0, y: 0.0}\n"
         "goal_tolerance_m: 0.3\n"
         "obstacles:\n"
         "  - name: box1\n"
         "    shape: {type: box, size_x_m: 0.5, size_y_m: 0.4, height_m: 0.6}\n"
         "    pose: {x: 8.0, y: 0.5}\n"
         "  - name: walker\n"
         "    shape: {type: cylinder, radius_m: 0.2, height_m: 1.7}\n"
         "    pose: {x: 12.0, y: -0.5}\n"
         "    motion:\n"
         "      type: waypoints\n"
         "      waypoints: [[12.0, -0.5], [12.0, 0.5]]\n"
         "      speed_mps: 0.5\n"
         "      ping_pong: true\n"
         "  - name: ball\n"
         "    shape: {type: sphere, radius_m: 0.1, z_min_m: 0.05}\n"
         "    pose: {x: 20.0, y: 0.0}\n"
         "    motion: {type: constant_velocity, velocity_mps: [0.0, 0.2], start_time_s: 1.0, "
         "repeat_period_s: 10.0}\n";
}

TEST(Scenario, ParsesAGoodFile) {
  const auto s = parseScenario(goodScenario(), kScenarioPath);
  EXPECT_EQ(s.name, "corridor");
  EXPECT_EQ(s.description, "one box and one walker");
  EXPECT_TRUE(s.map_yaml.is_absolute());
  EXPECT_EQ(s.map_yaml.filename(), "cim_lab.yaml");
  EXPECT_EQ(s.seed, 42U);
  EXPECT_DOUBLE_EQ(s.time_limit_s, 60.0);
  EXPECT_DOUBLE_EQ(s.start.x, 1.0);
  ASSERT_EQ(s.goals.size(), 2U);
  EXPECT_DOUBLE_EQ(s.goals[0].x, 27.0);
  EXPECT_NEAR(s.goals[0].yaw, 3.14159, 1e-9);
  EXPECT_DOUBLE_EQ(s.goals[1].yaw, 0.0);
  EXPECT_DOUBLE_EQ(s.goal_tolerance_m, 0.3);
  ASSERT_EQ(s.obstacles.size(), 3U);
  EXPECT_EQ(s.obstacles[0].shape.kind, ShapeKind::kBox);
  EXPECT_DOUBLE_EQ(s.obstacles[0].shape.size_y_m, 0.4);
  EXPECT_DOUBLE_EQ(s.obstacles[0].shape.zMax(), 0.6);
  EXPECT_EQ(s.obstacles[0].motion.kind, MotionKind::kStatic);
  EXPECT_EQ(s.obstacles[1].shape.kind, ShapeKind::kCylinder);
  EXPECT_EQ(s.obstacles[1].motion.kind, MotionKind::kWaypoints);
  EXPECT_TRUE(s.obstacles[1].motion.ping_pong);
  EXPECT_EQ(s.obstacles[2].shape.kind, ShapeKind::kSphere);
  EXPECT_DOUBLE_EQ(s.obstacles[2].shape.zMax(), 0.25);
  EXPECT_EQ(s.obstacles[2].motion.kind, MotionKind::kConstantVelocity);
  EXPECT_DOUBLE_EQ(s.obstacles[2].motion.start_time_s, 1.0);
}

TEST(Scenario, RelativeMapIsResolvedAgainstTheScenarioFile) {
  std::string text = goodScenario();
  const std::string line = mapLine();
  text.replace(text.find(line), line.size(), "map: ../../../config/maps/cim_lab.yaml\n");
  const auto s = parseScenario(text, kScenarioPath);
  EXPECT_EQ(s.map_yaml, std::filesystem::weakly_canonical(std::filesystem::path(AMR_SOURCE_DIR) /
                                                          "config/maps/cim_lab.yaml"));
}

// Replaces `from` by `to` in the good scenario and expects an error naming the file and `key`.
void expectError(const std::string& from, const std::string& to, const std::string& key) {
  std::string text = goodScenario();
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  try {
    parseScenario(text, kScenarioPath);
    FAIL() << "no error for " << to;
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(kScenarioPath.string() + ": ", 0), 0U) << what;
    EXPECT_NE(what.find(": " + key + ": "), std::string::npos) << what << " (wanted " << key << ")";
  }
}

TEST(Scenario, EveryBadKeyOrValueNamesFileAndKey) {
  expectError("name: corridor\n", "", "name");
  expectError("name: corridor\n", "name: corridor\nnmae: x\n", "nmae");
  expectError("seed: 42", "seed: -3", "seed");
  expectError("seed: 42", "seed: abc", "seed");
  expectError("time_limit_s: 60", "time_limit_s: 0", "time_limit_s");
  expectError("start: {x: 1.0, y: 0.0, yaw: 0.0}", "start: {x: 1.0, yaw: 0.0}", "start.y");
  expectError("start: {x: 1.0, y: 0.0, yaw: 0.0}", "start: {x: one, y: 0.0}", "start.x");
  expectError("start: {x: 1.0, y: 0.0, yaw: 0.0}", "start: {x: .nan, y: 0.0}", "start.x");
  expectError("start: {x: 1.0, y: 0.0, yaw: 0.0}", "start: {x: 1, y: 0, z: 0}", "start.z");
  expectError("  - {x: 1.0, y: 0.0}\n", "  - {x: 1.0, y: [1]}\n", "goals[1].y");
  expectError("goal_tolerance_m: 0.3", "goal_tolerance_m: -1", "goal_tolerance_m");
  expectError(mapLine(), "map: /nonexistent/map.yaml\n", "map");
  expectError("type: box,", "type: cone,", "obstacles[0].shape.type");
  expectError("size_x_m: 0.5", "size_x_m: 0", "obstacles[0].shape.size_x_m");
  expectError("size_x_m: 0.5", "radius_m: 0.5", "obstacles[0].shape.radius_m");
  expectError("height_m: 1.7", "height_m: 1.7, colour: red", "obstacles[1].shape.colour");
  expectError("  - name: walker", "  - name: box1", "obstacles[1].name");
  expectError("speed_mps: 0.5", "speed_mps: 0", "obstacles[1].motion.speed_mps");
  expectError("[[12.0, -0.5], [12.0, 0.5]]", "[[12.0, -0.5]]", "obstacles[1].motion.waypoints");
  expectError("[[12.0, -0.5], [12.0, 0.5]]", "[[12.0, -0.5], [12.0]]",
              "obstacles[1].motion.waypoints[1]");
  expectError("ping_pong: true", "ping_pong: maybe", "obstacles[1].motion.ping_pong");
  expectError("type: waypoints", "type: teleport", "obstacles[1].motion.type");
  expectError("velocity_mps: [0.0, 0.2]", "velocity_mps: [0.0, 0.0]",
              "obstacles[2].motion.velocity_mps");
  expectError("repeat_period_s: 10.0", "repeat_period_s: 0", "obstacles[2].motion.repeat_period_s");
  expectError("start_time_s: 1.0", "start_time_s: -1", "obstacles[2].motion.start_time_s");
}

TEST(Scenario, ObstaclesMustBeASequence) {
  const std::string text = goodScenario();
  const std::string head = text.substr(0, text.find("obstacles:\n")) + "obstacles: 3\n";
  try {
    parseScenario(head, kScenarioPath);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(": obstacles: "), std::string::npos) << e.what();
  }
}

TEST(Scenario, KeyframeTimesMustIncrease) {
  const std::string keyframes =
      "    motion:\n"
      "      type: keyframes\n"
      "      keyframes:\n"
      "        - {t_s: 0, x: 12.0, y: -0.5}\n"
      "        - {t_s: 0, x: 12.0, y: 0.5}\n";
  expectError(
      "    motion:\n      type: waypoints\n      waypoints: [[12.0, -0.5], [12.0, 0.5]]\n"
      "      speed_mps: 0.5\n      ping_pong: true\n",
      keyframes, "obstacles[1].motion.keyframes[1].t_s");
}

TEST(Scenario, SyntaxErrorAndMissingFileAreScenarioErrors) {
  EXPECT_THROW(parseScenario("name: [unclosed", kScenarioPath), ScenarioError);
  EXPECT_THROW(parseScenario("- a list", kScenarioPath), ScenarioError);
  EXPECT_THROW(amr::simulation::loadScenario("/nonexistent/scenario.yaml"), ScenarioError);
}

std::string loadError(const std::filesystem::path& path) {
  try {
    (void)amr::simulation::loadScenario(path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError for " << path;
  return {};
}

TEST(Scenario, NotARegularFileIsRefused) {
  EXPECT_EQ(loadError("/dev/zero"),
            "/dev/zero: <file>: scenario file is a character device, not a regular file");
  const auto dir = std::filesystem::temp_directory_path() /
                   ("amr_scenario_special_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "fifo.yaml").c_str(), 0600), 0);
  const std::string fifo_msg = loadError(dir / "fifo.yaml");  // must not block
  const std::string dir_msg = loadError(dir);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(fifo_msg,
            (dir / "fifo.yaml").string() + ": <file>: scenario file is a FIFO, not a regular file");
  EXPECT_EQ(dir_msg, dir.string() + ": <file>: scenario file is a directory, not a regular file");
}

TEST(Scenario, FileOverTheSizeLimitIsRefused) {
  const auto big = std::filesystem::temp_directory_path() /
                   ("amr_scenario_big_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(big, std::ios::binary);
    out << "#" << std::string(amr::files::kMaxScenarioFileBytes, ' ');
  }
  const std::string msg = loadError(big);
  std::filesystem::remove(big);
  EXPECT_EQ(
      msg, big.string() + ": <file>: scenario file is 1048577 bytes, more than the limit of 1 MiB");
}

ObstacleSpec keyframeObstacle(bool loop) {
  ObstacleSpec o;
  o.name = "animated";
  o.pose = {5.0, 0.0, 0.0};
  o.motion.kind = MotionKind::kKeyframes;
  o.motion.loop = loop;
  o.motion.keyframes = {{0.0, {5.0, 0.0, 0.0}},
                        {2.0, {5.0, 1.0, amr::geometry::kPi / 2.0}},
                        {6.0, {9.0, 1.0, amr::geometry::kPi / 2.0}},
                        {8.0, {5.0, 0.0, 0.0}}};
  return o;
}

TEST(EvaluateMotion, KeyframeObstacleIsAtTheKeyframePoseAtTheKeyframeTime) {
  const auto o = keyframeObstacle(true);
  for (const auto& kf : o.motion.keyframes) {
    const auto state = evaluateMotion(o, kf.t_s == 8.0 ? 7.999999999 : kf.t_s);
    EXPECT_TRUE(state.pose.isApprox(kf.pose, 1e-6)) << "t " << kf.t_s;
  }
  // Halfway between keyframes 1 and 2: linear in x, velocity of that segment.
  const auto mid = evaluateMotion(o, 4.0);
  EXPECT_NEAR(mid.pose.x, 7.0, 1e-12);
  EXPECT_NEAR(mid.pose.y, 1.0, 1e-12);
  EXPECT_NEAR(mid.pose.yaw, amr::geometry::kPi / 2.0, 1e-12);
  EXPECT_NEAR(mid.velocity_mps.x(), 1.0, 1e-12);
  EXPECT_NEAR(mid.velocity_mps.y(), 0.0, 1e-12);
  // A quarter into the first segment: yaw interpolated too.
  const auto quarter = evaluateMotion(o, 0.5);
  EXPECT_NEAR(quarter.pose.y, 0.25, 1e-12);
  EXPECT_NEAR(quarter.pose.yaw, amr::geometry::kPi / 8.0, 1e-12);
}

TEST(EvaluateMotion, KeyframeLoopWrapsAndNonLoopHolds) {
  const auto looping = keyframeObstacle(true);
  for (double t : {0.5, 3.0, 7.5}) {
    EXPECT_TRUE(
        evaluateMotion(looping, t + 8.0).pose.isApprox(evaluateMotion(looping, t).pose, 1e-9))
        << t;
    EXPECT_TRUE(
        evaluateMotion(looping, t + 80.0).pose.isApprox(evaluateMotion(looping, t).pose, 1e-9))
        << t;
  }
  const auto holding = keyframeObstacle(false);
  const auto late = evaluateMotion(holding, 11.0);
  EXPECT_TRUE(late.pose.isApprox(holding.motion.keyframes.back().pose, 1e-12));
  EXPECT_DOUBLE_EQ(late.velocity_mps.norm(), 0.0);
}

TEST(EvaluateMotion, StartTimeDelaysKeyframes) {
  auto o = keyframeObstacle(true);
  o.motion.start_time_s = 3.0;
  EXPECT_TRUE(evaluateMotion(o, 1.0).pose.isApprox(o.motion.keyframes.front().pose, 1e-12));
  EXPECT_TRUE(evaluateMotion(o, 7.0).pose.isApprox(evaluateMotion(keyframeObstacle(true), 4.0).pose,
                                                   1e-12));
}

TEST(EvaluateMotion, WaypointsWalkThePolylineAtSpeed) {
  ObstacleSpec o;
  o.pose = {0.0, 0.0, 0.0};
  o.motion.kind = MotionKind::kWaypoints;
  o.motion.waypoints = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 2.0}};
  o.motion.speed_mps = 1.0;
  o.motion.ping_pong = true;
  o.motion.loop = false;
  auto s = evaluateMotion(o, 2.0);
  EXPECT_NEAR(s.pose.x, 2.0, 1e-12);
  EXPECT_NEAR(s.pose.y, 0.0, 1e-12);
  EXPECT_NEAR(s.pose.yaw, 0.0, 1e-12);
  EXPECT_NEAR(s.velocity_mps.x(), 1.0, 1e-12);
  s = evaluateMotion(o, 5.0);  // 1 m up the second segment
  EXPECT_NEAR(s.pose.x, 4.0, 1e-12);
  EXPECT_NEAR(s.pose.y, 1.0, 1e-12);
  EXPECT_NEAR(s.pose.yaw, amr::geometry::kPi / 2.0, 1e-12);
  s = evaluateMotion(o, 8.0);  // ping-pong: 6 m out, then 2 m back along the first segment
  EXPECT_NEAR(s.pose.x, 4.0, 1e-12);
  EXPECT_NEAR(s.pose.y, 0.0, 1e-12);
  s = evaluateMotion(o, 10.0);
  EXPECT_NEAR(s.pose.x, 2.0, 1e-12);
  EXPECT_NEAR(std::abs(s.pose.yaw), amr::geometry::kPi, 1e-12);
  EXPECT_NEAR(s.velocity_mps.x(), -1.0, 1e-12);

  // Closed loop: the closing edge (4,2)->(0,0) has length sqrt(20); period 6 + sqrt(20).
  o.motion.ping_pong = false;
  o.motion.loop = true;
  const double period = 6.0 + std::sqrt(20.0);
  EXPECT_TRUE(evaluateMotion(o, period + 1.0).pose.isApprox(evaluateMotion(o, 1.0).pose, 1e-9));
  s = evaluateMotion(o, 6.0 + std::sqrt(20.0) / 2.0);
  EXPECT_NEAR(s.pose.x, 2.0, 1e-9);
  EXPECT_NEAR(s.pose.y, 1.0, 1e-9);
}

TEST(EvaluateMotion, ConstantVelocityStartsLateAndRepeats) {
  ObstacleSpec o;
  o.pose = {10.0, -1.0, 0.3};
  o.motion.kind = MotionKind::kConstantVelocity;
  o.motion.velocity_mps = {0.0, 0.5};
  o.motion.start_time_s = 2.0;
  auto s = evaluateMotion(o, 1.0);
  EXPECT_TRUE(s.pose.isApprox(o.pose, 1e-12));
  EXPECT_DOUBLE_EQ(s.velocity_mps.norm(), 0.0);
  s = evaluateMotion(o, 6.0);
  EXPECT_NEAR(s.pose.y, 1.0, 1e-12);
  EXPECT_NEAR(s.pose.x, 10.0, 1e-12);
  EXPECT_NEAR(s.pose.yaw, 0.3, 1e-12);
  EXPECT_NEAR(s.velocity_mps.y(), 0.5, 1e-12);
  o.motion.repeat_period_s = 3.0;
  s = evaluateMotion(o, 6.0);  // 4 s into the motion = 1 s into the second crossing
  EXPECT_NEAR(s.pose.y, -0.5, 1e-12);
}

TEST(EvaluateMotion, StaticStaysAtThePose) {
  ObstacleSpec o;
  o.pose = {3.0, 4.0, 1.0};
  EXPECT_TRUE(evaluateMotion(o, 100.0).pose.isApprox(o.pose, 0.0));
}

}  // namespace
