// amr_scan_fusion as a process: amr_simulator (a few times real time, cameras off) and
// amr_robot_state_publisher feed it; /scan arrives in base_footprint, 360 degrees, once per
// revolution. Then one lidar is dead (its topic remapped to one nobody publishes): /scan keeps
// flowing from the other and /diagnostics names the missing input. Then odom -> base_footprint
// starts late (the simulator's odom tf off, the test relays /odom to /tf after a while): no /scan
// meanwhile, the scans held by the node's tf filters, then merged once the transforms arrive.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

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

using amr::test::spinUntil;

using Status = amr::test::DiagnosticCopy;

struct GraphOptions {
  std::vector<std::string> sim_args;
  std::string rate = "3";    // the simulator's real-time factor
  bool start_fusion = true;  // false: startFusion() later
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
  std::vector<std::string> fusion_args;

  explicit Graph(const std::vector<std::string>& extra_fusion_args, const GraphOptions& opt = {}) {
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
          amr::test::forEachStatus(
              a, "", [this](const std::string& name, Status s) { statuses[name] = std::move(s); });
        });
    std::vector<std::string> sim_args{
        "--name",        "simulator",
        "--params-file", source("config/params/sim.yaml"),
        "--param",       "camera.enabled:=false",
        "--param",       "scenario_file:=config/scenarios/low_obstacle.yaml",
        "--rate",        opt.rate};
    sim_args.insert(sim_args.end(), opt.sim_args.begin(), opt.sim_args.end());
    sim = std::make_unique<ChildProcess>(bin("amr_simulator"), sim_args);
    rsp = std::make_unique<ChildProcess>(
        bin("amr_robot_state_publisher"),
        std::vector<std::string>{"--name", "robot_state_publisher", "--params-file",
                                 source("config/params/sim.yaml")});
    fusion_args = {"--name", "scan_fusion", "--params-file",
                   source("tests/scan_fusion/data/lidars_only.yaml")};
    fusion_args.insert(fusion_args.end(), extra_fusion_args.begin(), extra_fusion_args.end());
    if (opt.start_fusion) startFusion();
  }

  void startFusion() {
    fusion = std::make_unique<ChildProcess>(bin("amr_scan_fusion"), fusion_args);
  }

  std::string output() const {
    return "--- simulator\n" + sim->output() + "--- robot_state_publisher\n" + rsp->output() +
           "--- scan_fusion\n" + (fusion ? fusion->output() : std::string("not started\n"));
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

std::uint64_t count(const Status& s, const std::string& key) {
  const auto it = s.values.find(key);
  return it == s.values.end() ? 0 : std::stoull(it->second);
}

std::string describe(const Status& s) {
  std::string text = s.message;
  for (const char* key :
       {"tf_received", "tf_delivered", "tf_held", "tf_dropped", "tf_dropped_unreachable",
        "tf_dropped_timeout", "tf_dropped_too_old", "tf_dropped_queue_full",
        "tf_dropped_invalid_stamp", "tf_dropped_invalid_frame", "tf_dropped_out_of_order",
        "tf_dropped_cleared"}) {
    text += std::string(" ") + key + "=" + std::to_string(count(s, key));
  }
  return text;
}

// No odometry at all (the simulator's odom tf off, nobody else): every scan times out in the tf
// filter, and is merged without de-skew instead of dropped, so /scan (the collision monitor's
// input) keeps flowing; the inputs say so with a warning.
TEST(ScanFusionNode, WithoutOdometryScansAreMergedWithoutDeskewAndSaySo) {
  Graph g({}, {.sim_args = {"--param", "publish_odom_tf:=false"}});
  ASSERT_TRUE(spinUntil(
      *g.node, [&] { return g.scans.size() >= 10 && g.no_info_bins <= 3; }, 30s))
      << g.no_info_bins << " bins without information\n"
      << g.output();
  EXPECT_EQ(g.bins, 360U);
  ASSERT_TRUE(spinUntil(
      *g.node,
      [&] {
        const Status* s = g.status("scan_fusion: input /scan_front");
        return s != nullptr && count(*s, "merged_without_odometry") >= 5;
      },
      15s))
      << g.output();
  const Status* front = g.status("scan_fusion: input /scan_front");
  EXPECT_EQ(front->message, "no odometry: merged without de-skew");
  EXPECT_GE(count(*front, "tf_dropped_timeout") + count(*front, "tf_dropped_unreachable"),
            count(*front, "merged_without_odometry"));
  const Status* out = g.status("scan_fusion: output /scan");
  ASSERT_NE(out, nullptr);
  EXPECT_GT(count(*out, "no_motion"), 0U);
}

// With merge_without_odometry off, the same scans are dropped: no /scan without odometry.
TEST(ScanFusionNode, WithoutOdometryAndNoFallbackNothingIsMerged) {
  Graph g({"--param", "merge_without_odometry:=false"},
          {.sim_args = {"--param", "publish_odom_tf:=false"}});
  ASSERT_TRUE(spinUntil(
      *g.node,
      [&] {
        const Status* s = g.status("scan_fusion: input /scan_front");
        return s != nullptr && count(*s, "tf_dropped") >= 5;
      },
      30s))
      << g.output();
  EXPECT_TRUE(g.scans.empty()) << g.scans.size() << " scans\n" << g.output();
  EXPECT_EQ(count(*g.status("scan_fusion: input /scan_front"), "merged_without_odometry"), 0U);
}

// odom -> base_footprint on /tf starts late: the test relays the simulator's /odom (its odom tf
// off), first everything since it started, only after the fusion has held scans for a while.
TEST(ScanFusionNode, ScansAreHeldUntilOdometryReachesThemThenMerged) {
  Graph g(
      {"--param", "max_age_s:=8.0", "--param", "filter_timeout_s:=8.0", "--param",
       "filter_queue_size:=500"},
      // Clock from 100 s: a scan stamped 0 (the simulation's first revolution) is no time for tf.
      {.sim_args = {"--param", "publish_odom_tf:=false", "--param", "clock_start_s:=100.0"},
       .rate = "1",
       .start_fusion = false});
  amr::tf_ros::TransformBroadcaster tf(*g.node);
  std::vector<amr::tf::StampedTransform> history;
  bool relaying = false;
  std::int64_t clock_ns = 0;
  auto clock_sub = g.node->createSubscription(
      amr::topics::kClock, [&](const amr::msg::Clock& c, const amr::dds::SampleInfo&) {
        clock_ns = amr::toNanoseconds(c.clock);
      });
  auto odom_sub = g.node->createSubscription(
      amr::topics::kOdom, [&](const amr::msg::Odometry& m, const amr::dds::SampleInfo&) {
        amr::tf::StampedTransform t{std::string(amr::dds::view(m.header.frame_id)),
                                    std::string(amr::dds::view(m.child_frame_id)),
                                    amr::tf::TimePoint{amr::toNanoseconds(m.header.stamp)},
                                    {}};
        const auto& p = m.pose.pose;
        t.transform.translation = {p.position.x, p.position.y, p.position.z};
        t.transform.rotation =
            Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
        if (relaying) {
          tf.send(t);
        } else {
          history.push_back(std::move(t));
        }
      });
  // The relay has odometry from well before the fusion's first scan, so nothing it holds is
  // older than what the relay will send (no TooOld drop).
  ASSERT_TRUE(spinUntil(
      *g.node,
      [&] {
        return history.size() >= 2 &&
               history.back().stamp - history.front().stamp > std::chrono::milliseconds(500);
      },
      30s))
      << g.output();
  g.startFusion();

  const std::vector<std::string> inputs{"scan_fusion: input /scan_front",
                                        "scan_fusion: input /scan_rear"};
  const auto allHolding = [&] {
    for (const auto& name : inputs) {
      const Status* s = g.status(name);
      if (s == nullptr || count(*s, "tf_received") < 3) return false;
    }
    return true;
  };
  ASSERT_TRUE(spinUntil(*g.node, allHolding, 30s)) << g.output();
  // Held, not dropped: the timeout (8 s) has not passed; nothing merged, no /scan.
  std::map<std::string, std::uint64_t> held_before;
  for (const auto& name : inputs) {
    const Status& s = *g.status(name);
    EXPECT_EQ(count(s, "tf_delivered"), 0U) << name << ": " << describe(s);
    EXPECT_EQ(count(s, "tf_dropped"), 0U) << name << ": " << describe(s);
    EXPECT_EQ(count(s, "tf_held"), count(s, "tf_received")) << name << ": " << describe(s);
    EXPECT_EQ(s.values.at("received"), "0") << name;  // the merger has seen none
    EXPECT_NE(s.message.find("held for transforms"), std::string::npos) << s.message;
    held_before[name] = count(s, "tf_held");
  }
  EXPECT_TRUE(g.scans.empty()) << g.scans.size() << " /scan before any odometry";

  const std::int64_t relay_start_ns = clock_ns;
  ASSERT_GT(relay_start_ns, 0);
  relaying = true;
  for (std::size_t i = 0; i < history.size(); i += 50) {
    const std::size_t n = std::min<std::size_t>(50, history.size() - i);
    ASSERT_TRUE(tf.send(std::span<const amr::tf::StampedTransform>(history.data() + i, n)));
  }

  // The held scans are delivered (the first /scan is from before the relay started) and /scan
  // keeps flowing.
  const auto delivered = [&] {
    if (g.scans.size() < 10) return false;
    for (const auto& name : inputs) {
      const Status* s = g.status(name);
      if (s == nullptr || count(*s, "tf_delivered") < held_before[name] || s->level != kOk)
        return false;
    }
    return true;
  };
  ASSERT_TRUE(spinUntil(*g.node, delivered, 40s)) << g.scans.size() << " /scan\n" << g.output();
  EXPECT_LT(amr::toNanoseconds(g.scans.front().header.stamp), relay_start_ns);
  for (const auto& name : inputs) {
    const Status& s = *g.status(name);
    EXPECT_EQ(count(s, "tf_dropped"), 0U) << name << ": " << describe(s);
    EXPECT_EQ(count(s, "tf_received"), count(s, "tf_delivered") + count(s, "tf_held"))
        << name << ": " << describe(s);
    EXPECT_GE(count(s, "received"), held_before[name]) << name;  // reached the merger
  }
  const Status* out = g.status("scan_fusion: output /scan");
  ASSERT_NE(out, nullptr);
  // Odometry covered every output stamp, or came within max_extrapolation_s of it.
  EXPECT_EQ(out->values.at("motion_clamped"), "0");
  EXPECT_EQ(out->values.at("no_motion"), "0");
}

// Bad input into the running node (the test is every publisher, on the wall clock): NaN
// ranges, an empty scan, a scan in another frame, a depth image whose CameraInfo does not fit
// it. Each is dropped or counted on /diagnostics, and a good scan after them is still merged.
TEST(ScanFusionNode, BadInputIsDroppedAndCountedAndTheNodeKeepsRunning) {
  amr::NodeOptions o;
  o.name = amr::test::unique("scan_fusion_bad_input");
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  amr::Node node(o);
  std::map<std::string, Status> statuses;
  std::size_t scans = 0;
  auto diag_sub = node.createSubscription(
      amr::topics::kDiagnostics,
      [&](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
        for (const auto& st : amr::dds::view(a.status)) {
          Status x;
          x.level = st.level;
          x.message = std::string(amr::dds::view(st.message));
          for (const auto& kv : amr::dds::view(st.values))
            x.values[std::string(amr::dds::view(kv.key))] = std::string(amr::dds::view(kv.value));
          statuses[std::string(amr::dds::view(st.name))] = x;
        }
      });
  auto scan_sub = node.createSubscription(
      amr::topics::kScan,
      [&](const amr::msg::LaserScan&, const amr::dds::SampleInfo&) { ++scans; });
  auto scan_pub = node.createPublisher(amr::topics::kScanFront);
  auto image_pub = node.createPublisher(amr::topics::kDepthFront);
  auto info_pub = node.createPublisher(amr::topics::kDepthFrontInfo);
  amr::tf_ros::TransformBroadcaster tf(node);
  ChildProcess rsp(bin("amr_robot_state_publisher"),
                   {"--name", "robot_state_publisher", "--params-file",
                    source("config/params/sim.yaml"), "--param", "use_sim_time:=false"});
  ChildProcess fusion(bin("amr_scan_fusion"),
                      {"--name", "scan_fusion", "--param", "scan_topics:=[scan_front]", "--param",
                       "lidar_frames:=[lidar_front]", "--param",
                       "depth_topics:=[camera_front/depth/image_rect_raw]", "--param",
                       "camera_info_topics:=[camera_front/depth/camera_info]", "--param",
                       "camera_frames:=[camera_front_depth_optical_frame]", "--param",
                       "diagnostics_period_s:=0.2"});
  const auto output = [&] { return "--- rsp\n" + rsp.output() + "--- fusion\n" + fusion.output(); };

  std::vector<float> ranges(360, 2.0f);
  std::string frame = "lidar_front";
  // A scan stamped `age` ago, 360 rays over 0.1 s, and odom -> base_footprint (identity) around
  // it on /tf so the tf filter lets it through.
  auto publishScan = [&](std::vector<float> r, const std::string& f) {
    const std::int64_t now = node.nowNs();
    const std::int64_t stamp = now - 150'000'000;
    for (const std::int64_t t : {stamp - 50'000'000, now}) {
      amr::tf::StampedTransform odom{"odom", "base_footprint", amr::tf::TimePoint(t),
                                     amr::geometry::Transform3::identity()};
      tf.send(odom);
    }
    amr::msg::LaserScan m{};
    m.header.stamp = amr::toTimeMsg(stamp);
    amr::dds::borrow(m.header.frame_id, f);
    m.angle_min = -3.14159274f;
    m.angle_max = 3.14159274f;
    m.angle_increment = r.empty() ? 0.0f : 6.28318548f / static_cast<float>(r.size());
    m.time_increment = r.empty() ? 0.0f : 0.1f / static_cast<float>(r.size());
    m.scan_time = 0.1f;
    m.range_min = 0.15f;
    m.range_max = 12.0f;
    amr::dds::borrow(m.ranges, r);
    scan_pub->publish(m);
  };
  const auto input = [&]() -> const Status* {
    const auto it = statuses.find("scan_fusion: input /scan_front");
    return it == statuses.end() ? nullptr : &it->second;
  };
  // A good scan is merged once the mounts (/tf_static) are in.
  ASSERT_TRUE(spinUntil(
      node,
      [&] {
        publishScan(ranges, frame);
        node.spinOnce(100ms);
        return scans > 0;
      },
      30s))
      << output();
  const std::size_t good = scans;

  // All NaN: about 270 rays counted rays_nan, the rest fall in the chassis shadow (rays_blocked).
  std::vector<float> nan_ranges(360, std::numeric_limits<float>::quiet_NaN());
  publishScan(nan_ranges, frame);
  node.spinOnce(100ms);
  publishScan({}, frame);  // empty
  node.spinOnce(100ms);
  publishScan(ranges, "lidar_rear");  // another sensor's frame on this topic
  // A 160x120 CameraInfo, then an 80x60 image that it does not describe.
  amr::msg::CameraInfo info{};
  info.header.stamp = amr::toTimeMsg(node.nowNs());
  const std::string optical = "camera_front_depth_optical_frame";
  amr::dds::borrow(info.header.frame_id, optical);
  info.width = 160;
  info.height = 120;
  info.k[0] = 100.0;
  info.k[2] = 80.0;
  info.k[4] = 100.0;
  info.k[5] = 60.0;
  info.k[8] = 1.0;
  std::vector<std::uint8_t> pixels(80 * 60 * 2, 0x10);
  const std::string encoding = "16UC1";
  for (int i = 0; i < 3; ++i) {
    info_pub->publish(info);
    node.spinOnce(50ms);
    amr::msg::Image image{};
    image.header.stamp = amr::toTimeMsg(node.nowNs() - 100'000'000);
    amr::dds::borrow(image.header.frame_id, optical);
    image.width = 80;
    image.height = 60;
    amr::dds::borrow(image.encoding, encoding);
    image.step = 160;
    amr::dds::borrow(image.data, pixels);
    image_pub->publish(image);
    publishScan(ranges, frame);  // keeps the tf filter fed and the merges going
    node.spinOnce(100ms);
  }
  ASSERT_TRUE(spinUntil(
      node,
      [&] {
        const Status* in = input();
        const auto cam = statuses.find("scan_fusion: input /camera_front/depth/image_rect_raw");
        return in != nullptr && count(*in, "rays_nan") >= 200 && count(*in, "dropped_empty") >= 1 &&
               count(*in, "dropped_wrong_frame") >= 1 && cam != statuses.end() &&
               count(cam->second, "dropped_camera_info_mismatch") >= 1;
      },
      15s))
      <<
      [&] {
        std::string text;
        for (const auto& [name, st] : statuses) {
          text += name + ": " + st.message;
          for (const auto& [k, v] : st.values)
            text += " " + k + "=" + v;
          text += "\n";
        }
        return text;
      }()
      << output();
  // Still running and still merging good scans.
  ASSERT_TRUE(spinUntil(
      node,
      [&] {
        publishScan(ranges, frame);
        node.spinOnce(100ms);
        return scans >= good + 3;
      },
      15s))
      << output();
  EXPECT_FALSE(fusion.wait(0ms).has_value()) << output();
}

}  // namespace
