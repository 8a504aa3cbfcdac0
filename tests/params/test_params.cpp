#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "amr/files/limits.hpp"
#include "amr/params/registry.hpp"

namespace {

using amr::params::ParamError;
using amr::params::Registry;
using amr::params::Type;

enum class Mode { Trinary, Binary, Raw };

struct PlannerParams {
  struct Limits {
    double max_vx_mps = 0.8;
    double max_wz_radps = 1.5;
    bool operator==(const Limits&) const = default;
  };

  double max_speed_mps = 1.0;
  int rate_hz = 50;
  bool enabled = true;
  std::string frame_id = "base_link";
  std::vector<double> gains = {1.0, 2.0};
  std::vector<std::int64_t> ids = {1, 2, 3};
  std::vector<std::string> sensors = {"lidar"};
  std::int64_t budget_ns = 1'000'000;
  std::string log_level = "info";
  Mode mode = Mode::Trinary;
  Limits limits;

  bool operator==(const PlannerParams&) const = default;

  std::vector<std::string> validate() const {
    std::vector<std::string> errors;
    if (limits.max_vx_mps > max_speed_mps) {
      errors.push_back("limits.max_vx_mps must not exceed max_speed_mps");
    }
    if (gains.empty()) errors.push_back("gains must not be empty");
    return errors;
  }
};

void declareParams(Registry& r, PlannerParams& p) {
  r.declare("max_speed_mps", p.max_speed_mps,
            {.description = "speed limit", .unit = "m/s", .min = 0.0, .max = 3.0});
  r.declare("rate_hz", p.rate_hz,
            {.description = "planning rate", .unit = "Hz", .min = 1, .max = 1000});
  r.declare("enabled", p.enabled, {.description = "plan at all"});
  r.declare("frame_id", p.frame_id, {.description = "planning frame"});
  r.declare("gains", p.gains, {.description = "PID gains", .min = 0.0, .max = 10.0});
  r.declare("ids", p.ids, {.description = "robot ids", .min = 0});
  r.declare("sensors", p.sensors, {.description = "sensor names"});
  r.declare("budget_ns", p.budget_ns, {.description = "time budget", .unit = "ns", .min = 1});
  r.declare("log_level", p.log_level,
            {.description = "verbosity", .allowed = {"debug", "info", "warn"}});
  r.declareEnum("mode", p.mode,
                {{"trinary", Mode::Trinary}, {"binary", Mode::Binary}, {"raw", Mode::Raw}},
                {.description = "map mode"});
  auto limits = r.group("limits");
  limits.declare("max_vx_mps", p.limits.max_vx_mps,
                 {.description = "forward limit", .unit = "m/s", .min = 0.0, .max = 3.0});
  limits.declare("max_wz_radps", p.limits.max_wz_radps,
                 {.description = "turn limit", .unit = "rad/s", .min = 0.0, .max = 6.0});
  r.validateWith([&p] { return p.validate(); });
}

std::string dataFile(const std::string& name) {
  return std::string(AMR_SOURCE_DIR) + "/tests/data/params/" + name;
}

class ParamsTest : public ::testing::Test {
 protected:
  void SetUp() override { declareParams(registry, params); }

  // Loads a file that must fail; checks no field changed and returns the message.
  std::string loadError(const std::string& path, const std::string& node = "planner") {
    const PlannerParams before = params;
    try {
      (void)registry.loadFile(path, node);
    } catch (const ParamError& e) {
      EXPECT_EQ(params, before) << "fields changed by a failed load";
      return e.what();
    }
    ADD_FAILURE() << "no ParamError loading " << path;
    return {};
  }

  std::string overrideError(const std::vector<std::string>& args) {
    const PlannerParams before = params;
    try {
      registry.setOverrides(args, "planner");
    } catch (const ParamError& e) {
      EXPECT_EQ(params, before) << "fields changed by a failed override";
      return e.what();
    }
    ADD_FAILURE() << "no ParamError for overrides";
    return {};
  }

  PlannerParams params;
  Registry registry;
};

TEST_F(ParamsTest, DefaultsKeptWithoutFile) {
  EXPECT_EQ(params, PlannerParams{});
  EXPECT_EQ(registry.entries().size(), 12u);
  const auto* speed = registry.find("max_speed_mps");
  ASSERT_NE(speed, nullptr);
  EXPECT_EQ(speed->type, Type::Double);
  EXPECT_EQ(std::get<double>(speed->default_value), 1.0);
  EXPECT_EQ(speed->options.unit, "m/s");
  ASSERT_NE(registry.find("limits.max_vx_mps"), nullptr);
  EXPECT_EQ(registry.find("limits"), nullptr);
  const auto* mode = registry.find("mode");
  ASSERT_NE(mode, nullptr);
  EXPECT_EQ(mode->type, Type::Enum);
  EXPECT_EQ(std::get<std::string>(mode->value()), "trinary");
  EXPECT_NO_THROW(registry.checkValid("planner"));
}

TEST_F(ParamsTest, FileWithoutThisNodeKeepsDefaults) {
  const auto report = registry.loadFile(dataFile("other_nodes_only.yaml"), "planner");
  EXPECT_EQ(params, PlannerParams{});
  EXPECT_TRUE(report.applied_sections.empty());
  EXPECT_EQ(report.sections, std::vector<std::string>{"/controller"});
  EXPECT_EQ(report.values_set, 0u);
}

TEST_F(ParamsTest, LoadsValuesFromNodeSection) {
  const auto report = registry.loadFile(dataFile("planner.yaml"), "planner");
  EXPECT_DOUBLE_EQ(params.max_speed_mps, 1.25);
  EXPECT_EQ(params.rate_hz, 20);
  EXPECT_FALSE(params.enabled);
  EXPECT_EQ(params.frame_id, "odom");
  EXPECT_EQ(params.gains, (std::vector<double>{0.5, 1.5, 2.5}));
  EXPECT_EQ(params.ids, (std::vector<std::int64_t>{4, 5}));
  EXPECT_EQ(params.sensors, (std::vector<std::string>{"lidar", "camera"}));
  EXPECT_EQ(params.mode, Mode::Binary);
  EXPECT_DOUBLE_EQ(params.limits.max_vx_mps, 0.9);
  EXPECT_DOUBLE_EQ(params.limits.max_wz_radps, 1.5);  // not in the file
  EXPECT_EQ(report.applied_sections, std::vector<std::string>{"/planner"});
  EXPECT_EQ(report.values_set, 9u);
  // The default stays the declared one, the value is the loaded one.
  const auto* speed = registry.find("max_speed_mps");
  EXPECT_EQ(std::get<double>(speed->default_value), 1.0);
  EXPECT_EQ(std::get<double>(speed->value()), 1.25);
}

TEST_F(ParamsTest, WildcardFirstThenExactNode) {
  const auto report = registry.loadFile(dataFile("wildcard.yaml"), "planner");
  // "planner" comes before "/**" in the file but an exact match still wins.
  EXPECT_DOUBLE_EQ(params.max_speed_mps, 0.7);
  EXPECT_EQ(params.frame_id, "map");
  EXPECT_EQ(params.rate_hz, 50);
  EXPECT_EQ(report.applied_sections, (std::vector<std::string>{"/**", "/planner"}));
  EXPECT_EQ(report.ignored_wildcard_keys, std::vector<std::string>{"use_sim_time"});
}

TEST_F(ParamsTest, NamespacedNodeKeys) {
  registry.loadFile(dataFile("wildcard.yaml"), "/robot1/planner");
  EXPECT_DOUBLE_EQ(params.max_speed_mps, 0.9);  // not the root-namespace "planner" section
  EXPECT_EQ(params.frame_id, "map");

  PlannerParams p2;
  Registry r2;
  declareParams(r2, p2);
  const auto report = r2.loadFile(dataFile("wildcard.yaml"), "/robot2/planner");
  EXPECT_DOUBLE_EQ(p2.max_speed_mps, 1.1);  // nested namespace maps
  EXPECT_EQ(report.applied_sections, (std::vector<std::string>{"/**", "/robot2/planner"}));

  PlannerParams p3;
  Registry r3;
  declareParams(r3, p3);
  r3.loadFile(dataFile("wildcard.yaml"), "/robot3/planner");
  EXPECT_DOUBLE_EQ(p3.max_speed_mps, 0.3);  // only the wildcards apply
  EXPECT_EQ(p3.rate_hz, 7);
}

TEST_F(ParamsTest, NestedGroupsAndDottedKeys) {
  registry.loadFile(dataFile("nested.yaml"), "/planner");
  EXPECT_DOUBLE_EQ(params.limits.max_vx_mps, 0.4);
  EXPECT_DOUBLE_EQ(params.limits.max_wz_radps, 2.5);

  PlannerParams p2;
  Registry r2;
  declareParams(r2, p2);
  auto inner = r2.group("outer").group("inner");
  double deep = 1.0;
  inner.declare("deep_m", deep, {.unit = "m"});
  r2.loadString("planner:\n  ros__parameters:\n    outer:\n      inner:\n        deep_m: 4.5\n",
                "inline", "planner");
  EXPECT_DOUBLE_EQ(deep, 4.5);
  EXPECT_NE(r2.find("outer.inner.deep_m"), nullptr);
}

TEST_F(ParamsTest, IntAcceptedForDouble) {
  registry.loadFile(dataFile("int_for_double.yaml"), "planner");
  EXPECT_DOUBLE_EQ(params.max_speed_mps, 2.0);
  EXPECT_EQ(params.gains, (std::vector<double>{1.0, 2.5, 3.0}));
}

TEST_F(ParamsTest, UnknownKeyWithSuggestion) {
  const std::string path = dataFile("unknown_key.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg, path +
                     ":3:5: unknown parameter 'max_sped_mps' for node 'planner' (did you mean "
                     "'max_speed_mps'?)");
}

TEST_F(ParamsTest, UnknownKeyAtWrongLevelSuggestsGroup) {
  const std::string msg = [&] {
    try {
      registry.loadString("planner:\n  ros__parameters:\n    max_vx_mps: 1.0\n", "x.yaml",
                          "planner");
    } catch (const ParamError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(msg.find("unknown parameter 'max_vx_mps'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'limits.max_vx_mps'?"), std::string::npos) << msg;
}

TEST_F(ParamsTest, DoubleForIntIsWrongType) {
  const std::string path = dataFile("wrong_type.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg, path +
                     ":3:14: parameter 'rate_hz' of node 'planner': expected int in [1, 1000] Hz, "
                     "got 2.5");
}

TEST_F(ParamsTest, OutOfRange) {
  const std::string path = dataFile("out_of_range.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg, path +
                     ":3:20: parameter 'max_speed_mps' of node 'planner': expected double in "
                     "[0, 3] m/s, got 7.5");
}

TEST_F(ParamsTest, MissingFile) {
  const std::string path = dataFile("does_not_exist.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg, path + ": parameter file not found");
  const std::string dir_msg = loadError(dataFile(""));
  EXPECT_NE(dir_msg.find("is a directory"), std::string::npos) << dir_msg;
}

TEST_F(ParamsTest, NotARegularFile) {
  EXPECT_EQ(loadError("/dev/zero"),
            "/dev/zero: parameter file is a character device, not a regular file");
  const std::string fifo =
      std::filesystem::temp_directory_path() / ("amr_params_fifo_" + std::to_string(::getpid()));
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string msg = loadError(fifo);  // must not block: nobody writes the FIFO
  std::filesystem::remove(fifo);
  EXPECT_EQ(msg, fifo + ": parameter file is a FIFO, not a regular file");
}

TEST_F(ParamsTest, FileOverTheSizeLimit) {
  const std::string path = std::filesystem::temp_directory_path() /
                           ("amr_params_big_" + std::to_string(::getpid()) + ".yaml");
  {
    // Valid YAML (a comment) one byte over the limit: refused before parsing.
    std::ofstream out(path, std::ios::binary);
    out << "#" << std::string(amr::files::kMaxParamsFileBytes, ' ');
  }
  const std::string msg = loadError(path);
  std::filesystem::remove(path);
  EXPECT_EQ(msg, path + ": parameter file is 1048577 bytes, more than the limit of 1 MiB");
}

TEST_F(ParamsTest, BadYamlSyntax) {
  const std::string path = dataFile("bad_syntax.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find("invalid YAML"), std::string::npos) << msg;
}

TEST_F(ParamsTest, BoolGivenAsString) {
  const std::string path = dataFile("bool_as_string.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg, path +
                     ":3:14: parameter 'enabled' of node 'planner': expected bool (true or "
                     "false), got \"true\" (a quoted string)");
  const std::string yes = [&] {
    try {
      registry.loadString("planner:\n  ros__parameters:\n    enabled: yes\n", "y.yaml", "planner");
    } catch (const ParamError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(yes.find("expected bool (true or false), got yes"), std::string::npos) << yes;
}

TEST_F(ParamsTest, VectorElementOutOfRange) {
  const std::string path = dataFile("vector_element.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg, path +
                     ":3:18: parameter 'gains' of node 'planner': element [1]: expected double "
                     "in [0, 10], got 12.0");
}

TEST_F(ParamsTest, EnumValueNotAllowed) {
  const std::string path = dataFile("enum_not_allowed.yaml");
  const std::string msg = loadError(path);
  EXPECT_EQ(msg, path +
                     ":3:11: parameter 'mode' of node 'planner': expected one of {trinary, "
                     "binary, raw}, got quaternary");
}

TEST_F(ParamsTest, AllErrorsOfAFileTogether) {
  const std::string path = dataFile("many_errors.yaml");
  const std::string msg = loadError(path);
  const std::vector<std::string> expected = {
      path +
          ":3:20: parameter 'max_speed_mps' of node 'planner': expected double in [0, 3] "
          "m/s, got -1.0",
      path +
          ":4:14: parameter 'rate_hz' of node 'planner': expected int in [1, 1000] Hz, got "
          "fast",
      path + ":5:15: parameter 'frame_id' of node 'planner': expected string, got a list",
      path +
          ":7:7: unknown parameter 'limits.max_vz_mps' for node 'planner' (did you mean "
          "'limits.max_vx_mps'?)",
      path +
          ":8:16: parameter 'log_level' of node 'planner': expected string, one of {debug, "
          "info, warn}, got verbose",
  };
  std::string joined;
  for (const auto& line : expected)
    joined += (joined.empty() ? "" : "\n") + line;
  EXPECT_EQ(msg, joined);
}

TEST_F(ParamsTest, KeyOutsideRosParameters) {
  const std::string msg = loadError(dataFile("outside_ros_parameters.yaml"));
  EXPECT_NE(msg.find(":2:3: key 'max_speed_mps' in the section of node 'planner' is outside "
                     "'ros__parameters'"),
            std::string::npos)
      << msg;
}

TEST_F(ParamsTest, OtherYamlErrors) {
  const auto error = [&](const std::string& yaml) {
    const PlannerParams before = params;
    try {
      registry.loadString(yaml, "t.yaml", "planner");
    } catch (const ParamError& e) {
      EXPECT_EQ(params, before);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("- a\n- b\n").find("expected a map of node names"), std::string::npos);
  EXPECT_NE(error("planner:\n  ros__parameters:\n    rate_hz:\n").find("got an empty value"),
            std::string::npos);
  EXPECT_NE(error("planner:\n  ros__parameters:\n    rate_hz: 99999999999\n")
                .find("outside the 32-bit range"),
            std::string::npos);
  EXPECT_NE(error("planner:\n  ros__parameters:\n    max_speed_mps: .nan\n").find("not a number"),
            std::string::npos);
  EXPECT_NE(error("planner:\n  ros__parameters:\n    gains: 1.0\n")
                .find("expected list of double with each element in [0, 10], got 1.0"),
            std::string::npos);
  EXPECT_NE(error("planner:\n  ros__parameters:\n    limits: {max_vx_mps: 1}\n    "
                  "limits.max_vx_mps: 2\n")
                .find("set twice"),
            std::string::npos);
  EXPECT_NE(error("planner:\n  ros__parameters:\n    sensors: [a, [b]]\n")
                .find("element [1]: expected string, got a list"),
            std::string::npos);
  EXPECT_NE(error("planner:\n  ros__parameters: 3\n").find("must be a map"), std::string::npos);
  // An empty file or an empty section is fine.
  EXPECT_NO_THROW(registry.loadString("", "empty.yaml", "planner"));
  EXPECT_NO_THROW(registry.loadString("planner:\n  ros__parameters:\n", "e.yaml", "planner"));
  EXPECT_EQ(params, PlannerParams{});
}

TEST_F(ParamsTest, OverridesFromCommandLine) {
  registry.loadFile(dataFile("planner.yaml"), "planner");
  registry.setOverride("max_speed_mps:=2.5", "planner");
  registry.setOverrides(
      {"gains:=[1.0, 2]", "ids:=[7]", "sensors:=[a, \"b c\"]", "limits.max_wz_radps:=3",
       "enabled:=true", "frame_id:=map", "mode:=raw", "budget_ns:=5000"},
      "planner");
  registry.setOverride(" rate_hz := 100 ");
  EXPECT_DOUBLE_EQ(params.max_speed_mps, 2.5);
  EXPECT_EQ(params.gains, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(params.ids, (std::vector<std::int64_t>{7}));
  EXPECT_EQ(params.sensors, (std::vector<std::string>{"a", "b c"}));
  EXPECT_DOUBLE_EQ(params.limits.max_wz_radps, 3.0);
  EXPECT_TRUE(params.enabled);
  EXPECT_EQ(params.frame_id, "map");
  EXPECT_EQ(params.mode, Mode::Raw);
  EXPECT_EQ(params.budget_ns, 5000);
  EXPECT_EQ(params.rate_hz, 100);
  registry.setOverride("frame_id:=");
  EXPECT_EQ(params.frame_id, "");
  // Text that YAML reads as a map, a list or an error is, for a string, what was written.
  registry.setOverride("frame_id:=unix:");
  EXPECT_EQ(params.frame_id, "unix:");
  registry.setOverride("frame_id:=[a");
  EXPECT_EQ(params.frame_id, "[a");
  registry.setOverride("frame_id:=a: b");
  EXPECT_EQ(params.frame_id, "a: b");
}

TEST_F(ParamsTest, OverrideErrors) {
  EXPECT_EQ(overrideError({"max_speed_mps:=9"}),
            "command line: parameter 'max_speed_mps' of node 'planner': expected double in "
            "[0, 3] m/s, got 9");
  EXPECT_EQ(overrideError({"rate:=5"}),
            "command line: unknown parameter 'rate' for node 'planner'");
  EXPECT_EQ(overrideError({"rate_hzz:=5"}),
            "command line: unknown parameter 'rate_hzz' for node 'planner' (did you mean "
            "'rate_hz'?)");
  EXPECT_EQ(overrideError({"gains=[1]"}),
            "command line: malformed parameter override 'gains=[1]' (expected key:=value)");
  // All errors together, and the valid override in the same batch is not applied.
  const std::string msg = overrideError({"rate_hz:=10", "gains:=[1, -2]", "enabled:=1"});
  EXPECT_EQ(msg,
            "command line: parameter 'gains' of node 'planner': element [1]: expected double in "
            "[0, 10], got -2\n"
            "command line: parameter 'enabled' of node 'planner': expected bool (true or false), "
            "got 1");
  EXPECT_NE(overrideError({"gains:=[1, 2"}).find("cannot read '[1, 2' as YAML"), std::string::npos);
}

TEST_F(ParamsTest, CrossFieldValidation) {
  registry.setOverride("limits.max_vx_mps:=2.0", "planner");
  try {
    registry.checkValid("planner");
    FAIL() << "no ParamError";
  } catch (const ParamError& e) {
    EXPECT_EQ(std::string(e.what()),
              "invalid parameters for node 'planner': limits.max_vx_mps must not exceed "
              "max_speed_mps");
    EXPECT_EQ(e.errors().size(), 1u);
  }
  EXPECT_NO_THROW(amr::params::checkValid({}, "planner"));
  EXPECT_THROW(amr::params::checkValid({"a", "b"}, "planner"), ParamError);
}

TEST_F(ParamsTest, HelpTextListsEveryParameter) {
  const std::string help = registry.helpText();
  for (const auto& entry : registry.entries()) {
    EXPECT_NE(help.find(entry.name), std::string::npos) << entry.name;
    EXPECT_NE(help.find(entry.options.description), std::string::npos) << entry.name;
  }
  const auto line_of = [&](const std::string& name) {
    const auto start = help.find("\n" + name + " ");
    EXPECT_NE(start, std::string::npos) << name;
    return help.substr(start + 1, help.find('\n', start + 1) - start - 1);
  };
  const std::string speed = line_of("max_speed_mps");
  EXPECT_NE(speed.find("double"), std::string::npos) << speed;
  EXPECT_NE(speed.find("1.0"), std::string::npos) << speed;
  EXPECT_NE(speed.find("m/s"), std::string::npos) << speed;
  EXPECT_NE(speed.find("[0, 3]"), std::string::npos) << speed;
  EXPECT_NE(speed.find("speed limit"), std::string::npos) << speed;
  const std::string rate = line_of("rate_hz");
  EXPECT_NE(rate.find("Hz"), std::string::npos) << rate;
  EXPECT_NE(rate.find("[1, 1000]"), std::string::npos) << rate;
  EXPECT_NE(line_of("ids").find(">= 0"), std::string::npos);
  EXPECT_NE(line_of("mode").find("enum      trinary"), std::string::npos) << line_of("mode");
  EXPECT_NE(line_of("mode").find("{trinary, binary, raw}"), std::string::npos);
  EXPECT_NE(line_of("log_level").find("{debug, info, warn}"), std::string::npos);
  EXPECT_NE(line_of("gains").find("[1.0, 2.0]"), std::string::npos);
  EXPECT_NE(line_of("frame_id").find("\"base_link\""), std::string::npos);
  EXPECT_NE(line_of("limits.max_wz_radps").find("rad/s"), std::string::npos);
  EXPECT_EQ(help.rfind("NAME", 0), 0u);
}

TEST_F(ParamsTest, DumpYamlRoundTrip) {
  registry.setOverrides(
      {"max_speed_mps:=2.25", "rate_hz:=33", "enabled:=false", "frame_id:=\"odom \\\"x\\\"\"",
       "gains:=[0.1, 3]", "ids:=[]", "sensors:=[\"true\", \"a: b\"]", "mode:=binary",
       "budget_ns:=123456789012"},
      "planner");
  params.limits.max_wz_radps = 0.1 + 0.2;  // needs all digits to round-trip
  const std::string yaml = registry.dumpYaml("/robot1/planner");
  EXPECT_EQ(yaml.rfind("/robot1/planner:\n  ros__parameters:\n", 0), 0u) << yaml;
  EXPECT_NE(yaml.find("  limits:\n      max_vx_mps: 0.8\n"), std::string::npos) << yaml;

  const auto path = std::filesystem::temp_directory_path() / "amr_params_roundtrip.yaml";
  {
    std::ofstream out(path);
    out << yaml;
  }
  PlannerParams copy;
  Registry r2;
  declareParams(r2, copy);
  r2.loadFile(path.string(), "/robot1/planner");
  std::filesystem::remove(path);
  EXPECT_EQ(copy, params) << yaml;
  EXPECT_EQ(copy.frame_id, "odom \"x\"");
  EXPECT_EQ(copy.sensors, (std::vector<std::string>{"true", "a: b"}));
  EXPECT_EQ(r2.dumpYaml("/robot1/planner"), yaml);
}

TEST(ParamsDeclare, MisuseIsAnError) {
  Registry r;
  double a = 1.0;
  double b = 5.0;
  int c = 0;
  std::string s = "x";
  Mode mode = static_cast<Mode>(42);
  r.declare("a", a);
  EXPECT_THROW(r.declare("a", b), ParamError);    // twice
  EXPECT_THROW(r.declare("a.b", b), ParamError);  // a is a parameter, not a group
  EXPECT_THROW(r.declare("bad name", b), ParamError);
  EXPECT_THROW(r.declare("x..y", b), ParamError);
  EXPECT_THROW(r.declare("b", b, {.min = 0.0, .max = 3.0}), ParamError);  // default outside
  EXPECT_THROW(r.declare("c", c, {.min = 2, .max = 1}), ParamError);
  EXPECT_THROW(r.declare("s", s, {.min = 0.0}), ParamError);
  EXPECT_THROW(r.declare("s", s, {.allowed = {"y"}}), ParamError);
  EXPECT_THROW(r.declareEnum("mode", mode, {{"trinary", Mode::Trinary}}), ParamError);
  try {
    r.declare("b", b, {.min = 0.0, .max = 3.0});
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("default 5"), std::string::npos) << e.what();
  }
  EXPECT_EQ(r.entries().size(), 1u);
}

TEST(ParamsDeclare, TypeNames) {
  EXPECT_EQ(amr::params::typeName(Type::DoubleArray), "double[]");
  EXPECT_EQ(amr::params::typeName(Type::Enum), "enum");
  EXPECT_EQ(amr::params::toYaml(amr::params::Value(3.0)), "3.0");
  EXPECT_EQ(amr::params::toYaml(amr::params::Value(std::vector<std::int64_t>{1, -2})), "[1, -2]");
  EXPECT_EQ(amr::params::toYaml(amr::params::Value(std::string("a\"b"))), "\"a\\\"b\"");
}

}  // namespace

TEST(ParamsDeclare, StringVectorAllowedSet) {
  std::vector<std::string> topics = {"scan"};
  Registry r;
  r.declare("topics", topics, {.description = "inputs", .allowed = {"scan", "odom"}});
  try {
    r.loadString("n:\n  ros__parameters:\n    topics: [odom, imu]\n", "t.yaml", "/n");
    FAIL() << "no ParamError";
  } catch (const ParamError& e) {
    EXPECT_EQ(std::string(e.what()),
              "t.yaml:3:20: parameter 'topics' of node '/n': element [1]: expected string, one "
              "of {scan, odom}, got imu");
  }
  EXPECT_EQ(topics, std::vector<std::string>{"scan"});
  r.setOverride("topics:=[odom, scan]");
  EXPECT_EQ(topics, (std::vector<std::string>{"odom", "scan"}));
  EXPECT_NE(r.helpText().find("{scan, odom}"), std::string::npos);
}
