// The shipped scenarios (config/scenarios): every file loads, its obstacles stay on free cells of
// its map for the whole run, start and goals leave room for the robot, and each one sets up the
// situation it is named after (thesis 5.4 / 5.5 / fig. 5.12).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "amr/maps/map_io.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/simulation/robot_config.hpp"
#include "amr/simulation/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using amr::simulation::ObstacleSpec;
using amr::simulation::ScenarioSpec;
using amr::simulation::ShapeKind;

const std::vector<std::string> kShipped = {"corridor_static", "narrow_passage",  "moving_headon",
                                           "crossing",        "low_obstacle",    "office_tour",
                                           "office_person",   "corridor_blocked"};

constexpr double kSampleStepM = 0.02;
constexpr double kTimeStepS = 0.05;

fs::path scenarioDir() {
  return fs::path(AMR_SOURCE_DIR) / "config/scenarios";
}

ScenarioSpec load(const std::string& name) {
  return amr::simulation::loadScenario(scenarioDir() / (name + ".yaml"));
}

const amr::simulation::RobotConfig& robot() {
  static const amr::simulation::RobotConfig config = amr::simulation::robotConfigFromModel(
      amr::robot_model::loadUrdfFile(fs::path(AMR_SOURCE_DIR) / "config/robot/scout_mini.urdf"));
  return config;
}

// Points covering a rectangle (centred, full extents) placed at `pose`.
std::vector<Eigen::Vector2d> rectanglePoints(const amr::geometry::Pose2& pose, double length,
                                             double width) {
  std::vector<Eigen::Vector2d> out;
  const int nx = static_cast<int>(std::ceil(length / kSampleStepM));
  const int ny = static_cast<int>(std::ceil(width / kSampleStepM));
  for (int i = 0; i <= nx; ++i) {
    for (int j = 0; j <= ny; ++j) {
      const Eigen::Vector2d local(-0.5 * length + length * i / nx, -0.5 * width + width * j / ny);
      out.push_back(pose.transformPoint(local));
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> footprintPoints(const ObstacleSpec& o,
                                             const amr::geometry::Pose2& pose) {
  if (o.shape.kind == ShapeKind::kBox) {
    return rectanglePoints(pose, o.shape.size_x_m, o.shape.size_y_m);
  }
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : rectanglePoints(pose, 2.0 * o.shape.radius_m, 2.0 * o.shape.radius_m)) {
    if ((p - pose.translation()).norm() <= o.shape.radius_m) out.push_back(p);
  }
  return out;
}

// First point not on a free cell, as text, or "" when every point is free.
std::string firstNonFree(const amr::maps::OccupancyGrid& map,
                         const std::vector<Eigen::Vector2d>& points) {
  for (const auto& p : points) {
    const auto cell = map.worldToCell(p.x(), p.y());
    if (!cell || map.at(cell->x, cell->y) != amr::maps::OccupancyGrid::kFree) {
      return "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")";
    }
  }
  return "";
}

// How long to follow the obstacles: the scenario's time limit (covers every loop period of the
// shipped files: the longest is 70 s).
double horizon(const ScenarioSpec& s) {
  return s.time_limit_s;
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST(ShippedScenarios, EveryFileInTheFolderIsCovered) {
  std::set<std::string> on_disk;
  for (const auto& entry : fs::directory_iterator(scenarioDir())) {
    if (entry.path().extension() == ".yaml") on_disk.insert(entry.path().stem().string());
  }
  EXPECT_EQ(on_disk, std::set<std::string>(kShipped.begin(), kShipped.end()));
}

TEST_P(ShippedScenario, LoadsWithItsMap) {
  const ScenarioSpec s = load(GetParam());
  EXPECT_EQ(s.name, GetParam());
  EXPECT_FALSE(s.description.empty());
  EXPECT_FALSE(s.goals.empty());
  EXPECT_FALSE(s.obstacles.empty());
  const bool office = GetParam().starts_with("office_");
  EXPECT_EQ(s.map_yaml.filename(), office ? "office.yaml" : "cim_lab.yaml");
  const amr::maps::OccupancyGrid map = amr::maps::loadMap(s.map_yaml);
  EXPECT_TRUE(map.validate().empty());
}

TEST_P(ShippedScenario, StartAndGoalsLeaveRoomForTheRobot) {
  const ScenarioSpec s = load(GetParam());
  const amr::maps::OccupancyGrid map = amr::maps::loadMap(s.map_yaml);
  const double length = robot().footprint_length_m;
  const double width = robot().footprint_width_m;
  ASSERT_GT(length, 0.5);
  ASSERT_GT(width, 0.5);
  std::vector<amr::geometry::Pose2> poses = {s.start};
  poses.insert(poses.end(), s.goals.begin(), s.goals.end());
  for (const auto& pose : poses) {
    EXPECT_EQ(firstNonFree(map, rectanglePoints(pose, length, width)), "")
        << "robot at (" << pose.x << ", " << pose.y << ")";
  }
  // No obstacle is on the robot at the start (a collision before the first command).
  for (const auto& o : s.obstacles) {
    const auto at_start = amr::simulation::evaluateMotion(o, 0.0);
    const double distance = (at_start.pose.translation() - s.start.translation()).norm();
    EXPECT_GT(distance, o.shape.boundingRadius() + 0.5 * std::hypot(length, width)) << o.name;
  }
}

TEST_P(ShippedScenario, ObstaclesStayOnFreeCellsForTheWholeRun) {
  const ScenarioSpec s = load(GetParam());
  const amr::maps::OccupancyGrid map = amr::maps::loadMap(s.map_yaml);
  for (const auto& o : s.obstacles) {
    for (double t = 0.0; t <= horizon(s); t += kTimeStepS) {
      const auto state = amr::simulation::evaluateMotion(o, t);
      const std::string bad = firstNonFree(map, footprintPoints(o, state.pose));
      ASSERT_EQ(bad, "") << o.name << " at t = " << t << " s";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(All, ShippedScenario, ::testing::ValuesIn(kShipped),
                         [](const auto& param_info) { return param_info.param; });

bool insideCorridor(const ObstacleSpec& o, const amr::geometry::Pose2& pose) {
  for (const auto& p : footprintPoints(o, pose)) {
    if (p.x() < 0.0 || p.x() > 28.0 || p.y() < -1.0 || p.y() > 1.0) return false;
  }
  return true;
}

TEST(CorridorStatic, TwoBoxesACylinderAndASphereInTheCorridor) {
  const ScenarioSpec s = load("corridor_static");
  std::multiset<ShapeKind> kinds;
  for (const auto& o : s.obstacles) {
    kinds.insert(o.shape.kind);
    EXPECT_EQ(o.motion.kind, amr::simulation::MotionKind::kStatic) << o.name;
    EXPECT_TRUE(insideCorridor(o, o.pose)) << o.name;
  }
  EXPECT_EQ(kinds.count(ShapeKind::kBox), 2U);
  EXPECT_EQ(kinds.count(ShapeKind::kCylinder), 1U);
  EXPECT_EQ(kinds.count(ShapeKind::kSphere), 1U);
}

TEST(CorridorBlocked, AWallAcrossTheCorridorWestOfEveryDoor) {
  const ScenarioSpec s = load("corridor_blocked");
  ASSERT_EQ(s.obstacles.size(), 1U);
  const auto& wall = s.obstacles[0];
  ASSERT_EQ(wall.shape.kind, ShapeKind::kBox);
  EXPECT_EQ(wall.motion.kind, amr::simulation::MotionKind::kStatic);
  EXPECT_TRUE(insideCorridor(wall, wall.pose));
  // Far less than the robot's width is left at either corridor wall (y -1 .. 1).
  EXPECT_LT(1.0 - (wall.pose.y + 0.5 * wall.shape.size_y_m), 0.05);
  EXPECT_LT((wall.pose.y - 0.5 * wall.shape.size_y_m) + 1.0, 0.05);
  // Between the start and the first door (S1's at x 3 .. 4.5): no room leads around it.
  EXPECT_GT(wall.pose.x - 0.5 * wall.shape.size_x_m, s.start.x);
  EXPECT_LT(wall.pose.x + 0.5 * wall.shape.size_x_m, 3.0);
  EXPECT_GT(s.goals.back().x, wall.pose.x);
}

TEST(NarrowPassage, GapIsAboutTwentyCentimetresWiderThanTheRobot) {
  const ScenarioSpec s = load("narrow_passage");
  ASSERT_EQ(s.obstacles.size(), 2U);
  const auto& a = s.obstacles[0];
  const auto& b = s.obstacles[1];
  ASSERT_EQ(a.shape.kind, ShapeKind::kBox);
  ASSERT_EQ(b.shape.kind, ShapeKind::kBox);
  EXPECT_DOUBLE_EQ(a.pose.x, b.pose.x);  // facing each other across the corridor
  const auto& upper = a.pose.y > b.pose.y ? a : b;
  const auto& lower = a.pose.y > b.pose.y ? b : a;
  const double gap =
      (upper.pose.y - 0.5 * upper.shape.size_y_m) - (lower.pose.y + 0.5 * lower.shape.size_y_m);
  EXPECT_NEAR(gap - robot().footprint_width_m, 0.2, 0.05);
  // The gap lies on the straight line from start to goal.
  EXPECT_LT(lower.pose.y + 0.5 * lower.shape.size_y_m, s.start.y);
  EXPECT_GT(upper.pose.y - 0.5 * upper.shape.size_y_m, s.start.y);
  EXPECT_GT(s.goals.back().x, upper.pose.x);
}

TEST(MovingHeadOn, BoxComesStraightAtTheRobotAndLoops) {
  const ScenarioSpec s = load("moving_headon");
  ASSERT_EQ(s.obstacles.size(), 1U);
  const auto& o = s.obstacles[0];
  ASSERT_EQ(o.motion.kind, amr::simulation::MotionKind::kKeyframes);
  EXPECT_TRUE(o.motion.loop);
  const double period = o.motion.keyframes.back().t_s;
  const auto first = amr::simulation::evaluateMotion(o, 1.0);
  // Towards the robot (which starts west of it, at lower x), along the centre line.
  EXPECT_GT(first.pose.x, s.start.x);
  EXPECT_LT(first.velocity_mps.x(), 0.0);
  EXPECT_GE(first.velocity_mps.norm(), 0.3);
  EXPECT_LE(first.velocity_mps.norm(), 0.5);
  EXPECT_NEAR(first.velocity_mps.y(), 0.0, 1e-9);
  EXPECT_NEAR(first.pose.y, s.start.y, 1e-9);
  // Seamless loop: the same place one period later, and back and forth in between.
  EXPECT_TRUE(amr::simulation::evaluateMotion(o, 1.0 + period).pose.isApprox(first.pose, 1e-6));
  EXPECT_GT(amr::simulation::evaluateMotion(o, 0.75 * period).velocity_mps.x(), 0.0);
  for (double t = 0.0; t <= period; t += 1.0)
    EXPECT_TRUE(insideCorridor(o, amr::simulation::evaluateMotion(o, t).pose)) << t;
}

TEST(Crossing, PersonSizedCylinderCrossesTheCorridorAtWalkingSpeed) {
  const ScenarioSpec s = load("crossing");
  ASSERT_EQ(s.obstacles.size(), 1U);
  const auto& o = s.obstacles[0];
  EXPECT_EQ(o.shape.kind, ShapeKind::kCylinder);
  EXPECT_NEAR(o.shape.radius_m, 0.25, 0.05);
  EXPECT_GT(o.shape.zMax(), 1.5);  // as tall as a person: every sensor sees it
  ASSERT_EQ(o.motion.kind, amr::simulation::MotionKind::kConstantVelocity);
  EXPECT_NEAR(o.motion.velocity_mps.norm(), 1.0, 1e-9);
  EXPECT_NEAR(o.motion.velocity_mps.x(), 0.0, 1e-9);  // across the corridor (+-y)
  ASSERT_GT(o.motion.repeat_period_s, 0.0);
  // Within one period it spans the corridor: its disc covers y = -0.7 .. 0.7 at some time.
  double min_y = 1e9;
  double max_y = -1e9;
  for (double t = 0.0; t < o.motion.repeat_period_s; t += kTimeStepS) {
    const auto p = amr::simulation::evaluateMotion(o, t).pose;
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  EXPECT_LT(min_y, -1.0);  // comes from outside the corridor (a door)
  EXPECT_GT(max_y + o.shape.radius_m, 0.9);
  // It crosses between the start and the goal.
  EXPECT_GT(o.pose.x, s.start.x + 2.0);
  EXPECT_LT(o.pose.x, s.goals.back().x - 2.0);
}

TEST(LowObstacle, BelowTheLidarPlaneAndOnTheRobotsPath) {
  const ScenarioSpec s = load("low_obstacle");
  ASSERT_EQ(s.obstacles.size(), 1U);
  const auto& o = s.obstacles[0];
  double lowest_lidar_m = 1e9;
  for (const auto& lidar : robot().lidars) {
    lowest_lidar_m = std::min(lowest_lidar_m,
                              robot().base_link_height_m + lidar.base_to_sensor.translation().z());
  }
  ASSERT_NEAR(lowest_lidar_m, 0.20, 1e-6);           // config/robot/scout_mini.urdf
  EXPECT_LT(o.shape.zMax(), lowest_lidar_m - 0.05);  // clear of the lidar beams
  EXPECT_GT(o.shape.zMax(), 0.05);                   // yet not something to drive over
  // In the way: the robot driving straight from the start to the goal would hit it.
  EXPECT_NEAR(o.pose.y, s.start.y, 1e-9);
  EXPECT_NEAR(s.goals.back().y, s.start.y, 1e-9);
  EXPECT_GT(o.pose.x, s.start.x);
  EXPECT_LT(o.pose.x, s.goals.back().x);
  // The front camera (58 deg vertical field of view) sees its top edge from 1 m away.
  const double camera_z =
      robot().base_link_height_m + robot().cameras.front().base_to_optical.translation().z();
  EXPECT_LT(camera_z - o.shape.zMax(), 1.0 * std::tan(0.5 * 58.0 * M_PI / 180.0));
}

// Room interiors of config/maps/office (tests/maps/office_layout.hpp, README): x0, x1, y0, y1.
struct OfficeRoom {
  const char* name;
  double x0, x1, y0, y1;
};
constexpr OfficeRoom kOfficeRooms[] = {
    {"S1", 0.0, 6.0, 0.0, 7.85},     {"S2", 6.15, 12.85, 4.0, 7.85},
    {"S3", 6.15, 12.85, 0.0, 3.85},  {"S4", 15.15, 21.0, 0.0, 7.85},
    {"S5", 21.15, 28.0, 0.0, 7.85},  {"N1", 0.0, 8.0, 10.15, 18.0},
    {"N2", 8.15, 18.0, 10.15, 18.0}, {"N3", 18.15, 28.0, 10.15, 18.0},
};

std::string officeRoomOf(const amr::geometry::Pose2& p) {
  for (const auto& r : kOfficeRooms) {
    if (p.x > r.x0 && p.x < r.x1 && p.y > r.y0 && p.y < r.y1) return r.name;
  }
  return "";
}

TEST(OfficeTour, VisitsFourRoomsAndBothCorridors) {
  const ScenarioSpec s = load("office_tour");
  EXPECT_EQ(officeRoomOf(s.start), "");  // starts in the main corridor
  EXPECT_NEAR(s.start.y, 9.0, 1e-9);
  std::set<std::string> rooms;
  for (const auto& g : s.goals) {
    const std::string room = officeRoomOf(g);
    EXPECT_NE(room, "") << "goal at (" << g.x << ", " << g.y << ") is not in a room";
    rooms.insert(room);
  }
  EXPECT_EQ(rooms.size(), s.goals.size());  // a different room each time
  EXPECT_GE(rooms.size(), 4U);
  // North and south of the main corridor, and on both sides of the south corridor (x 13 .. 15).
  bool north = false, south_west = false, south_east = false;
  for (const auto& g : s.goals) {
    north |= g.y > 10.0;
    south_west |= g.y < 8.0 && g.x < 13.0;
    south_east |= g.y < 8.0 && g.x > 15.0;
  }
  EXPECT_TRUE(north && south_west && south_east);
  ASSERT_EQ(s.obstacles.size(), 1U);
  EXPECT_EQ(s.obstacles[0].motion.kind, amr::simulation::MotionKind::kStatic);
}

TEST(OfficePerson, PersonWalksTheMainCorridorHeadOnAndLeavesRoomToPass) {
  const ScenarioSpec s = load("office_person");
  ASSERT_EQ(s.obstacles.size(), 1U);
  const auto& o = s.obstacles[0];
  EXPECT_EQ(o.shape.kind, ShapeKind::kCylinder);
  EXPECT_GT(o.shape.zMax(), 1.5);
  ASSERT_EQ(o.motion.kind, amr::simulation::MotionKind::kKeyframes);
  EXPECT_TRUE(o.motion.loop);
  const auto first = amr::simulation::evaluateMotion(o, 1.0);
  EXPECT_LT(first.velocity_mps.x(), 0.0);  // towards the robot, which starts at the west end
  EXPECT_NEAR(first.velocity_mps.norm(), 1.0, 1e-6);
  EXPECT_LT(s.start.x, first.pose.x);
  EXPECT_GT(s.goals.back().x - s.start.x, 20.0);
  const double period = o.motion.keyframes.back().t_s;
  for (double t = 0.0; t <= period; t += kTimeStepS) {
    const auto p = amr::simulation::evaluateMotion(o, t).pose;
    // In the main corridor (y 8 .. 10), in the robot's lane (centre line y = 9) ...
    ASSERT_GT(p.y - o.shape.radius_m, 8.0) << t;
    ASSERT_LT(p.y + o.shape.radius_m, 10.0) << t;
    EXPECT_LT(p.y - o.shape.radius_m, s.start.y + 0.5 * robot().footprint_width_m) << t;
    // ... with room for the robot plus 0.3 m between the person and the south wall.
    EXPECT_GT(p.y - o.shape.radius_m - 8.0, robot().footprint_width_m + 0.3) << t;
  }
}

}  // namespace
