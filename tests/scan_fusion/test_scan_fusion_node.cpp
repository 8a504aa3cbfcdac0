// amr_scan_fusion as a process: amr_simulator (a few times real time, cameras off) and
// amr_robot_state_publisher feed it; /scan arrives in base_footprint, 360 degrees, once per
// revolution. Then one lidar is dead (its topic remapped to one nobody publishes): /scan keeps
// flowing from the other and /diagnostics names the missing input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using Clock = std::chrono::steady_clock;

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

bool spinUntil(amr::Node& node, const std::function<bool()>& done,
               std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    node.spinOnce(10ms);
    if (done()) return true;
  }
  return done();
}

struct Status {
  std::uint8_t level = 0;
  std::string message;
  std::map<std::string, std::string> values;
};

// The simulator, the URDF publisher and the fusion (with extra arguments), and a probe node.
struct Graph {
  std::unique_ptr<amr::Node> node;
  std::unique_ptr<ChildProcess> sim;
  std::unique_ptr<ChildProcess> rsp;
  std::unique_ptr<ChildProcess> fusion;
  std::vector<amr::msg::LaserScan> scans;  // header and sizes only
  std::size_t bins = 0;
  std::size_t no_info_bins = 0;
  std::string frame;
  std::map<std::string, Status> statuses;  // by status name
  std::shared_ptr<amr::dds::Subscription<amr::msg::LaserScan>> scan_sub;
  std::shared_ptr<amr::dds::Subscription<amr::msg::PointCloud2>> points_sub;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub;
  std::size_t clouds = 0;
  std::uint32_t cloud_points = 0;

  explicit Graph(const std::vector<std::string>& fusion_args) {
    amr::NodeOptions o;
    o.name = amr::test::unique("scan_fusion_probe");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<amr::Node>(o);
    scan_sub = node->createSubscription(
        amr::topics::kScan, [this](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) {
          frame = std::string(amr::dds::view(s.header.frame_id));
          const auto r = amr::dds::view(s.ranges);
          bins = r.size();
          no_info_bins = 0;
          for (float v : r)
            no_info_bins += std::isnan(v) ? 1 : 0;
          scans.push_back(amr::msg::LaserScan{});
          scans.back().header.stamp = s.header.stamp;
        });
    points_sub = node->createSubscription(
        amr::topics::kScanPoints,
        [this](const amr::msg::PointCloud2& c, const amr::dds::SampleInfo&) {
          ++clouds;
          cloud_points = c.width;
        });
    diag_sub = node->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          for (const auto& st : amr::dds::view(a.status)) {
            Status s;
            s.level = st.level;
            s.message = std::string(amr::dds::view(st.message));
            for (const auto& kv : amr::dds::view(st.values))
              s.values[std::string(amr::dds::view(kv.key))] = std::string(amr::dds::view(kv.value));
            statuses[std::string(amr::dds::view(st.name))] = s;
          }
        });
    sim = std::make_unique<ChildProcess>(
        bin("amr_simulator"),
        std::vector<std::string>{
            "--name", "simulator", "--params-file", source("config/params/sim.yaml"), "--param",
            "camera.enabled:=false", "--param", "scenario_file:=config/scenarios/low_obstacle.yaml",
            "--rate", "3"});
    rsp = std::make_unique<ChildProcess>(
        bin("amr_robot_state_publisher"),
        std::vector<std::string>{"--name", "robot_state_publisher", "--params-file",
                                 source("config/params/sim.yaml")});
    std::vector<std::string> args{"--name", "scan_fusion", "--params-file",
                                  source("tests/scan_fusion/data/lidars_only.yaml")};
    args.insert(args.end(), fusion_args.begin(), fusion_args.end());
    fusion = std::make_unique<ChildProcess>(bin("amr_scan_fusion"), args);
  }

  std::string output() const {
    return "--- simulator\n" + sim->output() + "--- robot_state_publisher\n" + rsp->output() +
           "--- scan_fusion\n" + fusion->output();
  }
  const Status* status(const std::string& name) const {
    const auto it = statuses.find(name);
    return it == statuses.end() ? nullptr : &it->second;
  }
};

constexpr std::uint8_t kOk = 0;
constexpr std::uint8_t kStale = 3;

TEST(ScanFusionNode, MergesBothLidarsIntoOneScanInBaseFootprint) {
  Graph g({});
  ASSERT_TRUE(spinUntil(
      // Until /tf_static arrives every input lacks its mount: every bin is "no information".
      *g.node, [&] { return g.scans.size() >= 10 && g.no_info_bins <= 3; }, 30s))
      << g.no_info_bins << " bins without information (two lidars see all round)\n"
      << g.output();
  EXPECT_EQ(g.frame, "base_footprint");
  EXPECT_EQ(g.bins, 360U);
  EXPECT_GT(g.clouds, 0U);
  EXPECT_GT(g.cloud_points, 200U);  // real returns only: walls within 12 m
  // Stamps advance (one per revolution, sim time).
  const auto t0 = amr::toNanoseconds(g.scans.front().header.stamp);
  const auto t1 = amr::toNanoseconds(g.scans.back().header.stamp);
  EXPECT_GT(t1, t0);
  ASSERT_TRUE(spinUntil(
      *g.node,
      [&] {
        const Status* s = g.status("scan_fusion: input /scan_rear");
        return s != nullptr && s->level == kOk;
      },
      15s))
      << g.output();
  const Status* front = g.status("scan_fusion: input /scan_front");
  ASSERT_NE(front, nullptr);
  EXPECT_EQ(front->level, kOk) << front->message;
  EXPECT_EQ(front->values.at("last_merge"), "used");
  EXPECT_NE(front->values.at("rays_blocked"), "0");
}

TEST(ScanFusionNode, OneLidarDeadScanKeepsFlowingAndDiagnosticsNameIt) {
  Graph g({"--remap", "scan_rear:=scan_rear_dead"});
  ASSERT_TRUE(spinUntil(
      // The front lidar alone: its own shadow (about 84 deg) has no information, the rest does.
      *g.node, [&] { return g.scans.size() >= 10 && g.no_info_bins < 120; }, 30s))
      << g.no_info_bins << " bins without information\n"
      << g.output();
  EXPECT_EQ(g.bins, 360U);
  EXPECT_GT(g.no_info_bins, 60U);
  ASSERT_TRUE(spinUntil(
      *g.node,
      [&] {
        const Status* s = g.status("scan_fusion: input /scan_rear_dead");
        return s != nullptr && s->level == kStale;
      },
      15s))
      << g.output();
  const Status* dead = g.status("scan_fusion: input /scan_rear_dead");
  EXPECT_NE(dead->message.find("missing"), std::string::npos) << dead->message;
  EXPECT_EQ(dead->values.at("age_s"), "never");
  const Status* out = g.status("scan_fusion: output /scan");
  ASSERT_NE(out, nullptr);
  EXPECT_NE(out->message.find("/scan_rear_dead"), std::string::npos) << out->message;
  EXPECT_EQ(out->values.at("missing_inputs"), "/scan_rear_dead");
  // Still flowing.
  const std::size_t before = g.scans.size();
  ASSERT_TRUE(spinUntil(
      *g.node, [&] { return g.scans.size() >= before + 5; }, 10s))
      << g.output();
}

}  // namespace
