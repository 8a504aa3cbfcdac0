// The launch files we ship (config/launch): every node's executable is built into build/bin, every
// parameters file exists, and each node accepts its parameters file and the launch file's
// parameters. Nodes have no dry run, so each is started with one more, unknown, parameter: it
// must then exit 2 naming only that one (files and the launch file's parameters are applied
// first, so any problem in them would be reported instead) before it creates a DDS participant.
#include <amr/launch/launch_description.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "process.hpp"

namespace al = amr::launch;
namespace fs = std::filesystem;

namespace {

constexpr const char* kProbe = "zz_launch_file_check";

void checkLaunchFile(const std::string& relative, const std::set<std::string>& expected) {
  const std::string file = amr::test::sourceDir() + "/" + relative;
  const al::LaunchDescription d = al::parseLaunchFile(file);
  std::set<std::string> executables;
  for (const al::NodeDescription& node : d.nodes) {
    SCOPED_TRACE(relative + ": " + node.fullName());
    executables.insert(node.executable);
    const std::string exe = amr::test::binDir() + "/" + node.executable;
    ASSERT_TRUE(fs::is_regular_file(exe)) << exe << " is not built";
    if (!node.params_file.empty()) {
      ASSERT_TRUE(fs::is_regular_file(node.params_file)) << node.params_file;
    }
    std::vector<std::string> args = al::nodeArguments(node);
    args.push_back("--param");
    args.push_back(std::string(kProbe) + ":=0");
    const auto result = amr::test::runCommand(exe, args, std::chrono::seconds(20));
    EXPECT_EQ(result.code, 2) << result.output;
    const std::string expected_error = node.fullName() + ": command line: unknown parameter '" +
                                       kProbe + "' for node '" + node.fullName() + "'";
    EXPECT_NE(result.output.find(expected_error), std::string::npos) << result.output;
    // Exactly that one line: nothing in the file or the launch file's parameters was refused.
    EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
  }
  EXPECT_EQ(executables, expected);
}

}  // namespace

TEST(ShippedLaunchFiles, SimGraphIsTheWholeSimulatedStack) {
  checkLaunchFile("config/launch/sim.yaml",
                  {"amr_simulator", "amr_robot_state_publisher", "amr_odom_fusion",
                   "amr_scan_fusion", "amr_mapping", "amr_costmap", "amr_obstacle_tracker",
                   "amr_planner", "amr_controller", "amr_navigator"});
}

TEST(ShippedLaunchFiles, RobotGraphHasTheDriversInsteadOfTheSimulator) {
  checkLaunchFile("config/launch/robot.yaml",
                  {"amr_rplidar", "amr_camera", "amr_mecanum_base", "amr_robot_state_publisher",
                   "amr_odom_fusion", "amr_scan_fusion", "amr_mapping", "amr_costmap",
                   "amr_obstacle_tracker", "amr_planner", "amr_controller", "amr_navigator"});
}

TEST(ShippedLaunchFiles, SimOnlyGraph) {
  checkLaunchFile("config/launch/sim_only.yaml", {"amr_simulator", "amr_robot_state_publisher"});
}

TEST(ShippedLaunchFiles, SimAndRobotGraphsRunTheSameNavigationNodes) {
  // The same names and parameters files downstream of the sensors; only time differs.
  const auto sim = al::parseLaunchFile(amr::test::sourceDir() + "/config/launch/sim.yaml");
  const auto robot = al::parseLaunchFile(amr::test::sourceDir() + "/config/launch/robot.yaml");
  const std::set<std::string> drivers = {"simulator",    "rplidar_front", "rplidar_rear",
                                         "camera_front", "camera_rear",   "mecanum_base"};
  std::vector<std::pair<std::string, std::string>> sim_nodes;
  std::vector<std::pair<std::string, std::string>> robot_nodes;
  for (const auto& n : sim.nodes)
    if (drivers.count(n.name) == 0 && n.name != "robot_state_publisher")
      sim_nodes.emplace_back(n.name, n.params_file);
  for (const auto& n : robot.nodes)
    if (drivers.count(n.name) == 0 && n.name != "robot_state_publisher")
      robot_nodes.emplace_back(n.name, n.params_file);
  EXPECT_EQ(sim_nodes, robot_nodes);
  EXPECT_EQ(sim_nodes.size(), 9u);
}

TEST(ShippedLaunchFiles, TheProbeSeesABadLaunchParameter) {
  // The check above would fail for a launch file's bad value: the node names it, not the probe.
  auto d = al::parseLaunchFile(amr::test::sourceDir() + "/config/launch/sim.yaml");
  al::applyParameterOverride(d, "planner:max_rate_hz:=fast");
  for (const auto& node : d.nodes) {
    if (node.name != "planner") continue;
    std::vector<std::string> args = al::nodeArguments(node);
    args.push_back("--param");
    args.push_back(std::string(kProbe) + ":=0");
    const auto result = amr::test::runCommand(amr::test::binDir() + "/" + node.executable, args,
                                              std::chrono::seconds(20));
    EXPECT_EQ(result.code, 2) << result.output;
    EXPECT_NE(result.output.find("max_rate_hz"), std::string::npos) << result.output;
    // Both refused (the registry reports every problem): more than the probe's one line.
    EXPECT_GT(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
    return;
  }
  FAIL() << "no planner in sim.yaml";
}
