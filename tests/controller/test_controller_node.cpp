// amr_controller as a process, fed over DDS by the test (wall clock, own domain). The test
// publishes a static tf map -> odom (offset) -> base_footprint, /odometry/filtered at a robot it
// integrates from /cmd_vel every 20 ms (a kinematic robot), clouds on /scan_points (in odom), and
// a straight /plan in map ahead of the robot:
//  - /cmd_vel drives along the path (vx > 0, vy and wz near 0, vx <= max_speed_mps), status
//    FOLLOWING with the local goal on the path, local_goal_distance_m ahead;
//  - a point in the stop zone in front: /cmd_vel zero, the status says the monitor stopped it
//    (collision_ahead); the field's repulsion and approach-speed limit are off (dapf.eta_x 0,
//    approach_time_s 0), so only the monitor stops it;
//  - no cloud for longer than monitor.max_age_s: zero, stale_data;
//  - an empty /plan: zero, NO_PATH;
//  - the footprint: from the URDF by default; a longer polygon parameter makes the monitor stop
//    for a point ahead that the URDF's footprint passes;
//  - obstacle_source:=costmap: the lethal cells of /local_costmap/costmap (in odom, in map
//    through tf, or of a grid whose origin is turned) stop the robot, inscribed cells (99) do
//    not;
//  - cycle_on_points: at rate_hz 1 every cloud still makes a cycle (its stamp in the status);
//  - bad parameters (unknown key, algorithm:=foo): exit code 2;
//  - map -> odom changed while the plan stays: the path moves with it (local goal, then robot);
//  - controller/enable (the navigator's switch; the tests above never send one: /plan alone
//    decides): enabled=false sends one zero and then nothing on /cmd_vel while controller/status
//    goes on ("disabled"), whatever /plan brings; enabled=true drives again; a new goal_id
//    restarts the controller (a goal_reached of the earlier goal does not leak) and the goal's
//    tolerances replace the node's.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using Clock = std::chrono::steady_clock;
using C = amr::msg::ControllerStatusConstants;

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

constexpr double kMapToOdomX = 0.5, kMapToOdomY = 0.2;  // map -> odom: a translation
constexpr double kMaxSpeed = 0.5;                       // the node's max_speed_mps
constexpr double kLocalGoalDistance = 1.5;              // the node's local_goal_distance_m
constexpr double kFrontM = 0.371;                       // the footprint's front edge

struct Status {
  std::uint8_t status = 255;
  std::string status_name, monitor_reason, algorithm;
  std::uint8_t monitor_state = 255;
  double local_goal_x = NAN, local_goal_y = NAN, distance_remaining_m = NAN;
  double cmd_vx = NAN;
  double clearance_m = NAN;
  std::int64_t points_stamp_ns = -1;
};

using Diag = amr::test::DiagnosticCopy;

class Rig {
 public:
  Rig() {
    amr::NodeOptions o;
    o.name = amr::test::unique("controller_probe");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<amr::Node>(o);
    tf_static_pub_ = node->createPublisher(amr::topics::kTfStatic);
    odom_pub_ = node->createPublisher(amr::topics::kOdometryFiltered);
    plan_pub_ = node->createPublisher(amr::topics::kPlan);
    cloud_pub_ = node->createPublisher(amr::topics::kScanPoints);
    costmap_pub_ = node->createPublisher(amr::topics::kLocalCostmap);
    enable_pub_ = node->createPublisher(amr::topics::kControllerEnable);
    cmd_sub_ = node->createSubscription(
        amr::topics::kCmdVel, [this](const amr::msg::Twist& m, const amr::dds::SampleInfo&) {
          cmd = m;
          ++cmds;
        });
    status_sub_ = node->createSubscription(
        amr::topics::kControllerStatus,
        [this](const amr::msg::ControllerStatus& m, const amr::dds::SampleInfo&) {
          Status s;
          s.status = m.status;
          s.status_name = std::string(amr::dds::view(m.status_name));
          s.monitor_reason = std::string(amr::dds::view(m.monitor_reason));
          s.algorithm = std::string(amr::dds::view(m.algorithm));
          s.monitor_state = m.monitor_state;
          s.local_goal_x = m.local_goal.x;
          s.local_goal_y = m.local_goal.y;
          s.distance_remaining_m = m.distance_remaining_m;
          s.cmd_vx = m.cmd_vel.linear.x;
          s.clearance_m = m.clearance_m;
          s.points_stamp_ns = amr::toNanoseconds(m.points_stamp);
          points_stamps.insert(s.points_stamp_ns);
          status = s;
          ++statuses;
        });
    diag_sub_ = node->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          amr::test::forEachStatus(a, "controller: ", [this](const std::string& task, Diag d) {
            diags[task] = std::move(d);
          });
        });
  }

  // `costmap`: the node reads /local_costmap/costmap instead of /scan_points.
  bool matched(bool costmap = false) const {
    return tf_static_pub_->matchedCount() > 0 && odom_pub_->matchedCount() > 0 &&
           plan_pub_->matchedCount() > 0 &&
           (costmap ? costmap_pub_->matchedCount() : cloud_pub_->matchedCount()) > 0 &&
           cmd_sub_->publisherCount() > 0 && status_sub_->publisherCount() > 0;
  }

  // `map_to_odom_dy`: map -> odom moved sideways by this (a localizer's correction).
  void sendStaticTf(double map_to_odom_dy = 0.0) {
    std::array<amr::msg::TransformStamped, 2> t{};
    t[0].header.stamp = node->now();
    amr::dds::borrow(t[0].header.frame_id, map_);
    amr::dds::borrow(t[0].child_frame_id, odom_);
    t[0].transform.translation.x = kMapToOdomX;
    t[0].transform.translation.y = kMapToOdomY + map_to_odom_dy;
    t[0].transform.rotation.w = 1.0;
    t[1].header.stamp = node->now();
    amr::dds::borrow(t[1].header.frame_id, odom_);
    amr::dds::borrow(t[1].child_frame_id, base_);
    t[1].transform.rotation.w = 1.0;
    amr::msg::TFMessage m{};
    amr::dds::borrow(m.transforms, t.data(), t.size());
    tf_static_pub_->publish(m);
  }

  // controller/enable as amr_navigator sends it (latched).
  void sendEnable(bool enabled, const std::string& goal_id, double xy_tolerance_m = 0.0,
                  double yaw_tolerance_rad = 0.0) {
    goal_id_ = goal_id;
    amr::msg::ControllerEnable m{};
    m.header.stamp = node->now();
    m.enabled = enabled;
    amr::dds::borrow(m.goal_id, goal_id_);
    m.xy_goal_tolerance_m = xy_tolerance_m;
    m.yaw_goal_tolerance_rad = yaw_tolerance_rad;
    enable_pub_->publish(m);
  }
  bool enableMatched() const { return enable_pub_->matchedCount() > 0; }

  // A straight path in `frame` (map) from the robot's start (odom origin) along +x, `length_m`
  // long (a multiple of 0.1 m); empty: none.
  void sendPlan(bool empty, const std::string& frame = "map", double length_m = 10.0) {
    plan_frame_ = frame;
    poses_.clear();
    if (!empty) {
      const int n = static_cast<int>(std::lround(length_m / 0.1));
      for (int i = 0; i <= n; ++i) {
        amr::msg::PoseStamped p{};
        amr::dds::borrow(p.header.frame_id, plan_frame_);
        p.pose.position.x = kMapToOdomX + 0.1 * i;
        p.pose.position.y = kMapToOdomY;
        p.pose.orientation.w = 1.0;
        poses_.push_back(p);
      }
    }
    amr::msg::Path m{};
    m.header.stamp = node->now();
    amr::dds::borrow(m.header.frame_id, plan_frame_);
    amr::dds::borrow(m.poses, poses_.data(), poses_.size());
    plan_pub_->publish(m);
  }

  // Points in odom, x y z float32.
  void sendCloud(const std::vector<std::array<float, 3>>& points) {
    bytes_.resize(points.size() * 12);
    if (!points.empty()) std::memcpy(bytes_.data(), points.data(), bytes_.size());
    fields_.assign(3, amr::msg::PointField{});
    for (std::size_t i = 0; i < 3; ++i) {
      amr::dds::borrow(fields_[i].name, names_[i]);
      fields_[i].offset = static_cast<std::uint32_t>(4 * i);
      fields_[i].datatype = amr::msg::PointFieldConstants::FLOAT32;
      fields_[i].count = 1;
    }
    amr::msg::PointCloud2 m{};
    m.header.stamp = node->now();
    amr::dds::borrow(m.header.frame_id, odom_);
    m.height = 1;
    m.width = static_cast<std::uint32_t>(points.size());
    amr::dds::borrow(m.fields, fields_.data(), fields_.size());
    m.point_step = 12;
    m.row_step = static_cast<std::uint32_t>(bytes_.size());
    amr::dds::borrow(m.data, bytes_);
    m.is_dense = true;
    cloud_pub_->publish(m);
    cloud_stamps.insert(amr::toNanoseconds(m.header.stamp));
  }

  // A 2 m x 2 m local costmap at 0.05 m around the robot in `costmap_frame` (odom, or map: the
  // map -> odom offset added), free but for one cell of `costmap_value` whose centre is
  // `ahead_m` in front of the robot's centre (none when ahead_m is 0). `costmap_turned`: the
  // grid's origin is turned by 90 degrees (its x axis along the frame's y).
  void sendCostmap() {
    constexpr int kCells = 40;
    constexpr double kRes = 0.05;
    const bool in_map = costmap_frame == "map";
    // Cell (20, 20)'s centre is 20.5 cells along the grid's x and y from the origin.
    const double cx = (in_map ? kMapToOdomX : 0.0) + x + ahead_m;
    const double cy = (in_map ? kMapToOdomY : 0.0) + y;
    const double ox = costmap_turned ? cx + 20.5 * kRes : cx - 20.5 * kRes;
    const double oy = cy - 20.5 * kRes;
    grid_.assign(kCells * kCells, 0);
    if (ahead_m > 0.0) grid_[20 * kCells + 20] = costmap_value;
    amr::msg::OccupancyGrid m{};
    m.header.stamp = node->now();
    amr::dds::borrow(m.header.frame_id, costmap_frame);
    m.info.resolution = static_cast<float>(kRes);
    m.info.width = kCells;
    m.info.height = kCells;
    m.info.origin.position.x = ox;
    m.info.origin.position.y = oy;
    m.info.origin.orientation.z = costmap_turned ? std::sqrt(0.5) : 0.0;
    m.info.origin.orientation.w = costmap_turned ? std::sqrt(0.5) : 1.0;
    amr::dds::borrow(m.data, grid_);
    costmap_pub_->publish(m);
    cloud_stamps.insert(amr::toNanoseconds(m.header.stamp));
  }

  // One 20 ms step of the kinematic robot under the last /cmd_vel, then its odometry; a cloud
  // (the obstacle point, if any, `ahead_m` in front of the robot's centre, and a point 4 m
  // behind it) every 100 ms while clouds are on.
  void step() {
    const double dt = 0.02;
    const double vx = cmd.linear.x, vy = cmd.linear.y, wz = cmd.angular.z;
    x += dt * (std::cos(yaw) * vx - std::sin(yaw) * vy);
    y += dt * (std::sin(yaw) * vx + std::cos(yaw) * vy);
    yaw += dt * wz;
    amr::msg::Odometry o{};
    o.header.stamp = node->now();
    amr::dds::borrow(o.header.frame_id, odom_);
    amr::dds::borrow(o.child_frame_id, base_);
    o.pose.pose.position.x = x;
    o.pose.pose.position.y = y;
    o.pose.pose.orientation.z = std::sin(yaw / 2.0);
    o.pose.pose.orientation.w = std::cos(yaw / 2.0);
    o.twist.twist = cmd;
    odom_pub_->publish(o);
    if (++step_count_ % 5 == 0) {
      if (clouds_on) {
        std::vector<std::array<float, 3>> pts{
            {static_cast<float>(x - 4.0), static_cast<float>(y), 0.2F}};
        if (ahead_m > 0.0)
          pts.push_back({static_cast<float>(x + ahead_m), static_cast<float>(y), 0.2F});
        sendCloud(pts);
      }
      if (costmap_on) sendCostmap();
    }
    const auto end = Clock::now() + 20ms;
    while (Clock::now() < end)
      node->spinOnce(5ms);
  }

  bool runUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      step();
      if (done()) return true;
    }
    return false;
  }
  void runFor(std::chrono::milliseconds d) {
    runUntil([] { return false; }, d);
  }

  std::unique_ptr<amr::Node> node;
  amr::msg::Twist cmd{};
  std::uint64_t cmds = 0;
  Status status;
  std::uint64_t statuses = 0;
  std::map<std::string, Diag> diags;
  double x = 0.0, y = 0.0, yaw = 0.0;  // the robot in odom
  bool clouds_on = true;
  double ahead_m = 0.0;  // the obstacle point in front of the centre; 0: none
  bool costmap_on = false;
  std::string costmap_frame = "odom";
  std::int8_t costmap_value = 100;  // lethal
  bool costmap_turned = false;
  std::set<std::int64_t> cloud_stamps;   // of every cloud and costmap sent
  std::set<std::int64_t> points_stamps;  // in the statuses

 private:
  std::string map_ = "map", odom_ = "odom", base_ = "base_footprint", plan_frame_ = "map";
  std::string goal_id_;
  std::string names_[3] = {"x", "y", "z"};
  std::vector<amr::msg::PoseStamped> poses_;
  std::vector<amr::msg::PointField> fields_;
  std::vector<std::uint8_t> bytes_;
  std::vector<std::int8_t> grid_;
  std::uint64_t step_count_ = 0;
  std::shared_ptr<amr::dds::Publisher<amr::msg::TFMessage>> tf_static_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Odometry>> odom_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Path>> plan_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::PointCloud2>> cloud_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::OccupancyGrid>> costmap_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::ControllerEnable>> enable_pub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Twist>> cmd_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::ControllerStatus>> status_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub_;
};

bool isZero(const amr::msg::Twist& t) {
  return t.linear.x == 0.0 && t.linear.y == 0.0 && t.angular.z == 0.0;
}

TEST(ControllerNode, FollowsThePlanMonitorStopsStaleCloudsAndEmptyPlanGiveZero) {
  Rig rig;
  // The field's repulsion and approach limit off: the controller drives into the point, only the
  // monitor stops it.
  ChildProcess node(bin("amr_controller"),
                    {"--name", "controller", "--params-file",
                     source("config/params/controller.yaml"), "--param", "dapf.eta_x:=0.0",
                     "--param", "approach_time_s:=0.0", "--param", "diagnostics_period_s:=0.5"});
  ASSERT_TRUE(amr::test::spinUntil(
      *rig.node, [&] { return rig.matched(); }, 20s))
      << node.output();
  rig.sendStaticTf();
  rig.runFor(300ms);

  // Before any plan: zero, NO_PATH.
  ASSERT_GT(rig.statuses, 0U) << node.output();
  EXPECT_EQ(rig.status.status, C::NO_PATH);
  EXPECT_EQ(rig.status.algorithm, "dapf");
  EXPECT_TRUE(isZero(rig.cmd));

  // A straight plan ahead: the robot follows it.
  rig.sendPlan(false);
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.3; }, 5s))
      << "vx " << rig.cmd.linear.x << " status " << rig.status.status_name << "\n"
      << node.output();
  rig.runFor(500ms);
  EXPECT_EQ(rig.status.status, C::FOLLOWING) << rig.status.status_name;
  EXPECT_EQ(rig.status.status_name, "following");
  EXPECT_EQ(rig.status.monitor_state, C::MONITOR_PASS) << rig.status.monitor_reason;
  EXPECT_GT(rig.cmd.linear.x, 0.3);
  EXPECT_LE(rig.cmd.linear.x, kMaxSpeed + 1e-9);
  EXPECT_LT(std::abs(rig.cmd.linear.y), 0.02);
  EXPECT_LT(std::abs(rig.cmd.angular.z), 0.02);
  EXPECT_LT(std::abs(rig.y), 0.02) << "stays on the path (y 0 in odom)";
  // The local goal: on the path (odom y 0, the plan moved by map -> odom), 1.5 m ahead.
  EXPECT_NEAR(rig.status.local_goal_y, 0.0, 0.02);
  EXPECT_NEAR(rig.status.local_goal_x, rig.x + kLocalGoalDistance, 0.1) << "robot at " << rig.x;
  EXPECT_NEAR(rig.status.distance_remaining_m, 10.0 - rig.x, 0.1);
  // The status names the stamp of the cloud its cycle used.
  EXPECT_EQ(rig.cloud_stamps.count(rig.status.points_stamp_ns), 1U) << rig.status.points_stamp_ns;

  // A point in the stop zone right in front (0.03 m beyond the front edge; stop margin 0.05).
  rig.ahead_m = kFrontM + 0.03;
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.monitor_state == C::MONITOR_STOP; }, 2s))
      << node.output();
  rig.runFor(300ms);
  EXPECT_TRUE(isZero(rig.cmd)) << rig.cmd.linear.x;
  EXPECT_EQ(rig.status.monitor_state, C::MONITOR_STOP);
  EXPECT_EQ(rig.status.monitor_reason, "collision_ahead");
  EXPECT_EQ(rig.status.cmd_vx, 0.0);
  EXPECT_EQ(rig.status.status, C::FOLLOWING) << "the controller still wants to go";

  // The point gone: moving again.
  rig.ahead_m = 0.0;
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.1; }, 3s)) << node.output();

  // No cloud for longer than max_age_s (0.5 s): zero, stale data.
  rig.clouds_on = false;
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.monitor_reason == "stale_data"; }, 2s))
      << node.output();
  rig.runFor(200ms);
  EXPECT_TRUE(isZero(rig.cmd));
  EXPECT_EQ(rig.status.monitor_state, C::MONITOR_STOP);
  rig.clouds_on = true;
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.1; }, 3s)) << node.output();

  // An empty plan: the controller is off.
  rig.sendPlan(true);
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.status == C::NO_PATH; }, 2s)) << node.output();
  rig.runFor(200ms);
  EXPECT_TRUE(isZero(rig.cmd));
  EXPECT_EQ(rig.status.status_name, "no_path");
  EXPECT_EQ(rig.status.distance_remaining_m, -1.0);

  // A plan in a frame tf does not know: refused, counted, the controller stays off.
  rig.sendPlan(false, "nowhere");
  ASSERT_TRUE(rig.runUntil([&] { return rig.diags["input /plan"].number("rejected") >= 1.0; }, 3s))
      << node.output();
  EXPECT_EQ(rig.diags["input /plan"].level, 1) << "WARN";
  EXPECT_NE(rig.diags["input /plan"].values["last_rejected"].find("nowhere"), std::string::npos);
  EXPECT_EQ(rig.status.status, C::NO_PATH);
  EXPECT_TRUE(isZero(rig.cmd));
  // Per input rates and the loop's counters: odometry at 50 Hz, the monitor's stops counted.
  rig.runFor(1200ms);
  const double odom_hz = rig.diags["input /odometry/filtered"].number("rate_hz");
  EXPECT_GT(odom_hz, 25.0);
  EXPECT_LT(odom_hz, 60.0);
  EXPECT_GE(rig.diags["control"].number("stopped_by_monitor"), 5.0);
  EXPECT_GE(rig.diags["control"].number("zero_no_path"), 5.0);
  // Clouds at 10 Hz for seconds: each made a cycle of its own.
  EXPECT_GE(rig.diags["control"].number("cycles_on_points"), 20.0);
  EXPECT_GE(rig.diags["control"].number("cycles"),
            rig.diags["control"].number("cycles_on_points") + 20.0);
  EXPECT_EQ(rig.diags["control"].values["algorithm"], "dapf");
  ASSERT_FALSE(node.wait(0ms).has_value()) << node.output();
}

TEST(ControllerNode, AlgorithmParameterPicksDwa) {
  Rig rig;
  ChildProcess node(bin("amr_controller"), {"--name", "controller", "--param", "algorithm:=dwa"});
  ASSERT_TRUE(amr::test::spinUntil(
      *rig.node, [&] { return rig.matched(); }, 20s))
      << node.output();
  rig.sendStaticTf();
  rig.runFor(300ms);
  rig.sendPlan(false);
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.1; }, 5s))
      << "vx " << rig.cmd.linear.x << " status " << rig.status.status_name << "\n"
      << node.output();
  EXPECT_EQ(rig.status.algorithm, "dwa");
  EXPECT_EQ(rig.status.status, C::FOLLOWING) << rig.status.status_name;
  EXPECT_LE(rig.cmd.linear.x, kMaxSpeed + 1e-9);
}

// Starts the controller's rig: matched, the static tf, then the straight plan, followed until
// vx > 0.3 m/s.
void startFollowing(Rig& rig, ChildProcess& node, bool costmap = false) {
  ASSERT_TRUE(amr::test::spinUntil(
      *rig.node, [&] { return rig.matched(costmap); }, 20s))
      << node.output();
  rig.sendStaticTf();
  rig.runFor(300ms);
  rig.sendPlan(false);
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.3; }, 5s))
      << "vx " << rig.cmd.linear.x << " status " << rig.status.status_name << "\n"
      << node.output();
}

// The plan comes in map and goes into odom at the map -> odom of its arrival; when map -> odom
// changes (the localizer corrects it) and no new plan comes (the planner publishes only a
// changed path), the node moves the path with it: the local goal and then the robot go to where
// the plan now lies in odom, and the controller goes on following (no restart from the path's
// start).
TEST(ControllerNode, ThePlanMovesWithANewMapToOdom) {
  Rig rig;
  ChildProcess node(bin("amr_controller"), {"--name", "controller", "--params-file",
                                            source("config/params/controller.yaml")});
  startFollowing(rig, node);
  rig.runFor(300ms);
  EXPECT_NEAR(rig.status.local_goal_y, 0.0, 0.02);
  // map -> odom 0.3 m further along y: the plan (y 0.2 in map) is at y -0.3 in odom now.
  rig.sendStaticTf(0.3);
  ASSERT_TRUE(rig.runUntil([&] { return std::abs(rig.status.local_goal_y + 0.3) < 0.02; }, 3s))
      << "local goal y " << rig.status.local_goal_y << "\n"
      << node.output();
  EXPECT_EQ(rig.status.status, C::FOLLOWING) << rig.status.status_name;
  EXPECT_GT(rig.status.local_goal_x, rig.x + 1.0) << "ahead of the robot, not the path's start";
  // The robot closes in on the moved path (the local goal 1.5 m ahead draws it over slowly).
  ASSERT_TRUE(rig.runUntil([&] { return rig.y < -0.15; }, 5s)) << "robot y " << rig.y;
  EXPECT_GT(rig.cmd.linear.x, 0.1);
  ASSERT_FALSE(node.wait(0ms).has_value()) << node.output();
}

// A point carried 0.8 m in front of the URDF's footprint (front edge 0.371 m): out of reach of
// the monitor's zones within its 1 s horizon at 0.5 m/s, never slowed or stopped. A polygon
// reaching 0.6 m further forward is 0.2 m from it: the controller slows for the clearance, but
// the monitor's stop zone meets the point within the horizon, and it stops. The gains this
// depends on are set here, not taken from controller.yaml (tuned elsewhere): no repulsion, no
// approach-speed limit, a 1 s horizon, slow-down margin 0.25 m, min speed factor 0.2.
TEST(ControllerNode, FootprintFromTheUrdfOrThePolygonDecidesWhatTheMonitorStops) {
  struct Seen {
    std::uint64_t stops = 0, slows = 0;
    double clearance_m = NAN;
  };
  const auto run = [](const std::vector<std::string>& extra) {
    Rig rig;
    Seen seen;
    std::vector<std::string> args{"--name",        "controller",
                                  "--params-file", source("config/params/controller.yaml"),
                                  "--param",       "dapf.eta_x:=0.0",
                                  "--param",       "approach_time_s:=0.0",
                                  "--param",       "monitor.horizon_s:=1.0",
                                  "--param",       "monitor.slow_margin_m:=0.25",
                                  "--param",       "min_speed_factor:=0.2"};
    args.insert(args.end(), extra.begin(), extra.end());
    ChildProcess node(bin("amr_controller"), args);
    startFollowing(rig, node);
    if (::testing::Test::HasFatalFailure()) return seen;
    rig.ahead_m = kFrontM + 0.8;
    rig.runFor(300ms);
    const std::uint64_t first = rig.statuses;
    rig.runUntil(
        [&] {
          seen.stops += rig.status.monitor_state == C::MONITOR_STOP ? 1 : 0;
          seen.slows += rig.status.monitor_state == C::MONITOR_SLOW ? 1 : 0;
          return false;
        },
        1500ms);
    seen.clearance_m = rig.status.clearance_m;
    EXPECT_GT(rig.statuses, first + 10) << node.output();
    EXPECT_FALSE(node.wait(0ms).has_value()) << node.output();
    return seen;
  };
  const Seen urdf = run({});
  // The robot drives up to 0.06 m (0.5 m/s, 120 ms) between a cloud and the status read last.
  EXPECT_GT(urdf.clearance_m, 0.74) << "the URDF's front edge";
  EXPECT_LE(urdf.clearance_m, 0.801);
  EXPECT_EQ(urdf.stops, 0U);
  EXPECT_EQ(urdf.slows, 0U);
  const Seen longer =
      run({"--param", "footprint:=[-0.371, -0.285, 0.971, -0.285, 0.971, 0.285, -0.371, 0.285]"});
  EXPECT_GT(longer.clearance_m, 0.14) << "the polygon's front edge";
  EXPECT_LE(longer.clearance_m, 0.201);
  EXPECT_GT(longer.stops, 20U) << longer.slows << " slowed";
}

TEST(ControllerNode, CostmapLethalCellsAreTheObstaclePoints) {
  Rig rig;
  rig.clouds_on = false;
  rig.costmap_on = true;
  ChildProcess node(bin("amr_controller"),
                    {"--name", "controller", "--params-file",
                     source("config/params/controller.yaml"), "--param", "dapf.eta_x:=0.0",
                     "--param", "approach_time_s:=0.0", "--param", "obstacle_source:=costmap"});
  startFollowing(rig, node, true);
  if (HasFatalFailure()) return;
  EXPECT_EQ(rig.cloud_stamps.count(rig.status.points_stamp_ns), 1U) << "a costmap's stamp";

  // A lethal cell in the stop zone in front (in odom): stopped.
  rig.ahead_m = kFrontM + 0.03;
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.monitor_state == C::MONITOR_STOP; }, 2s))
      << node.output();
  rig.runFor(300ms);
  EXPECT_TRUE(isZero(rig.cmd)) << rig.cmd.linear.x;
  EXPECT_EQ(rig.status.monitor_reason, "collision_ahead");

  // Inscribed (99), not lethal: not an obstacle point, moving again.
  rig.costmap_value = 99;
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.1; }, 3s)) << node.output();
  rig.runFor(300ms);
  EXPECT_NE(rig.status.monitor_state, C::MONITOR_STOP);

  // The same lethal cell in a costmap in map: through tf map -> odom, stopped again.
  rig.costmap_value = 100;
  rig.costmap_frame = "map";
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.monitor_state == C::MONITOR_STOP; }, 2s))
      << node.output();
  rig.runFor(300ms);
  EXPECT_TRUE(isZero(rig.cmd)) << rig.cmd.linear.x;
  EXPECT_EQ(rig.status.monitor_reason, "collision_ahead");

  // A grid turned by 90 degrees, the cell moved to stay in front: its centre through the origin's
  // rotation. Free first (moving again), then the turned grid's lethal cell stops the robot.
  rig.costmap_turned = true;
  rig.costmap_value = 0;
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.1; }, 3s)) << node.output();
  rig.costmap_value = 100;
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.monitor_state == C::MONITOR_STOP; }, 2s))
      << node.output();
  rig.runFor(300ms);
  EXPECT_TRUE(isZero(rig.cmd)) << rig.cmd.linear.x;
  EXPECT_EQ(rig.status.monitor_reason, "collision_ahead");

  // No costmap for longer than max_age_s: stale, as with clouds.
  rig.costmap_on = false;
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.monitor_reason == "stale_data"; }, 2s))
      << node.output();
  ASSERT_FALSE(node.wait(0ms).has_value()) << node.output();
}

// rate_hz 1: the timer alone would make about one cycle a second; each cloud (10 Hz) makes one.
TEST(ControllerNode, FreshPointsRunACycleBetweenTicks) {
  const auto distinctStamps = [](bool on) {
    Rig rig;
    ChildProcess node(bin("amr_controller"),
                      {"--name", "controller", "--param", "rate_hz:=1.0", "--param",
                       std::string("cycle_on_points:=") + (on ? "true" : "false")});
    EXPECT_TRUE(amr::test::spinUntil(
        *rig.node, [&] { return rig.matched(); }, 20s))
        << node.output();
    rig.sendStaticTf();
    rig.runFor(500ms);
    rig.points_stamps.clear();
    rig.cloud_stamps.clear();
    rig.runFor(2000ms);
    std::size_t used = 0;  // clouds of the window whose stamp a status carried
    for (const auto t : rig.cloud_stamps)
      used += rig.points_stamps.count(t);
    EXPECT_FALSE(node.wait(0ms).has_value()) << node.output();
    return std::make_pair(used, rig.cloud_stamps.size());
  };
  const auto [used_on, sent_on] = distinctStamps(true);
  EXPECT_GE(sent_on, 15U);
  EXPECT_GE(used_on + 1, sent_on) << "every cloud (but the last, maybe) made a cycle";
  const auto [used_off, sent_off] = distinctStamps(false);
  EXPECT_GE(sent_off, 15U);
  EXPECT_LE(used_off, 4U) << "timer only: about one cycle a second";
}

// The navigator's recovery needs /cmd_vel to itself: disabled, the controller sends one zero and
// then nothing, whatever /plan brings, while controller/status goes on.
TEST(ControllerNode, DisabledSendsOneZeroThenLeavesCmdVelWhileTheStatusGoesOn) {
  Rig rig;
  ChildProcess node(bin("amr_controller"), {"--name", "controller", "--params-file",
                                            source("config/params/controller.yaml")});
  // No controller/enable yet: /plan alone decides (the robot follows it).
  startFollowing(rig, node);
  if (HasFatalFailure()) return;
  ASSERT_TRUE(amr::test::spinUntil(
      *rig.node, [&] { return rig.enableMatched(); }, 5s));

  rig.sendEnable(false, "");
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.status_name == "disabled"; }, 2s))
      << rig.status.status_name << "\n"
      << node.output();
  rig.runFor(300ms);  // what was on its way before the switch has arrived
  EXPECT_TRUE(isZero(rig.cmd)) << "the last command is the zero, vx " << rig.cmd.linear.x;
  const std::uint64_t cmds = rig.cmds, statuses = rig.statuses;
  // A plan while disabled is kept, not driven on.
  rig.sendPlan(false);
  rig.runFor(1500ms);
  EXPECT_EQ(rig.cmds, cmds) << "nothing on /cmd_vel while disabled";
  // 20 Hz timer and 10 Hz clouds for 1.5 s: about 45 cycles; at least the timer's half.
  EXPECT_GE(rig.statuses, statuses + 15) << "controller/status goes on";
  EXPECT_EQ(rig.status.status, C::NO_PATH);
  EXPECT_EQ(rig.status.status_name, "disabled");
  EXPECT_EQ(rig.status.distance_remaining_m, -1.0);
  EXPECT_EQ(rig.status.cmd_vx, 0.0);
  EXPECT_TRUE(isZero(rig.cmd));

  // Enabled for a goal: it drives on the kept plan again.
  rig.sendEnable(true, "g#1");
  ASSERT_TRUE(rig.runUntil([&] { return rig.cmd.linear.x > 0.3; }, 5s))
      << "vx " << rig.cmd.linear.x << " status " << rig.status.status_name << "\n"
      << node.output();
  EXPECT_GT(rig.cmds, cmds);
  EXPECT_EQ(rig.status.status, C::FOLLOWING) << rig.status.status_name;
  ASSERT_FALSE(node.wait(0ms).has_value()) << node.output();
}

// A 1 m path. Goal "a#1" with its own xy tolerance 0.6 m (the node's is 0.1 m) and any heading:
// reached about 0.4 m along. Goal "a#2" on the same path with the node's tolerances: the
// controller restarts (the latched goal_reached of a#1 does not leak), drives on and stops
// within 0.1 m of the end.
TEST(ControllerNode, ANewGoalIdRestartsTheControllerWithTheGoalsTolerances) {
  Rig rig;
  ChildProcess node(
      bin("amr_controller"),
      {"--name", "controller", "--params-file", source("config/params/controller.yaml"), "--param",
       "xy_goal_tolerance_m:=0.1", "--param", "yaw_goal_tolerance_rad:=0.15"});
  ASSERT_TRUE(amr::test::spinUntil(
      *rig.node, [&] { return rig.matched() && rig.enableMatched(); }, 20s))
      << node.output();
  rig.sendStaticTf();
  rig.runFor(300ms);
  rig.sendEnable(true, "a#1", 0.6, -1.0);
  rig.sendPlan(false, "map", 1.0);
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.status == C::GOAL_REACHED; }, 8s))
      << rig.status.status_name << " at x " << rig.x << "\n"
      << node.output();
  EXPECT_GT(rig.x, 0.3);
  EXPECT_LT(rig.x, 0.55) << "the goal's 0.6 m, not the node's 0.1 m";
  rig.runFor(500ms);
  EXPECT_EQ(rig.status.status, C::GOAL_REACHED);
  EXPECT_TRUE(isZero(rig.cmd));
  const double first_x = rig.x;
  EXPECT_LT(first_x, 0.6);

  rig.sendEnable(true, "a#2");
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.status == C::FOLLOWING; }, 2s))
      << rig.status.status_name << "\n"
      << node.output();
  ASSERT_TRUE(rig.runUntil([&] { return rig.status.status == C::GOAL_REACHED; }, 10s))
      << rig.status.status_name << " at x " << rig.x << "\n"
      << node.output();
  EXPECT_GT(rig.x, 0.88) << "the node's 0.1 m (from " << first_x << ")";
  EXPECT_LT(rig.x, 1.05);
  rig.runFor(300ms);
  EXPECT_TRUE(isZero(rig.cmd));
  ASSERT_FALSE(node.wait(0ms).has_value()) << node.output();
}

TEST(ControllerNode, BadParametersExitTwo) {
  amr::test::useOwnDomain();
  {
    ChildProcess node(bin("amr_controller"), {"--param", "no_such_key:=1"});
    const auto code = node.wait(20s);
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << node.output();
    EXPECT_NE(node.output().find("no_such_key"), std::string::npos) << node.output();
  }
  {
    ChildProcess node(bin("amr_controller"), {"--param", "algorithm:=foo"});
    const auto code = node.wait(20s);
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << node.output();
    EXPECT_NE(node.output().find("foo"), std::string::npos) << node.output();
  }
  {
    // A footprint of two points, and a URDF that is not there.
    ChildProcess node(bin("amr_controller"), {"--param", "footprint:=[0.0, 0.0, 1.0, 0.0]"});
    const auto code = node.wait(20s);
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << node.output();
    EXPECT_NE(node.output().find("footprint"), std::string::npos) << node.output();
  }
  {
    ChildProcess node(bin("amr_controller"),
                      {"--param", "robot_description_file:=/nonexistent/robot.urdf"});
    const auto code = node.wait(20s);
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << node.output();
    EXPECT_NE(node.output().find("robot_description_file"), std::string::npos) << node.output();
  }
  {
    // A cross-field error (validate()): the slow-down zone inside the stop zone.
    ChildProcess node(bin("amr_controller"), {"--param", "monitor.slow_margin_m:=0.01", "--param",
                                              "monitor.stop_margin_m:=0.1"});
    const auto code = node.wait(20s);
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << node.output();
  }
}

}  // namespace
