// amr_run_report as the demo runs it, beside amr_simulator on moving_headon and amr_mapping (/map)
// with a scripted drive (amr topic pub /cmd_vel, 0.3 m/s for 3 s; no navigator): on SIGINT it
// exits 0 and writes
// run.json (the driven length, no navigator outcome, no collision, the clearance from the truth
// it recorded, a CPU figure of the test's children) and run.png (the map, the trajectory).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "amr/robot_model/footprint.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "process.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text after "key": up to the next ',' or newline.
std::string field(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": ([^,\\n]*)"))) return {};
  return m[1];
}

double number(const std::string& json, const std::string& key) {
  const std::string text = field(json, key);
  return text.empty() || text == "null" ? NAN : std::stod(text);
}

}  // namespace

TEST(RunReportNode, ScriptedDriveBesideTheSimulator) {
  amr::test::useOwnDomain();
  const std::string src = amr::test::sourceDir();
  const fs::path out = fs::temp_directory_path() / amr::test::unique("amr_run_report");
  fs::remove_all(out);

  amr::test::ChildProcess sim(
      amr::test::binDir() + "/amr_simulator",
      {"--name", "simulator", "--params-file", src + "/config/params/sim.yaml", "--param",
       "camera.enabled:=false", "--param",
       "scenario_file:=" + src + "/config/scenarios/moving_headon.yaml"});
  ASSERT_TRUE(sim.waitForOutput("sim time starts", 20s)) << sim.output();
  // /map for the picture: amr_mapping serving cim_lab.
  amr::test::ChildProcess mapping(
      amr::test::binDir() + "/amr_mapping",
      {"--name", "mapping", "--params-file", src + "/config/params/mapping.yaml", "--param",
       "mode:=localization", "--param", "map_yaml:=" + src + "/config/maps/cim_lab.yaml", "--param",
       "use_sim_time:=true", "--param", "initial_pose.mode:=pose", "--param",
       "initial_pose.x_m:=1.0"});
  ASSERT_TRUE(mapping.waitForOutput("on /map", 20s)) << mapping.output();
  // The CPU figure of this process's children but the report itself: simulator and mapping.
  amr::test::ChildProcess report(
      amr::test::binDir() + "/amr_run_report",
      {"--param", "output_dir:=" + out.string(), "--param", "use_sim_time:=true", "--param",
       "cpu_parent_pid:=" + std::to_string(::getpid()), "--param",
       "cpu_exclude:=[amr_run_report]"});
  std::this_thread::sleep_for(2s);  // its subscriptions match
  const auto drive = amr::test::runCommand(amr::test::binDir() + "/amr",
                                           {"topic", "pub", "/cmd_vel", "geometry_msgs/msg/Twist",
                                            "{linear: {x: 0.3}}", "-r", "10", "--times", "30"});
  ASSERT_EQ(drive.code, 0) << drive.output;
  std::this_thread::sleep_for(1500ms);  // the base stops by itself (cmd_timeout)
  report.signal(SIGINT);
  const auto code = report.wait(20s);
  sim.signal(SIGINT);
  mapping.signal(SIGINT);
  ASSERT_TRUE(code.has_value()) << report.output();
  EXPECT_EQ(*code, 0) << report.output();
  EXPECT_EQ(sim.wait(20s), 0);
  EXPECT_EQ(mapping.wait(20s), 0);

  const std::string json = readAll(out / "run.json");
  ASSERT_FALSE(json.empty()) << report.output();
  EXPECT_EQ(field(json, "success"), "false");
  EXPECT_EQ(field(json, "outcome"), "\"\"");  // no navigator
  EXPECT_EQ(field(json, "collisions"), "0");
  EXPECT_EQ(field(json, "replans"), "0");
  // 0.3 m/s for 3 s, less the acceleration.
  EXPECT_GT(number(json, "path_length_m"), 0.6) << json;
  EXPECT_LT(number(json, "path_length_m"), 1.0) << json;
  EXPECT_GT(number(json, "cpu_percent_one_core"), 0.0) << json;
  // The clearance at the closest approach: the box ahead (0.5 m, yaw 0) to the footprint's front.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      json, m,
      std::regex(
          R"("robot": \[([-0-9.]+), ([-0-9.]+)\], "obstacle": "animated_box", "obstacle_at": \[([-0-9.]+), ([-0-9.]+)\])")))
      << json;
  const double robot_x = std::stod(m[1]);
  const double box_x = std::stod(m[3]);
  EXPECT_GT(robot_x, 1.5);  // the closest is at the end of the drive
  EXPECT_LT(box_x, 20.0);   // the box drove towards the robot
  double front_m = 0.0;
  for (const auto& p : amr::robot_model::footprintPolygon(
           amr::robot_model::loadUrdfFile(src + "/config/robot/scout_mini.urdf")))
    front_m = std::max(front_m, p.x());
  EXPECT_NEAR(number(json, "min_clearance_m"), box_x - 0.25 - robot_x - front_m, 0.01) << json;

  // The picture: cim_lab (620 x 300 cells from (-1.5, -7)) at 2 px a cell, so 40 px/m from the
  // top-left corner (-1.5, 8); the trajectory is green around (1.4, 0).
  const cv::Mat img = cv::imread((out / "run.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1240);
  EXPECT_EQ(img.rows, 600);
  int green = 0;
  for (int y = 317; y <= 323; ++y)
    for (int x = 114; x <= 118; ++x)
      green += img.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 160, 0) ? 1 : 0;
  EXPECT_GT(green, 0);
  // (8.5, 0.6): the free corridor beside the closest approach's line along y = 0.
  EXPECT_EQ(img.at<cv::Vec3b>(296, 400), cv::Vec3b(255, 255, 255));
  fs::remove_all(out);
}
