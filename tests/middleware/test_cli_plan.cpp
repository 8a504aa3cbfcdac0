// `amr plan` run as a process: the JSON fields exactly, path costs against the octile distance
// on a hand-made map, no path / invalid / malformed exit codes, --queries, and D* Lite against
// A* on the shipped cim_lab map.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs build/bin/amr with `args`, stdout and stderr apart (the JSON must be alone on stdout).
CliRun amr(const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path out_file = dir / "stdout.txt";
  const fs::path err_file = dir / "stderr.txt";
  const std::string exe = amr::test::binDir() + "/amr";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readText(out_file);
  r.err = readText(err_file);
  return r;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

// JSON is YAML's flow style: yaml-cpp reads the objects.
YAML::Node json(const std::string& line) {
  return YAML::Load(line);
}

double octile(double dx, double dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  return std::max(dx, dy) - std::min(dx, dy) + std::sqrt(2.0) * std::min(dx, dy);
}

class Plan : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           amr::test::unique(std::string("amr_plan_") +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A map of rows given top row first ('.' free, '#' occupied, '?' unknown), 0.1 m cells, origin
  // (0, 0): cell (col, row) has its centre at (0.1 col + 0.05, 0.1 row + 0.05), row 0 the
  // bottom (last) line.
  std::string writeMap(const std::string& name, const std::vector<std::string>& rows) {
    const std::size_t w = rows.front().size();
    std::string pgm = "P5\n" + std::to_string(w) + " " + std::to_string(rows.size()) + "\n255\n";
    for (const auto& r : rows)
      for (const char c : r)
        pgm += static_cast<char>(c == '#' ? 0 : (c == '?' ? 205 : 254));
    std::ofstream(dir_ / (name + ".pgm"), std::ios::binary) << pgm;
    std::ofstream(dir_ / (name + ".yaml"))
        << "image: " << name << ".pgm\nmode: trinary\nresolution: 0.1\norigin: [0, 0, 0]\n"
        << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    return (dir_ / (name + ".yaml")).string();
  }
  std::string writeText(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }

  fs::path dir_;
};

const std::string kCimLab = amr::test::sourceDir() + "/config/maps/cim_lab.yaml";

TEST_F(Plan, JsonHasExactlyTheFieldsOnCimLab) {
  const CliRun r =
      amr({"plan", "--map", kCimLab, "--start", "2", "0", "--goal", "20", "3", "--json"}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 1U) << r.out;
  const YAML::Node j = json(out[0]);
  std::set<std::string> keys;
  for (const auto& kv : j)
    keys.insert(kv.first.as<std::string>());
  EXPECT_EQ(keys, (std::set<std::string>{"status", "length_m", "smoothed_length_m", "cost",
                                         "expansions", "time_ms", "cells", "path"}));
  EXPECT_EQ(j["status"].as<std::string>(), "ok");
  // The cells run from the start's cell to the goal's (origin (-1.5, -7), 0.05 m cells).
  const YAML::Node cells = j["cells"];
  ASSERT_GE(cells.size(), 2U);
  EXPECT_EQ(cells[0][0].as<int>(), 70);
  EXPECT_EQ(cells[0][1].as<int>(), 140);
  EXPECT_EQ(cells[cells.size() - 1][0].as<int>(), 430);
  EXPECT_EQ(cells[cells.size() - 1][1].as<int>(), 200);
  // At least the straight line, at most the cell path, which bounds the smoothed one.
  const double straight = std::hypot(18.0, 3.0);
  EXPECT_GE(j["length_m"].as<double>(), straight);
  EXPECT_LE(j["smoothed_length_m"].as<double>(), j["length_m"].as<double>() + 1e-9);
  EXPECT_GE(j["smoothed_length_m"].as<double>(), straight - 0.1);
  // The cost (cells, weighted) is at least the cell path's length in cells.
  EXPECT_GE(j["cost"].as<double>(), j["length_m"].as<double>() / 0.05 - 1e-3);
  EXPECT_GT(j["expansions"].as<long>(), 0);
  EXPECT_GE(j["time_ms"].as<double>(), 0.0);
  const YAML::Node path = j["path"];
  ASSERT_GE(path.size(), 2U);
  EXPECT_NEAR(path[0][0].as<double>(), 2.025, 1e-3);
  EXPECT_NEAR(path[0][1].as<double>(), 0.025, 1e-3);
  EXPECT_NEAR(path[path.size() - 1][0].as<double>(), 20.025, 1e-3);
  EXPECT_NEAR(path[path.size() - 1][1].as<double>(), 3.025, 1e-3);
}

TEST_F(Plan, HumanOutputNamesLengthCostExpansionsTimeAndPath) {
  const CliRun r = amr({"plan", "--map", kCimLab, "--start", "2", "0", "--goal", "20", "3"}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* word : {"length: ", "cost: ", "expansions: ", "time: ", "path: "})
    EXPECT_NE(r.out.find(word), std::string::npos) << word << " in\n" << r.out;
  EXPECT_NE(r.out.find("  20.025 3.025 "), std::string::npos) << r.out;  // the last pose
}

TEST_F(Plan, CostIsTheOctileDistanceOnAnObstacleFreeMap) {
  const std::string map = writeMap("free", std::vector<std::string>(8, std::string(12, '.')));
  for (const char* algorithm : {"dstar", "astar"}) {
    // cell (0, 0) to cell (9, 4): 5 straight steps and 4 diagonal ones.
    const CliRun r = amr({"plan", "--map", map, "--start", "0.05", "0.05", "--goal", "0.95", "0.45",
                          "--inflation-radius", "0", "--algorithm", algorithm, "--json"},
                         dir_);
    ASSERT_EQ(r.code, 0) << r.err;
    const YAML::Node j = json(lines(r.out).at(0));
    EXPECT_NEAR(j["cost"].as<double>(), octile(9, 4), 1e-4) << algorithm;
    EXPECT_NEAR(j["length_m"].as<double>(), 0.1 * octile(9, 4), 1e-5) << algorithm;
    EXPECT_EQ(j["cells"].size(), 10U) << algorithm;  // 9 moves
    // Nothing in the way: the smoothed path is the straight segment.
    EXPECT_NEAR(j["smoothed_length_m"].as<double>(), std::hypot(0.9, 0.4), 1e-6) << algorithm;
  }
}

TEST_F(Plan, UnknownCountsAsLethalWithoutInflation) {
  // The only way from left to right is through an unknown column.
  const std::string map = writeMap("unknown", {"..?..", "..?..", "..?.."});
  const CliRun r = amr({"plan", "--map", map, "--start", "0.05", "0.15", "--goal", "0.45", "0.15",
                        "--inflation-radius", "0", "--json"},
                       dir_);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_EQ(json(lines(r.out).at(0))["status"].as<std::string>(), "no_path");
  // The unknown cell itself is a lethal start.
  const CliRun s = amr({"plan", "--map", map, "--start", "0.25", "0.15", "--goal", "0.45", "0.15",
                        "--inflation-radius", "0", "--json"},
                       dir_);
  EXPECT_EQ(s.code, 2) << s.out << s.err;
  EXPECT_NE(s.err.find("start (0.250, 0.150) (cell 2, 1) is in a lethal cell"), std::string::npos)
      << s.err;
}

TEST_F(Plan, WalledInGoalIsNoPathExit1) {
  const std::string map = writeMap("walled", {
                                                 ".........",
                                                 ".....###.",
                                                 ".....#.#.",
                                                 ".....###.",
                                                 ".........",
                                             });
  const std::vector<std::string> base = {"plan", "--map",  map,    "--start", "0.05",
                                         "0.05", "--goal", "0.65", "0.25",    "--inflation-radius",
                                         "0"};
  std::vector<std::string> with_json = base;
  with_json.emplace_back("--json");
  const CliRun r = amr(with_json, dir_);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  const YAML::Node j = json(lines(r.out).at(0));
  EXPECT_EQ(j["status"].as<std::string>(), "no_path");
  EXPECT_TRUE(j["cost"].IsNull());
  EXPECT_EQ(j["cells"].size(), 0U);
  EXPECT_EQ(j["path"].size(), 0U);
  EXPECT_NE(r.err.find("no path from (0.050, 0.050) to (0.650, 0.250)"), std::string::npos)
      << r.err;
  const CliRun human = amr(base, dir_);
  EXPECT_EQ(human.code, 1);
  EXPECT_NE(human.out.find("status: no_path"), std::string::npos) << human.out;
}

TEST_F(Plan, GoalOutsideTheMapIsInvalidExit2) {
  const std::string map = writeMap("small", std::vector<std::string>(4, std::string(5, '.')));
  const CliRun r = amr({"plan", "--map", map, "--start", "0.05", "0.05", "--goal", "0.55", "0.15",
                        "--inflation-radius", "0", "--json"},
                       dir_);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  const YAML::Node j = json(lines(r.out).at(0));
  EXPECT_EQ(j["status"].as<std::string>(), "invalid");
  EXPECT_EQ(j.size(), 8U);  // the reason goes to stderr, not into the object
  EXPECT_NE(r.err.find("goal (0.550, 0.150) is outside the map (x in [0.000, 0.500), y in "
                       "[0.000, 0.400))"),
            std::string::npos)
      << r.err;
}

TEST_F(Plan, GoalInAnObstacleOrInscribedCellIsInvalid) {
  const std::string map = writeMap("wall", {"..#....", "..#....", "..#...."});
  const CliRun lethal = amr({"plan", "--map", map, "--start", "0.05", "0.05", "--goal", "0.25",
                             "0.05", "--inflation-radius", "0"},
                            dir_);
  EXPECT_EQ(lethal.code, 2);
  EXPECT_NE(lethal.err.find("goal (0.250, 0.050) (cell 2, 0) is in a lethal cell"),
            std::string::npos)
      << lethal.err;
  // With the robot's inscribed radius (0.285 m) the cell next to the wall is inscribed.
  const CliRun inscribed = amr({"plan", "--map", map, "--start", "0.65", "0.05", "--goal", "0.35",
                                "0.05", "--inflation-radius", "0.55"},
                               dir_);
  EXPECT_EQ(inscribed.code, 2);
  EXPECT_NE(inscribed.err.find("is in an inscribed cell"), std::string::npos) << inscribed.err;
}

TEST_F(Plan, MalformedMapAndBadNumbersExit2) {
  const std::string bad = writeText("bad.yaml", "image: nothere.pgm\nresolution: 0.1\n");
  const CliRun r = amr({"plan", "--map", bad, "--start", "0", "0", "--goal", "1", "1"}, dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("amr plan: map: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;

  const std::string map = writeMap("ok", std::vector<std::string>(3, std::string(3, '.')));
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"plan", "--map", map, "--start", "nan", "0", "--goal", "0", "0"},
        std::vector<std::string>{"plan", "--map", map, "--start", "0", "--goal", "0", "0"},
        std::vector<std::string>{"plan", "--map", map, "--start", "0", "0"},
        std::vector<std::string>{"plan", "--map", map},
        std::vector<std::string>{"plan", "--map", map, "--start", "0", "0", "--goal", "0", "0",
                                 "--algorithm", "dijkstra"},
        std::vector<std::string>{"plan", "--map", map, "--start", "0", "0", "--goal", "0", "0",
                                 "--inflation-radius", "-1"}}) {
    const CliRun b = amr(args, dir_);
    EXPECT_EQ(b.code, 2) << args[3] << " " << b.err;
    EXPECT_FALSE(b.err.empty());
  }
}

TEST_F(Plan, QueriesGiveOneJsonLineEach) {
  const std::string map = writeMap("free", std::vector<std::string>(6, std::string(6, '.')));
  const std::string q = writeText("q.txt",
                                  "# sx sy gx gy\n0.05 0.05 0.55 0.55\n\n0.05 0.05 0.35 0.05\n"
                                  "0.55 0.15 0.05 0.45\n");
  const CliRun r = amr({"plan", "--map", map, "--queries", q, "--inflation-radius", "0"}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3U) << r.out;
  const double expected[3] = {octile(5, 5), octile(3, 0), octile(5, 3)};
  for (int i = 0; i < 3; ++i) {
    const YAML::Node j = json(out[i]);
    EXPECT_EQ(j["status"].as<std::string>(), "ok");
    EXPECT_NEAR(j["cost"].as<double>(), expected[i], 1e-4) << i;
  }
}

TEST_F(Plan, QueriesExitCodesNameTheLine) {
  const std::string map = writeMap("walled", {".....", ".###.", ".#.#.", ".###.", "....."});
  // A goal inside the ring (no path) and one outside the map (invalid): every line is answered,
  // the worst decides the exit code.
  const std::string q =
      writeText("q.txt", "0.05 0.05 0.45 0.45\n0.05 0.05 0.25 0.25\n0.05 0.05 9 9\n");
  const CliRun r = amr({"plan", "--map", map, "--queries", q, "--inflation-radius", "0"}, dir_);
  EXPECT_EQ(r.code, 2) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3U);
  EXPECT_EQ(json(out[0])["status"].as<std::string>(), "ok");
  EXPECT_EQ(json(out[1])["status"].as<std::string>(), "no_path");
  EXPECT_EQ(json(out[2])["status"].as<std::string>(), "invalid");
  EXPECT_NE(r.err.find("q.txt:2: no path"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("q.txt:3: goal (9.000, 9.000) is outside the map"), std::string::npos)
      << r.err;

  const std::string no_path = writeText("n.txt", "0.05 0.05 0.45 0.45\n0.05 0.05 0.25 0.25\n");
  EXPECT_EQ(amr({"plan", "--map", map, "--queries", no_path, "--inflation-radius", "0"}, dir_).code,
            1);

  const std::string malformed = writeText("m.txt", "0.05 0.05 0.45 0.45\n0.05 0.05 0.45\n");
  const CliRun m = amr({"plan", "--map", map, "--queries", malformed}, dir_);
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(m.out, "");  // nothing planned from a file that is not all queries
  EXPECT_NE(m.err.find("m.txt:2: expected 'sx sy gx gy' (4 numbers), got '0.05 0.05 0.45'"),
            std::string::npos)
      << m.err;
}

TEST_F(Plan, DStarLiteAndAStarGiveEqualCostsOnCimLab) {
  const std::string q = writeText("q.txt",
                                  "2 0 20 3\n"
                                  "2 0 20 -5.5\n"
                                  "5 5 26 6\n"
                                  "3 -5.5 20 -5.5\n");
  const CliRun d = amr({"plan", "--map", kCimLab, "--queries", q, "--algorithm", "dstar"}, dir_);
  const CliRun a = amr({"plan", "--map", kCimLab, "--queries", q, "--algorithm", "astar"}, dir_);
  ASSERT_EQ(d.code, 0) << d.err;
  ASSERT_EQ(a.code, 0) << a.err;
  const auto dl = lines(d.out);
  const auto al = lines(a.out);
  ASSERT_EQ(dl.size(), 4U);
  ASSERT_EQ(al.size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    const double dc = json(dl[i])["cost"].as<double>();
    EXPECT_NEAR(dc, json(al[i])["cost"].as<double>(), 1e-3 * dc) << i;
    EXPECT_GT(dc, 0.0);
  }
}

}  // namespace
