#include <amr/launch/launch_description.hpp>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "amr/files/limits.hpp"

namespace al = amr::launch;

namespace {

const std::string kDataDir = std::string(AMR_SOURCE_DIR) + "/tests/data/launch";

// Parses `yaml` expecting failure; returns the message.
std::string parseError(const std::string& yaml) {
  try {
    al::parseLaunchString(yaml, "inline.yaml", "/base");
  } catch (const al::LaunchError& e) {
    EXPECT_FALSE(e.errors().empty());
    return e.what();
  }
  ADD_FAILURE() << "no LaunchError for:\n" << yaml;
  return {};
}

}  // namespace

TEST(LaunchDescription, ParsesEveryKey) {
  const auto d = al::parseLaunchFile(kDataDir + "/demo.yaml");
  ASSERT_EQ(d.nodes.size(), 3u);
  ASSERT_TRUE(d.grace_period_s.has_value());
  EXPECT_DOUBLE_EQ(*d.grace_period_s, 2.5);

  const auto& sim = d.nodes[0];
  EXPECT_EQ(sim.executable, "amr_simulator");
  EXPECT_EQ(sim.name, "simulator");
  EXPECT_EQ(sim.ns, "/robot1");
  EXPECT_EQ(sim.fullName(), "/robot1/simulator");
  EXPECT_EQ(sim.params_file, kDataDir + "/params/sim.yaml");
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(sim.parameters, (std::vector<P>{{"use_sim_time", "true"},
                                            {"rate", "2.0"},
                                            {"frames", "[map, odom]"},
                                            {"quoted", "'true'"},
                                            {"limits.max_speed_mps", "1.5"}}));
  EXPECT_EQ(sim.args, (std::vector<std::string>{"--extra", "x y"}));
  EXPECT_EQ(sim.env, (std::vector<P>{{"AMR_LOG_LEVEL", "debug"}}));
  EXPECT_TRUE(sim.respawn);
  EXPECT_DOUBLE_EQ(sim.respawn_delay_s, 0.5);
  EXPECT_FALSE(sim.required);
  EXPECT_EQ(sim.line, 3);

  const auto& mapper = d.nodes[1];
  EXPECT_EQ(mapper.executable, "/opt/amr/bin/amr_mapper");
  EXPECT_EQ(mapper.name, "amr_mapper");  // defaults to the executable's file name
  EXPECT_EQ(mapper.ns, "");
  EXPECT_TRUE(mapper.required);
  EXPECT_FALSE(mapper.respawn);
  EXPECT_DOUBLE_EQ(mapper.respawn_delay_s, 1.0);

  EXPECT_EQ(d.nodes[2].executable, kDataDir + "/tools/amr_tool");
  EXPECT_EQ(d.nodes[2].ns, "/robot1/sub");
}

TEST(LaunchDescription, NodeArgumentsOrder) {
  const auto d = al::parseLaunchFile(kDataDir + "/demo.yaml");
  EXPECT_EQ(al::nodeArguments(d.nodes[0]),
            (std::vector<std::string>{"--name", "simulator", "--namespace", "/robot1",
                                      "--params-file", kDataDir + "/params/sim.yaml", "--param",
                                      "use_sim_time:=true", "--param", "rate:=2.0", "--param",
                                      "frames:=[map, odom]", "--param", "quoted:='true'", "--param",
                                      "limits.max_speed_mps:=1.5", "--extra", "x y"}));
  EXPECT_EQ(al::nodeArguments(d.nodes[1]), (std::vector<std::string>{"--name", "amr_mapper"}));
}

TEST(LaunchDescription, MissingFile) {
  try {
    al::parseLaunchFile(kDataDir + "/does_not_exist.yaml");
    FAIL();
  } catch (const al::LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml: launch file does not exist"),
              std::string::npos)
        << e.what();
  }
}

std::string fileError(const std::filesystem::path& file) {
  try {
    al::parseLaunchFile(file);
  } catch (const al::LaunchError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no LaunchError for " << file;
  return {};
}

// A device, a FIFO or a directory is refused without reading (or blocking on) it.
TEST(LaunchDescription, NotARegularFile) {
  EXPECT_EQ(fileError("/dev/zero"),
            "/dev/zero: launch file is a character device, not a regular file");
  EXPECT_EQ(fileError(kDataDir), kDataDir + ": launch file is a directory, not a regular file");
  const std::string fifo = std::filesystem::temp_directory_path() /
                           ("amr_launch_fifo_" + std::to_string(::getpid()) + ".yaml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string msg = fileError(fifo);
  std::filesystem::remove(fifo);
  EXPECT_EQ(msg, fifo + ": launch file is a FIFO, not a regular file");
}

TEST(LaunchDescription, FileOverTheSizeLimit) {
  const std::string big = std::filesystem::temp_directory_path() /
                          ("amr_launch_big_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(big, std::ios::binary);
    out << "#" << std::string(amr::files::kMaxLaunchFileBytes, ' ');
  }
  const std::string msg = fileError(big);
  // An include is read with the same limit.
  const auto included = parseError("include: [" + big + "]\n");
  std::filesystem::remove(big);
  EXPECT_EQ(msg, big + ": launch file is 1048577 bytes, more than the limit of 1 MiB");
  EXPECT_NE(included.find(big + ": launch file is 1048577 bytes"), std::string::npos) << included;
}

TEST(LaunchDescription, SyntaxErrorNamesLine) {
  const auto msg = parseError("nodes:\n  - executable: a\n    name: [unterminated\n");
  EXPECT_NE(msg.find("inline.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

TEST(LaunchDescription, UnknownKeys) {
  const auto msg = parseError("nodes:\n  - executable: a\n    respwan: true\nfoo: 1\n");
  EXPECT_NE(msg.find("inline.yaml:3:5: nodes[0]: unknown key 'respwan'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("inline.yaml:4:1: unknown key 'foo'"), std::string::npos) << msg;
}

TEST(LaunchDescription, MissingExecutable) {
  const auto msg = parseError("nodes:\n  - name: a\n  - executable: b\n");
  EXPECT_NE(msg.find("inline.yaml:2:5: nodes[0]: missing required key 'executable'"),
            std::string::npos)
      << msg;
  EXPECT_NE(parseError("grace_period_s: 1\n").find("missing required key 'nodes'"),
            std::string::npos);
  EXPECT_NE(parseError("nodes: []\n").find("'nodes' is empty"), std::string::npos);
  EXPECT_NE(parseError("nodes: {a: 1}\n").find("must be a list"), std::string::npos);
}

TEST(LaunchDescription, DuplicateNamesInSameNamespace) {
  const auto msg = parseError(
      "nodes:\n"
      "  - {executable: a, name: n, namespace: /r1}\n"
      "  - {executable: a, name: n, namespace: /r2}\n"
      "  - {executable: b, name: n, namespace: r1}\n");
  EXPECT_NE(msg.find("inline.yaml:4:5: nodes[2]: duplicate node name '/r1/n'"), std::string::npos)
      << msg;
  EXPECT_EQ(msg.find("'/r2/n'"), std::string::npos) << msg;
  EXPECT_NE(parseError("nodes:\n  - {executable: a, name: x, name: y}\n").find("duplicate key"),
            std::string::npos);
}

TEST(LaunchDescription, WrongTypes) {
  const auto msg = parseError(
      "nodes:\n"
      "  - executable: a\n"
      "    respawn: maybe\n"
      "    respawn_delay_s: soon\n"
      "    args: --x\n"
      "    env: [A]\n"
      "    parameters: [1, 2]\n"
      "    required: 2\n"
      "    name: bad-name\n"
      "    namespace: /a b\n"
      "  - executable: {x: 1}\n"
      "grace_period_s: -1\n");
  for (const char* expected :
       {"inline.yaml:3:14: key 'respawn' must be a boolean",
        "inline.yaml:4:22: key 'respawn_delay_s' must be a finite number",
        "inline.yaml:5:11: key 'args' must be a list", "inline.yaml:6:10: key 'env' must be a map",
        "inline.yaml:7:17: key 'parameters' must be a map",
        "inline.yaml:8:15: key 'required' must be a boolean", "inline.yaml:9:11: key 'name'",
        "inline.yaml:10:16: key 'namespace'",
        "inline.yaml:11:17: key 'executable' must be a non-empty string",
        "inline.yaml:12:17: 'grace_period_s' must be >= 0"}) {
    EXPECT_NE(msg.find(expected), std::string::npos) << "missing: " << expected << "\n" << msg;
  }
}

TEST(LaunchDescription, ParameterValueErrors) {
  const auto msg = parseError(
      "nodes:\n"
      "  - executable: a\n"
      "    parameters: {empty: , nested: [[1], 2]}\n");
  EXPECT_NE(msg.find("parameter 'empty' has no value"), std::string::npos) << msg;
  EXPECT_NE(msg.find("parameter 'nested': list elements must be scalars"), std::string::npos)
      << msg;
}

TEST(LaunchDescription, RespawnAndRequiredExcludeEachOther) {
  const auto msg = parseError("nodes:\n  - {executable: a, respawn: true, required: true}\n");
  EXPECT_NE(msg.find("'respawn' and 'required' exclude each other"), std::string::npos) << msg;
  EXPECT_NE(parseError("nodes:\n  - {executable: a, respawn_delay_s: 0}\n").find("must be > 0"),
            std::string::npos);
}

TEST(LaunchDescription, RelativePathsUseBaseDir) {
  const auto d = al::parseLaunchString(
      "nodes:\n  - {executable: ./bin/x, params_file: ../p.yaml}\n", "s", "/base/launch");
  EXPECT_EQ(d.nodes[0].executable, "/base/launch/bin/x");
  EXPECT_EQ(d.nodes[0].params_file, "/base/p.yaml");
  EXPECT_EQ(d.nodes[0].name, "x");
}

TEST(LaunchDescription, IncludeAppendsNodesWithTheirOwnBaseDir) {
  const auto d = al::parseLaunchFile(kDataDir + "/with_include.yaml");
  ASSERT_EQ(d.nodes.size(), 2u);
  EXPECT_EQ(d.nodes[0].fullName(), "/robot1/amr_base");
  EXPECT_EQ(d.nodes[0].params_file, kDataDir + "/included/base.yaml");
  EXPECT_EQ(d.nodes[1].fullName(), "/top");
  EXPECT_FALSE(d.grace_period_s.has_value());  // only the including file's counts
}

TEST(LaunchDescription, IncludeErrors) {
  try {
    al::parseLaunchFile(kDataDir + "/included/cycle_a.yaml");
    FAIL();
  } catch (const al::LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("cycle_b.yaml:1:11: include 'cycle_a.yaml' is circular"),
              std::string::npos)
        << e.what();
  }
  const auto dup = parseError("include: " + kDataDir +
                              "/included/robot.yaml\n"
                              "nodes:\n  - {executable: amr_base, namespace: /robot1}\n");
  EXPECT_NE(dup.find("inline.yaml:3:5: nodes[0]: duplicate node name '/robot1/amr_base'"),
            std::string::npos)
      << dup;
  const auto missing = parseError("include: [nope.yaml]\n");
  EXPECT_NE(missing.find("inline.yaml:1:11: in include 'nope.yaml':"), std::string::npos)
      << missing;
  EXPECT_NE(missing.find("/base/nope.yaml: launch file does not exist"), std::string::npos)
      << missing;
}

TEST(LaunchDescription, ParameterOverrideReplacesOrAdds) {
  auto d = al::parseLaunchString(
      "nodes:\n"
      "  - {executable: amr_simulator, name: simulator, parameters: {rate: 1.0, seed: 3}}\n"
      "  - {executable: amr_planner, name: planner, namespace: /robot1}\n",
      "inline.yaml", "/base");
  al::applyParameterOverride(d, "simulator:seed:=7");
  al::applyParameterOverride(d, "simulator:scenario_file:=config/scenarios/crossing.yaml");
  al::applyParameterOverride(d, "/robot1/planner:algorithm:=astar");
  al::applyParameterOverride(d, "planner:limits.max_rate_hz:=x:=y");  // the first := splits
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(
      d.nodes[0].parameters,
      (std::vector<P>{
          {"rate", "1.0"}, {"seed", "7"}, {"scenario_file", "config/scenarios/crossing.yaml"}}));
  EXPECT_EQ(d.nodes[1].parameters,
            (std::vector<P>{{"algorithm", "astar"}, {"limits.max_rate_hz", "x:=y"}}));
  const auto args = al::nodeArguments(d.nodes[0]);
  EXPECT_EQ(args.back(), "scenario_file:=config/scenarios/crossing.yaml");
}

TEST(LaunchDescription, ParameterOverrideErrors) {
  auto d = al::parseLaunchString("nodes:\n  - {executable: amr_simulator, name: simulator}\n",
                                 "inline.yaml", "/base");
  for (const char* bad : {"simulator", "simulator:=1", ":seed:=1", "simulator::=1", "seed=1"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(al::applyParameterOverride(d, bad), al::LaunchError);
  }
  try {
    al::applyParameterOverride(d, "planner:seed:=1");
    ADD_FAILURE() << "no LaunchError";
  } catch (const al::LaunchError& e) {
    EXPECT_STREQ(e.what(), "inline.yaml: --param 'planner:seed:=1': no node 'planner'");
  }
  EXPECT_TRUE(d.nodes[0].parameters.empty());
}
