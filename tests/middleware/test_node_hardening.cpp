// Node start-up errors found by trying the nodes as a careless user would (issue 10): each is
// one clear message and exit code 2, never an abort, a retry loop or a misleading message.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::runCommand;

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1))
    ++n;
  return n;
}

TEST(NodeHardening, SimulatorRateWithoutValueSaysSo) {
  amr::test::useOwnDomain();
  const auto r = runCommand(bin("amr_simulator"), {"--rate"}, 20s);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--rate needs a value"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("unknown option"), std::string::npos) << r.output;
}

TEST(NodeHardening, InvalidTopicParameterIsAStartUpErrorWithCode2) {
  amr::test::useOwnDomain();
  const auto r = runCommand(bin("amr_scan_monitor"), {"--param", "scan_topic:=bad topic"}, 20s);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("invalid topic name 'bad topic'"), std::string::npos) << r.output;
}

// `unix:` is a map to YAML; for a string parameter the text is what the user meant, so the
// message is the parameter's own check, not "expected string, got a map".
TEST(NodeHardening, StringParameterTakesTheTextAsWritten) {
  amr::test::useOwnDomain();
  const auto r = runCommand(bin("amr_mecanum_base"), {"--param", "can_interface:=unix:"}, 20s);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(r.output.find("got a map"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("can_interface"), std::string::npos) << r.output;
}

TEST(NodeHardening, RplidarBaudThatTermiosCannotSetExitsWithCode2) {
  amr::test::useOwnDomain();
  const auto r = runCommand(bin("amr_rplidar"), {"--param", "baud:=12345"}, 20s);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("baud 12345 is not a supported termios rate"), std::string::npos)
      << r.output;
}

TEST(NodeHardening, RplidarRangeErrorIsReportedOnce) {
  amr::test::useOwnDomain();
  const auto r = runCommand(bin("amr_rplidar"),
                            {"--param", "range_min_m:=5.0", "--param", "range_max_m:=1.0"}, 20s);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(count(r.output, "range_max_m must be > range_min_m"), 1u) << r.output;
}

// A scenario that cannot be right is refused at start-up with its key path, unless
// strict_scenario is false (then it runs and warns).
TEST(NodeHardening, ScenarioThatDoesNotFitItsMapIsAStartUpError) {
  amr::test::useOwnDomain();
  const std::string file = "/tmp/" + amr::test::unique("bad_scenario") + ".yaml";
  {
    std::ofstream out(file);
    out << "name: bad\nmap: " << amr::test::sourceDir() << "/config/maps/cim_lab.yaml\n"
        << "start: {x: -500.0, y: 0.0, yaw: 0.0}\ngoals:\n  - {x: 20.0, y: 0.0, yaw: 0.0}\n"
        << "obstacles:\n  - name: lost\n    shape: {type: box, size_x_m: 0.5, size_y_m: 0.5, "
           "height_m: 0.5}\n"
        << "    pose: {x: 300.0, y: 300.0}\n";
  }
  const auto strict = runCommand(bin("amr_simulator"), {"--param", "scenario_file:=" + file}, 30s);
  EXPECT_EQ(strict.code, 2) << strict.output;
  EXPECT_NE(strict.output.find("start: (-500.00, 0.00) is outside the map"), std::string::npos)
      << strict.output;
  EXPECT_NE(strict.output.find("obstacles[0] 'lost'"), std::string::npos) << strict.output;

  amr::test::ChildProcess lenient(bin("amr_simulator"), {"--param", "scenario_file:=" + file,
                                                         "--param", "strict_scenario:=false"});
  EXPECT_TRUE(lenient.waitForOutput("(strict_scenario is false)", 30s)) << lenient.output();
  EXPECT_FALSE(lenient.wait(500ms).has_value()) << "exited: " << lenient.output();
  ::unlink(file.c_str());
}

}  // namespace
