// amr_costmap as a process, fed over DDS by the test (system clock, own domain): a small walled
// map on /map and the robot fixed by /tf_static (map -> odom -> base_footprint).
//  - global: the costmap is the map translated and inflated (costmap_2d's formula); a return on
//    /scan_points gives one /global_costmap/costmap_updates whose box covers the new obstacle and
//    its inflation and nothing else; bad input (NaN points, a cloud without z, a cloud in an
//    unknown frame, a map in another frame, a malformed map) is counted on /diagnostics and the
//    node keeps working; SIGINT ends it with 0.
//  - local: the 6 m window centred on the robot in odom, with the obstacle.
//  - bad parameters: exit code 2.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "costmap_probe.hpp"

namespace {

using namespace amr::test::costmap;
using amr::test::ChildProcess;

// A spinUntil side action: `send` at once, then at most every 200 ms.
template <class F>
auto every200ms(F send) {
  return [send = std::move(send), last = Clock::now() - 1s]() mutable {
    if (Clock::now() - last < 200ms) return;
    last = Clock::now();
    send();
  };
}

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

// Robot: map -> odom (0.5, 0), odom -> base_footprint (1.0, 2.0): (1.5, 2.0) in map.
constexpr double kOdomX = 0.5;
constexpr double kBaseX = 1.0;
constexpr double kBaseY = 2.0;
// A 5 m x 4 m map at 0.05 m, origin (0, 0), walls on the border cells.
constexpr std::uint32_t kW = 100;
constexpr std::uint32_t kH = 80;

// What the test publishes.
class Feeder {
 public:
  explicit Feeder(amr::Node& node) : node_(node) {
    tf_pub_ = node.createPublisher(amr::topics::kTfStatic);
    map_pub_ = node.createPublisher(amr::topics::kMap);
    cloud_pub_ = node.createPublisher(amr::topics::kScanPoints);
    scan_pub_ = node.createPublisher(amr::topics::kScan);
  }
  void sendTf() {
    amr::msg::TransformStamped t[2]{};
    t[0].header.stamp = amr::toTimeMsg(1);
    amr::dds::borrow(t[0].header.frame_id, map_);
    amr::dds::borrow(t[0].child_frame_id, odom_);
    t[0].transform.translation.x = kOdomX;
    t[0].transform.rotation.w = 1.0;
    t[1].header.stamp = amr::toTimeMsg(1);
    amr::dds::borrow(t[1].header.frame_id, odom_);
    amr::dds::borrow(t[1].child_frame_id, base_);
    t[1].transform.translation.x = kBaseX;
    t[1].transform.translation.y = kBaseY;
    t[1].transform.rotation.w = 1.0;
    amr::msg::TFMessage m{};
    amr::dds::borrow(m.transforms, t, 2);
    tf_pub_->publish(m);
  }
  void sendMap(const std::string& frame, std::size_t cells = kW * kH) {
    map_data_.assign(kW * kH, 0);
    for (std::uint32_t j = 0; j < kH; ++j)
      for (std::uint32_t i = 0; i < kW; ++i)
        if (i == 0 || j == 0 || i == kW - 1 || j == kH - 1) map_data_[j * kW + i] = 100;
    map_data_.resize(cells);
    map_frame_ = frame;
    amr::msg::OccupancyGrid m{};
    amr::dds::borrow(m.header.frame_id, map_frame_);
    m.info.resolution = 0.05F;
    m.info.width = kW;
    m.info.height = kH;
    m.info.origin.orientation.w = 1.0;
    amr::dds::borrow(m.data, map_data_);
    map_pub_->publish(m);
  }
  // Points relative to base_footprint, stamped now.
  void sendCloud(const std::vector<std::array<float, 3>>& points, const std::string& frame,
                 std::size_t fields = 3, std::int64_t stamp_ns = 0) {
    cloud_.set(points, stamp_ns != 0 ? stamp_ns : node_.nowNs(), frame, fields);
    cloud_pub_->publish(cloud_.cloud);
  }
  // scan fusion's /scan: 360 bins of 1 degree in base_footprint, every one +inf (nothing within
  // range_max) except `near_m` in the bins behind the robot.
  void sendFreeScan(std::int64_t stamp_ns, float near_m) {
    ranges_.assign(360, std::numeric_limits<float>::infinity());
    for (std::size_t i = 0; i < 10; ++i)
      ranges_[i] = near_m;  // angles -180 .. -170 degrees
    amr::msg::LaserScan s{};
    s.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(s.header.frame_id, base_);
    s.angle_increment = static_cast<float>(std::numbers::pi / 180.0);
    s.angle_min = static_cast<float>(-std::numbers::pi + std::numbers::pi / 360.0);
    s.angle_max = s.angle_min + 359.0F * s.angle_increment;
    s.range_min = 0.1F;
    s.range_max = 12.0F;
    amr::dds::borrow(s.ranges, ranges_);
    scan_pub_->publish(s);
  }

 private:
  amr::Node& node_;
  std::string map_ = "map", odom_ = "odom", base_ = "base_footprint", map_frame_;
  std::vector<std::int8_t> map_data_;
  std::vector<float> ranges_;
  CloudMessage cloud_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::TFMessage>> tf_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::OccupancyGrid>> map_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::PointCloud2>> cloud_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::LaserScan>> scan_pub_;
};

// costmap_2d's inflation for the Scout mini (inscribed 0.285 m), radius 0.55 m, scaling 3,
// translated to occupancy as Nav2 does: d cells from the nearest lethal cell.
int expectedOccupancy(double d_cells) {
  const double d_m = d_cells * 0.05;
  if (d_cells == 0.0) return 100;
  if (d_m <= 0.285) return 99;
  if (d_cells > 11.0) return 0;
  const auto cost = static_cast<int>(252.0 * std::exp(-3.0 * (d_m - 0.285)));
  return cost == 0 ? 0 : 1 + 97 * (cost - 1) / 251;
}

TEST(CostmapNode, GlobalUpdateBoxCoversTheNewObstacleOnly) {
  Probe probe("global_costmap");
  Feeder feed(*probe.node);
  ChildProcess node(bin("amr_costmap"), {"--name", "global_costmap", "--params-file",
                                         source("config/params/global_costmap.yaml"), "--param",
                                         "diagnostics_period_s:=0.2"});
  feed.sendTf();
  feed.sendMap("map");
  ASSERT_TRUE(probe.spinUntil([&] { return probe.global.fulls > 0; }, 20s)) << node.output();
  const Grid& g = probe.global;
  EXPECT_EQ(g.frame, "map");
  ASSERT_EQ(g.width, kW);
  ASSERT_EQ(g.height, kH);
  EXPECT_FLOAT_EQ(static_cast<float>(g.resolution), 0.05F);
  // Walls lethal, the inflation falling off along the row y = 40 as costmap_2d computes it.
  EXPECT_EQ(g.at(0, 40), 100);
  for (int i = 1; i <= 14; ++i)
    EXPECT_EQ(g.at(i, 40), expectedOccupancy(i)) << "cell " << i << " from the wall";
  EXPECT_EQ(g.at(50, 40), 0);

  // A return 1.025 m ahead of the robot: the centre of cell (50, 40).
  const std::int64_t ox = 50, oy = 40;
  ASSERT_TRUE(probe.spinUntil([&] { return !g.updates.empty(); }, 20s, every200ms([&] {
                                feed.sendCloud({{1.025F, 0.025F, 0.2F}}, "base_footprint");
                              })))
      << node.output();
  const Update& u = g.updates.front();
  EXPECT_EQ(u.frame, "map");
  ASSERT_TRUE(u.covers(ox, oy));
  EXPECT_EQ(u.at(ox, oy), 100);
  // The obstacle cell and its inflation (11 cells each side), not the map.
  EXPECT_EQ(u.x, 39);
  EXPECT_EQ(u.y, 29);
  EXPECT_EQ(u.width, 23U);
  EXPECT_EQ(u.height, 23U);
  for (std::int64_t d = 1; d <= 12; ++d)
    EXPECT_EQ(g.at(ox + d, oy), expectedOccupancy(static_cast<double>(d))) << d;
  EXPECT_EQ(g.fulls, 1U) << "no whole costmap for an obstacle";

  // Bad input: NaN points, a cloud without z, a cloud in an unknown frame, a map in odom, a map
  // with too few cells.
  // The cloud reader keeps 2 samples (best effort): send one bad cloud at a time, in turn, until
  // each was counted.
  const float nan = NAN;
  const std::string obs = "obstacle layer /scan_points";
  const std::string stat = "static layer /map";
  int turn = 0;
  auto last = Clock::now() - 1s;
  const auto sendBadClouds = [&] {
    if (Clock::now() - last < 100ms) return;
    last = Clock::now();
    switch (turn++ % 3) {
      case 0:
        feed.sendCloud({{nan, 0.0F, 0.2F}, {1.025F, 0.025F, 0.2F}}, "base_footprint");
        break;
      case 1:
        feed.sendCloud({{1.0F, 1.0F, 0.2F}}, "base_footprint", 2);
        break;
      default:
        feed.sendCloud({{1.0F, 1.0F, 0.2F}}, "nowhere");
    }
  };
  feed.sendMap("odom");
  ASSERT_TRUE(
      probe.spinUntil([&] { return probe.counter(stat, "rejected") >= 1; }, 20s, sendBadClouds))
      << node.output();
  feed.sendMap("map", kW * kH - 7);
  ASSERT_TRUE(probe.spinUntil(
      [&] {
        return probe.counter(obs, "points_non_finite") >= 1 &&
               probe.counter(obs, "dropped_malformed") >= 1 &&
               probe.counter(obs, "tf_dropped") >= 1 && probe.counter(stat, "rejected") >= 2;
      },
      20s, sendBadClouds))
      << node.output();
  const Status obs_status = probe.statuses[obs];
  EXPECT_EQ(obs_status.level, 1) << obs_status.message;  // WARN
  EXPECT_NE(obs_status.values.at("last_malformed").find("no_xyz_float32"), std::string::npos);
  EXPECT_NE(obs_status.values.at("last_tf_drop").find("nowhere"), std::string::npos);
  EXPECT_NE(probe.statuses[stat].values.at("last_rejection").find("invalid"), std::string::npos);
  EXPECT_EQ(probe.counter(stat, "accepted"), 1);
  ASSERT_FALSE(node.wait(0ms).has_value()) << node.output();

  // Still working: a second obstacle 0.5 m to the left gives a second small update.
  const std::size_t before = g.updates.size();
  ASSERT_TRUE(probe.spinUntil([&] { return g.updates.size() > before && g.at(50, 50) == 100; }, 20s,
                              every200ms([&] {
                                feed.sendCloud({{1.025F, 0.525F, 0.2F}}, "base_footprint");
                              })))
      << node.output();
  EXPECT_LT(g.updates.back().width * g.updates.back().height, kW * kH / 4);
  EXPECT_EQ(g.at(ox, oy), 100) << "the first obstacle stays";
  EXPECT_EQ(g.fulls, 1U);

  node.signal(SIGINT);
  EXPECT_EQ(node.wait(10s), 0) << node.output();
}

// The latched costmap alone must bring a late subscriber (a planner after a restart) up to date:
// after updates, the whole costmap goes out again every full_costmap_period_s, and only then.
TEST(CostmapNode, UpdatedCostmapRepublishedWholeForLateSubscribers) {
  Probe probe("global_costmap");
  Feeder feed(*probe.node);
  ChildProcess node(bin("amr_costmap"), {"--name", "global_costmap", "--params-file",
                                         source("config/params/global_costmap.yaml"), "--param",
                                         "full_costmap_period_s:=0.5"});
  feed.sendTf();
  feed.sendMap("map");
  const Grid& g = probe.global;
  ASSERT_TRUE(probe.spinUntil([&] { return g.fulls > 0; }, 20s)) << node.output();
  // Nothing changed since the map: no second whole costmap.
  amr::test::spinFor(*probe.node, 1200ms);
  EXPECT_EQ(g.fulls, 1U);
  ASSERT_EQ(g.at(50, 40), 0);
  ASSERT_TRUE(probe.spinUntil([&] { return !g.updates.empty(); }, 20s, every200ms([&] {
                                feed.sendCloud({{1.025F, 0.025F, 0.2F}}, "base_footprint");
                              })))
      << node.output();
  // A late subscriber of the whole costmap alone sees the obstacle.
  struct Late {
    std::size_t fulls = 0;
    std::int8_t obstacle_cell = -2;
  } late;
  const auto late_node = [] {
    amr::NodeOptions o;
    o.name = amr::test::unique("late_planner");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    return std::make_unique<amr::Node>(o);
  }();
  const auto late_sub = late_node->createSubscription(
      amr::topics::kGlobalCostmap, [&late](const amr::msg::OccupancyGrid& m, const auto&) {
        ++late.fulls;
        late.obstacle_cell = amr::dds::view(m.data)[40 * kW + 50];
      });
  ASSERT_TRUE(amr::test::spinUntil(
      {probe.node.get(), late_node.get()}, [&] { return late.obstacle_cell == 100; }, 5s))
      << "late subscriber: " << late.fulls << " costmaps, cell " << int{late.obstacle_cell};
  EXPECT_TRUE(probe.spinUntil([&] { return g.fulls >= 2; }, 2s)) << "the republished costmap";
  // Quiet again: no more whole costmaps.
  amr::test::spinFor(*probe.node, 600ms);
  const std::size_t fulls = g.fulls;
  amr::test::spinFor(*probe.node, 1200ms);
  EXPECT_EQ(g.fulls, fulls) << "a whole costmap without updates since the last";
  ASSERT_TRUE(probe.spinUntil(
      [&] { return probe.counter("output /global_costmap/costmap", "full_republished") >= 1; }, 5s))
      << node.output();
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(10s), 0) << node.output();
}

TEST(CostmapNode, LocalWindowCentredOnTheRobotInOdom) {
  Probe probe("local_costmap");
  Feeder feed(*probe.node);
  ChildProcess node(bin("amr_costmap"), {"--name", "local_costmap", "--params-file",
                                         source("config/params/local_costmap.yaml")});
  feed.sendTf();
  // A return 1.025 m ahead and 0.525 m left of the robot: odom (2.025, 2.525).
  const Grid& g = probe.local;
  ASSERT_TRUE(probe.spinUntil(
      [&] {
        return g.fulls > 0 && g.width == 120 && g.height == 120 &&
               g.at(g.cellX(2.025), g.cellY(2.525)) == 100;
      },
      20s, every200ms([&] {
        feed.sendCloud({{1.025F, 0.525F, 0.2F}}, "base_footprint");
      })))
      << node.output();
  EXPECT_EQ(g.frame, "odom");
  // Centred on the robot at odom (1.0, 2.0), on the lattice of whole cells.
  EXPECT_NEAR(g.origin_x, kBaseX - 3.0, 1e-9);
  EXPECT_NEAR(g.origin_y, kBaseY - 3.0, 1e-9);
  EXPECT_EQ(g.cellX(2.025), 80);
  EXPECT_EQ(g.cellY(2.525), 70);
  EXPECT_EQ(g.at(80 + 3, 70), expectedOccupancy(3.0));
  EXPECT_EQ(g.at(10, 10), 0);
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(10s), 0) << node.output();
}

// /scan_points holds returns only: an object that left open space is cleared by the +inf bins of
// the /scan of the same stamp, and only by those (a scan of another stamp is not paired).
TEST(CostmapNode, FreeScanBinsClearWithTheCloudOfTheirStamp) {
  Probe probe("local_costmap");
  Feeder feed(*probe.node);
  ChildProcess node(bin("amr_costmap"), {"--name", "local_costmap", "--params-file",
                                         source("config/params/local_costmap.yaml"), "--param",
                                         "diagnostics_period_s:=0.2"});
  feed.sendTf();
  const Grid& g = probe.local;
  // An object 1.025 m ahead and 0.525 m left: odom (2.025, 2.525), cell (80, 70).
  const auto marked = [&] { return g.fulls > 0 && g.width == 120 && g.at(80, 70) == 100; };
  ASSERT_TRUE(probe.spinUntil(marked, 20s, every200ms([&] {
                                feed.sendCloud({{1.025F, 0.525F, 0.2F}}, "base_footprint");
                              })))
      << node.output();
  // The object has gone; the only return is 1 m behind the robot. With a scan of another stamp
  // (its cloud 1 ms later) nothing clears the object's cell: the ray to the return points away.
  const std::string obs = "obstacle layer /scan_points";
  std::int64_t stamp = 0;
  ASSERT_TRUE(probe.spinUntil(
      [&] { return probe.counter(obs, "clouds_without_free_space") >= 3; }, 20s, every200ms([&] {
        stamp = probe.node->nowNs();
        feed.sendFreeScan(stamp, 1.0F);
        feed.sendCloud({{-1.025F, -0.025F, 0.2F}}, "base_footprint", 3, stamp + 1'000'000);
      })))
      << node.output();
  EXPECT_EQ(g.at(80, 70), 100) << "an unpaired scan must not clear";
  EXPECT_EQ(g.at(g.cellX(kBaseX - 1.025), g.cellY(kBaseY - 0.025)), 100);
  // The scan of the cloud's stamp: its +inf bins clear the object's cell.
  ASSERT_TRUE(
      probe.spinUntil([&] { return g.at(80, 70) == 0; }, 20s, every200ms([&] {
                        stamp = probe.node->nowNs();
                        feed.sendFreeScan(stamp, 1.0F);
                        feed.sendCloud({{-1.025F, -0.025F, 0.2F}}, "base_footprint", 3, stamp);
                      })))
      << node.output();
  EXPECT_EQ(g.at(g.cellX(kBaseX - 1.025), g.cellY(kBaseY - 0.025)), 100) << "the return stays";
  ASSERT_TRUE(
      probe.spinUntil([&] { return probe.counter(obs, "clouds_with_free_space") >= 1; }, 10s))
      << node.output();
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(10s), 0) << node.output();
}

// The navigator's clear_costmap recovery: local_costmap/clear forgets the obstacle marks at
// once, without a cloud; the next cloud marks again.
TEST(CostmapNode, LocalClearForgetsTheObstacleMarks) {
  Probe probe("local_costmap");
  Feeder feed(*probe.node);
  ChildProcess node(bin("amr_costmap"), {"--name", "local_costmap", "--params-file",
                                         source("config/params/local_costmap.yaml"), "--param",
                                         "diagnostics_period_s:=0.2"});
  feed.sendTf();
  const Grid& g = probe.local;
  const auto marked = [&] { return g.fulls > 0 && g.width == 120 && g.at(80, 70) == 100; };
  const auto sendObstacle = every200ms([&] {
    feed.sendCloud({{1.025F, 0.525F, 0.2F}}, "base_footprint");
  });
  ASSERT_TRUE(probe.spinUntil(marked, 20s, sendObstacle)) << node.output();
  const auto clear_pub = probe.node->createPublisher(amr::topics::kLocalCostmapClear);
  const std::string requester = "test";
  amr::msg::ClearCostmap clear{};
  amr::dds::borrow(clear.requester, requester);
  ASSERT_TRUE(probe.spinUntil([&] { return g.at(80, 70) == 0; }, 20s,
                              every200ms([&] { clear_pub->publish(clear); })))
      << node.output();
  EXPECT_EQ(g.at(g.cellX(2.025) + 3, g.cellY(2.525)), 0) << "its inflation went too";
  ASSERT_TRUE(probe.spinUntil(
      [&] { return probe.counter("obstacle layer /scan_points", "clears") >= 1; }, 10s))
      << node.output();
  ASSERT_TRUE(probe.spinUntil(marked, 20s, sendObstacle)) << "marks again: " << node.output();
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(10s), 0) << node.output();
}

TEST(CostmapNode, BadParametersExitWithTwo) {
  const std::vector<std::vector<std::string>> cases = {
      {"--param", "no_such_key:=1"},
      {"--param", "resolution_m:=fine"},
      {"--param", "inflation_layer.inflation_radius_m:=-1.0"},
      {"--param", "footprint:=[0.3, 0.2, -0.3]"},
      {"--param", "rolling_window:=true"},  // with the static layer on
      {"--param", "robot_description_file:=/no/such.urdf"},
      {"--param", "instance:=middle"},
  };
  for (const auto& args : cases) {
    const auto r = amr::test::runCommand(bin("amr_costmap"), args, 20s);
    EXPECT_EQ(r.code, 2) << args[1] << "\n" << r.output;
    EXPECT_FALSE(r.output.empty()) << args[1];
  }
}

}  // namespace
