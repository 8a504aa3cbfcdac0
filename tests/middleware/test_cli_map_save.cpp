// `amr map save NAME` against a latched /map: the files are Nav2 map_server's YAML + trinary PGM,
// and amr::maps::loadMap reads them back cell for cell; overwrite, timeout, bad options, Ctrl-C.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/maps/map_io.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/topics.hpp"
#include "process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using amr::maps::OccupancyGrid;

std::string amrCli() {
  return amr::test::binDir() + "/amr";
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Publishes one grid, latched, on `topic` for as long as it lives.
class MapPublisher {
 public:
  MapPublisher(const OccupancyGrid& grid, const std::string& topic) : data_(grid.data) {
    amr::NodeOptions o;
    o.name = amr::test::unique("map_publisher");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node_ = std::make_unique<amr::Node>(o);
    pub_ = node_->createPublisher<amr::msg::OccupancyGrid>(topic, amr::topics::kMap.qos.writer);
    amr::msg::OccupancyGrid m{};
    amr::dds::borrow(m.header.frame_id, frame_);
    m.info.resolution = static_cast<float>(grid.resolution_m);
    m.info.width = grid.width;
    m.info.height = grid.height;
    m.info.origin.position.x = grid.origin.x;
    m.info.origin.position.y = grid.origin.y;
    m.info.origin.orientation.z = std::sin(0.5 * grid.origin.yaw);
    m.info.origin.orientation.w = std::cos(0.5 * grid.origin.yaw);
    amr::dds::borrow(m.data, data_);
    pub_->publish(m);  // before any subscriber: only transient local gets it to the CLI
  }

 private:
  std::string frame_ = "map";
  std::vector<std::int8_t> data_;
  std::unique_ptr<amr::Node> node_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::OccupancyGrid>> pub_;
};

class MapSave : public ::testing::Test {
 protected:
  void SetUp() override {
    amr::test::useOwnDomain();
    dir_ = fs::temp_directory_path() /
           amr::test::unique(std::string("amr_map_save_") +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

OccupancyGrid cimLab() {
  return amr::maps::loadMap(fs::path(AMR_SOURCE_DIR) / "config/maps/cim_lab.yaml");
}

TEST_F(MapSave, WritesNav2FilesThatLoadBackCellForCell) {
  const OccupancyGrid lab = cimLab();
  ASSERT_EQ(lab.width * lab.height, 620u * 300u);
  MapPublisher publisher(lab, "map");  // the default topic
  const auto r =
      amr::test::runCommand(amrCli(), {"map", "save", (dir_ / "lab").string(), "--timeout", "20"});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("620 x 300 cells, 0.05 m/cell"), std::string::npos) << r.output;

  const OccupancyGrid back = amr::maps::loadMap(dir_ / "lab.yaml");
  EXPECT_EQ(back.width, lab.width);
  EXPECT_EQ(back.height, lab.height);
  EXPECT_DOUBLE_EQ(back.resolution_m, 0.05);  // not the float 0.0500000007
  EXPECT_DOUBLE_EQ(back.origin.x, -1.5);
  EXPECT_DOUBLE_EQ(back.origin.y, -7.0);
  EXPECT_DOUBLE_EQ(back.origin.yaw, 0.0);
  ASSERT_EQ(back.data.size(), lab.data.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < lab.data.size(); ++i)
    differing += back.data[i] != lab.data[i] ? 1 : 0;
  EXPECT_EQ(differing, 0u);
  // All three kinds of cell made the trip.
  for (const std::int8_t v :
       {OccupancyGrid::kFree, OccupancyGrid::kOccupied, OccupancyGrid::kUnknown}) {
    EXPECT_NE(std::count(back.data.begin(), back.data.end(), v), 0) << int{v};
  }

  // What map_server needs, with the image relative to the YAML.
  const std::string yaml = readText(dir_ / "lab.yaml");
  for (const char* line :
       {"image: lab.pgm\n", "mode: trinary\n", "resolution: 0.05\n", "origin: [-1.5, -7, 0]\n",
        "negate: 0\n", "occupied_thresh: 0.65\n", "free_thresh: 0.196\n"}) {
    EXPECT_NE(yaml.find(line), std::string::npos) << line << " missing from\n" << yaml;
  }
  // Trinary P5: 0 occupied, 254 free, 205 unknown, top row first.
  const std::string pgm = readText(dir_ / "lab.pgm");
  const std::string header = "P5\n620 300\n255\n";
  ASSERT_EQ(pgm.compare(0, header.size(), header), 0);
  ASSERT_EQ(pgm.size(), header.size() + 620u * 300u);
  const auto pixel = [&](std::uint32_t x, std::uint32_t y) {  // y: grid row, 0 at the bottom
    return static_cast<unsigned char>(pgm[header.size() + (299 - y) * 620u + x]);
  };
  for (std::uint32_t y = 0; y < 300; y += 7) {
    for (std::uint32_t x = 0; x < 620; x += 5) {
      const std::int8_t v = lab.at(x, y);
      const int expected = v == OccupancyGrid::kFree       ? 254
                           : v == OccupancyGrid::kOccupied ? 0
                                                           : 205;
      ASSERT_EQ(pixel(x, y), expected) << x << ", " << y;
    }
  }
}

TEST_F(MapSave, OriginYawAndOtherTopicAndResolution) {
  OccupancyGrid g;
  g.resolution_m = 0.1;
  g.origin = {2.5, -3.25, 0.5};
  g.width = 7;
  g.height = 3;
  g.data = {0,   0,  100, -1, 0,   100, 100,  //
            -1,  -1, 0,   0,  0,   0,   0,    //
            100, 0,  -1,  0,  100, 0,   -1};
  const std::string topic = amr::test::unique("robot2/map");
  MapPublisher publisher(g, topic);
  const auto r = amr::test::runCommand(amrCli(), {"map", "save", (dir_ / "small.yaml").string(),
                                                  "--topic", topic, "--timeout", "20"});
  ASSERT_EQ(r.code, 0) << r.output;
  const OccupancyGrid back = amr::maps::loadMap(dir_ / "small.yaml");  // "small.yaml" -> small
  EXPECT_EQ(back.width, 7u);
  EXPECT_EQ(back.height, 3u);
  EXPECT_DOUBLE_EQ(back.resolution_m, 0.1);
  EXPECT_DOUBLE_EQ(back.origin.x, 2.5);
  EXPECT_DOUBLE_EQ(back.origin.y, -3.25);
  EXPECT_NEAR(back.origin.yaw, 0.5, 1e-9);
  EXPECT_EQ(back.data, g.data);
  EXPECT_FALSE(fs::exists(dir_ / "small.yaml.yaml"));
}

TEST_F(MapSave, RefusesToOverwriteUnlessForced) {
  std::ofstream(dir_ / "floor.pgm") << "precious";
  const OccupancyGrid lab = cimLab();
  MapPublisher publisher(lab, "map");
  const auto refused = amr::test::runCommand(
      amrCli(), {"map", "save", (dir_ / "floor").string(), "--timeout", "20"});
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("floor.pgm exists (--force overwrites it)"), std::string::npos)
      << refused.output;
  EXPECT_EQ(readText(dir_ / "floor.pgm"), "precious");
  EXPECT_FALSE(fs::exists(dir_ / "floor.yaml"));

  const auto forced = amr::test::runCommand(
      amrCli(), {"map", "save", (dir_ / "floor").string(), "--force", "--timeout", "20"});
  ASSERT_EQ(forced.code, 0) << forced.output;
  EXPECT_EQ(amr::maps::loadMap(dir_ / "floor.yaml").data, lab.data);
}

TEST_F(MapSave, NoMapWithinTheTimeoutIsExitCodeOne) {
  const auto r = amr::test::runCommand(
      amrCli(), {"map", "save", (dir_ / "none").string(), "--timeout", "1.5"});
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no map on /map within"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "none.yaml"));
  EXPECT_FALSE(fs::exists(dir_ / "none.pgm"));
}

TEST_F(MapSave, BadOptionsAreExitCodeTwo) {
  const std::string name = (dir_ / "x").string();
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"map", "save", name, "--timeout", "-1"},
           {"map", "save", name, "--timeout", "nan"},
           {"map", "save", name, "--topic", "1bad"},
           {"map", "save"},
           {"map", "save", (dir_ / "no_such_dir" / "x").string(), "--timeout", "1"},
           {"map", "frobnicate"}}) {
    const auto r = amr::test::runCommand(amrCli(), args);
    std::string joined;
    for (const auto& a : args)
      joined += a + " ";
    EXPECT_EQ(r.code, 2) << joined << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.yaml"));
}

TEST_F(MapSave, CtrlCWhileWaitingIsExitCode130) {
  amr::test::ChildProcess p(amrCli(), {"map", "save", (dir_ / "x").string(), "--timeout", "0"});
  ASSERT_TRUE(p.waitForOutput("waiting for a map on /map", 20s)) << p.output();
  p.signal(SIGINT);
  const auto code = p.wait(20s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 130);
  EXPECT_FALSE(p.killedBySignal());  // handled: a clean exit, not the default action
  EXPECT_FALSE(fs::exists(dir_ / "x.yaml"));
}

}  // namespace
