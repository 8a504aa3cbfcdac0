// amr_planner alone, fed over DDS by the test (own domain): the costmap and its updates, the
// robot fixed by /tf_static (map -> base_footprint at (1, 1), map -> odom). Every goal status on
// planner/status with its reason and no /plan for rejected or unreachable goals; a moved goal;
// updates before the first costmap kept for it (applied when stamped after it), one outside it
// refused and counted; an update that blocks the path gives a new /plan around it; a goal in
// odom is transformed by tf; a cancel clears the goal.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "planner_probe.hpp"

namespace {

using namespace amr::test::planner;
using amr::test::ChildProcess;
using C = amr::msg::PlannerStatusConstants;

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

// A 5 m x 4 m costmap at 0.05 m, origin (0, 0): lethal border, a 0.6 m lethal block at
// (1.0..1.6, 2.5..3.1), a closed room (walls at x 3.5 and 4.45, y 2.5 and 3.45).
constexpr std::uint32_t kW = 100;
constexpr std::uint32_t kH = 80;
constexpr double kRes = 0.05;
constexpr double kRobotX = 1.0, kRobotY = 1.0;

class Feeder {
 public:
  explicit Feeder(amr::Node& node) {
    tf_pub_ = node.createPublisher(amr::topics::kTfStatic);
    costmap_pub_ = node.createPublisher(amr::topics::kGlobalCostmap);
    updates_pub_ = node.createPublisher(amr::topics::kGlobalCostmapUpdates);
    data_.assign(kW * kH, 0);
    const auto set = [this](std::uint32_t i, std::uint32_t j) { data_[j * kW + i] = 100; };
    for (std::uint32_t j = 0; j < kH; ++j)
      for (std::uint32_t i = 0; i < kW; ++i) {
        if (i == 0 || j == 0 || i == kW - 1 || j == kH - 1) set(i, j);
        if (i >= 20 && i <= 31 && j >= 50 && j <= 61) set(i, j);
        const bool room = i >= 70 && i <= 89 && j >= 50 && j <= 69;
        if (room && (i == 70 || i == 89 || j == 50 || j == 69)) set(i, j);
      }
  }
  // map -> base_footprint (the robot) and map -> odom (0.5 m along x, turned 90 degrees).
  void sendTf() {
    amr::msg::TransformStamped t[2]{};
    t[0].header.stamp = amr::toTimeMsg(1);
    amr::dds::borrow(t[0].header.frame_id, map_);
    amr::dds::borrow(t[0].child_frame_id, base_);
    t[0].transform.translation.x = kRobotX;
    t[0].transform.translation.y = kRobotY;
    t[0].transform.rotation.w = 1.0;
    t[1].header.stamp = amr::toTimeMsg(1);
    amr::dds::borrow(t[1].header.frame_id, map_);
    amr::dds::borrow(t[1].child_frame_id, odom_);
    t[1].transform.translation.x = 0.5;
    t[1].transform.rotation.z = std::sqrt(0.5);
    t[1].transform.rotation.w = std::sqrt(0.5);
    amr::msg::TFMessage m{};
    amr::dds::borrow(m.transforms, t, 2);
    tf_pub_->publish(m);
  }
  void sendCostmap(std::int64_t stamp_ns) {
    amr::msg::OccupancyGrid m{};
    m.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(m.header.frame_id, map_);
    m.info.resolution = static_cast<float>(kRes);
    m.info.width = kW;
    m.info.height = kH;
    m.info.origin.orientation.w = 1.0;
    amr::dds::borrow(m.data, data_);
    costmap_pub_->publish(m);
  }
  void sendUpdate(std::int32_t x, std::int32_t y, std::uint32_t w, std::uint32_t h,
                  std::int8_t value, std::int64_t stamp_ns) {
    update_.assign(static_cast<std::size_t>(w) * h, value);
    amr::msg::OccupancyGridUpdate m{};
    m.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(m.header.frame_id, map_);
    m.x = x;
    m.y = y;
    m.width = w;
    m.height = h;
    amr::dds::borrow(m.data, update_);
    updates_pub_->publish(m);
  }

 private:
  std::string map_ = "map", base_ = "base_footprint", odom_ = "odom";
  std::vector<std::int8_t> data_, update_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::TFMessage>> tf_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::OccupancyGrid>> costmap_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::OccupancyGridUpdate>> updates_pub_;
};

bool lethalAt(double x, double y, const std::vector<std::pair<int, int>>& extra = {}) {
  const auto i = static_cast<int>(std::floor(x / kRes));
  const auto j = static_cast<int>(std::floor(y / kRes));
  if (i <= 0 || j <= 0 || i >= static_cast<int>(kW) - 1 || j >= static_cast<int>(kH) - 1)
    return true;
  if (i >= 20 && i <= 31 && j >= 50 && j <= 61) return true;
  for (const auto& [ei, ej] : extra)
    if (ei == i && ej == j) return true;
  return false;
}

TEST(PlannerNode, GoalStatusesUpdatesAndReplanOverDds) {
  Probe probe;  // first: it chooses the domain the child inherits
  Feeder feed(*probe.node);
  feed.sendTf();
  ChildProcess planner(bin("amr_planner"),
                       {"--name", "planner", "--params-file", source("config/params/planner.yaml"),
                        "--param", "diagnostics_period_s:=0.2"});
  const auto out = [&] { return "--- planner\n" + planner.output(); };
  const std::string costmap_task = "costmap /global_costmap/costmap";
  ASSERT_TRUE(probe.spinUntil([&] { return probe.status(costmap_task) != nullptr; }, 20s)) << out();
  ASSERT_TRUE(probe.goalsMatched(5s));

  // Before any costmap: updates wait for it (counted), a goal is rejected with the reason.
  feed.sendUpdate(10, 10, 5, 5, 100, 5);   // older than the costmap (stamp 10): dropped then
  feed.sendUpdate(10, 70, 5, 5, 100, 15);  // newer: applied on top of it
  ASSERT_TRUE(probe.spinUntil(
      [&] { return probe.counter(costmap_task, "updates_before_costmap") >= 2; }, 10s))
      << out();
  EXPECT_EQ(probe.counter(costmap_task, "updates_applied"), 0);
  const Status* waiting = probe.status(costmap_task);
  ASSERT_NE(waiting, nullptr);
  EXPECT_EQ(waiting->level, 3) << "stale: waiting for the costmap";
  probe.sendGoalPose(2.0, 1.0, 0.0);
  ASSERT_TRUE(probe.spinUntil([&] { return probe.lastState("", C::REJECTED_INVALID); }, 5s));
  EXPECT_NE(probe.lastState("", C::REJECTED_INVALID)->reason.find("no costmap"), std::string::npos);

  feed.sendCostmap(10);
  ASSERT_TRUE(probe.spinUntil([&] { return probe.counter(costmap_task, "accepted") >= 1; }, 10s))
      << out();
  EXPECT_EQ(probe.counter(costmap_task, "updates_applied"), 1) << "the one stamped after it";
  EXPECT_EQ(probe.counter(costmap_task, "updates_rejected"), 0);
  const Status* accepted = probe.status(costmap_task);
  ASSERT_NE(accepted, nullptr);
  EXPECT_EQ(accepted->values.at("size"), "100x80");

  // Outside the map: rejected with the reason, no /plan.
  probe.sendGoalPose(10.0, 10.0, 0.0);
  ASSERT_TRUE(probe.spinUntil([&] { return probe.lastState("", C::REJECTED_OUTSIDE_MAP); }, 5s))
      << out();
  const PlannerState outside = *probe.lastState("", C::REJECTED_OUTSIDE_MAP);
  EXPECT_NE(outside.reason.find("outside the costmap"), std::string::npos) << outside.reason;
  // Blocked, no free cell within the tolerance (0.25 m): rejected.
  probe.sendGoalPose(1.30, 2.80, 0.0);
  ASSERT_TRUE(probe.spinUntil([&] { return probe.lastState("", C::REJECTED_BLOCKED); }, 5s));
  EXPECT_NE(probe.lastState("", C::REJECTED_BLOCKED)->reason.find("no free cell"),
            std::string::npos);
  // A frame tf does not know: rejected, named.
  probe.sendGoalPose(2.0, 1.0, 0.0, "nowhere");
  ASSERT_TRUE(probe.spinUntil(
      [&] {
        const auto* s = probe.lastState("", C::REJECTED_INVALID);
        return s != nullptr && s->reason.find("nowhere") != std::string::npos;
      },
      5s));
  // Inside the closed room: accepted, then no path (the navigator's id on the status).
  probe.sendPlannerGoal("room", 4.0, 3.0, "map");
  ASSERT_TRUE(probe.spinUntil([&] { return probe.lastState("room", C::NO_PATH); }, 5s)) << out();
  EXPECT_NE(probe.lastState("room", C::NO_PATH)->reason.find("no path"), std::string::npos);
  probe.spinFor(500ms);
  EXPECT_TRUE(probe.plans.empty()) << "no /plan for rejected or unreachable goals";
  EXPECT_EQ(probe.counter("goals", "rejected"), 4);

  // In the border's lethal cells: moved to a free cell within the tolerance, then planned.
  probe.sendPlannerGoal("edge", 2.5, 0.02, "map");
  ASSERT_TRUE(
      probe.spinUntil([&] { return probe.lastState("edge", C::OK) && !probe.plans.empty(); }, 5s))
      << out();
  const PlannerState edge = *probe.lastState("edge", C::OK);
  EXPECT_TRUE(edge.goal_moved);
  EXPECT_EQ(edge.goal_frame, "map");
  EXPECT_LE(std::hypot(edge.goal.x - 2.5, edge.goal.y - 0.02), 0.25);
  EXPECT_FALSE(lethalAt(edge.goal.x, edge.goal.y));
  ASSERT_NE(probe.lastState("edge", C::PLANNING), nullptr);
  EXPECT_NE(probe.lastState("edge", C::PLANNING)->reason.find("moved"), std::string::npos);
  {
    const Plan& p = probe.plans.back();
    ASSERT_GE(p.poses.size(), 2U);
    EXPECT_EQ(p.frame, "map");
    EXPECT_LT(std::hypot(p.poses.front().x - kRobotX, p.poses.front().y - kRobotY), 0.05);
    EXPECT_LT(std::hypot(p.poses.back().x - edge.goal.x, p.poses.back().y - edge.goal.y), 1e-6);
    for (const auto& q : p.poses)
      EXPECT_FALSE(lethalAt(q.x, q.y)) << q.x << " " << q.y;
    EXPECT_GT(edge.cost, 0.0);
    EXPECT_GT(edge.length_m, 1.4);
    EXPECT_GT(edge.expansions, 0U);
  }

  // A reachable goal; then a wall across its straight path (an update): a new /plan around it.
  probe.sendPlannerGoal("g1", 3.01, 1.01, "map");  // off the cell edges (a float resolution)
  const auto atG1 = [&] {
    return !probe.plans.empty() && std::hypot(probe.plans.back().poses.back().x - 3.025,
                                              probe.plans.back().poses.back().y - 1.025) < 1e-6;
  };
  ASSERT_TRUE(probe.spinUntil([&] { return probe.lastState("g1", C::OK) && atG1(); }, 5s))
      << probe.plans.size() << " plans, last ends at (" << probe.plans.back().poses.back().x << ", "
      << probe.plans.back().poses.back().y << "), last status " << int(probe.states.back().status)
      << " " << probe.states.back().reason << "\n"
      << out();
  EXPECT_NEAR(probe.lastState("g1", C::OK)->length_m, 2.05, 0.02);  // a straight line

  const long long rejected = probe.counter(costmap_task, "updates_rejected");
  feed.sendUpdate(98, 10, 5, 1, 100, 20);  // past the right edge: refused
  ASSERT_TRUE(probe.spinUntil(
      [&] { return probe.counter(costmap_task, "updates_rejected") == rejected + 1; }, 5s));
  const Status* refused = probe.status(costmap_task);
  ASSERT_NE(refused, nullptr);
  EXPECT_NE(refused->values.at("last_update_rejection").find("outside"), std::string::npos);
  const std::size_t plans_before_wall = probe.plans.size();
  feed.sendUpdate(40, 1, 1, 30, 100, 30);  // x 2.0..2.05, y 0.05..1.55
  ASSERT_TRUE(probe.spinUntil([&] { return probe.plans.size() > plans_before_wall; }, 5s)) << out();
  std::vector<std::pair<int, int>> wall;
  for (int j = 1; j <= 30; ++j)
    wall.emplace_back(40, j);
  const Plan around = probe.plans.back();
  for (const auto& q : around.poses)
    EXPECT_FALSE(lethalAt(q.x, q.y, wall)) << q.x << " " << q.y;
  double length = 0.0;
  for (std::size_t i = 1; i < around.poses.size(); ++i)
    length += std::hypot(around.poses[i].x - around.poses[i - 1].x,
                         around.poses[i].y - around.poses[i - 1].y);
  EXPECT_GT(length, 2.2) << "around the wall";
  EXPECT_LT(std::hypot(around.poses.back().x - 3.01, around.poses.back().y - 1.01), kRes);

  // A goal in odom: transformed into map by tf ((1, -2) in odom is (2.5, 1) in map).
  probe.sendPlannerGoal("odom", 1.01, -2.01, "odom");
  ASSERT_TRUE(probe.spinUntil([&] { return probe.lastState("odom", C::OK) != nullptr; }, 5s))
      << out();
  const PlannerState in_odom = *probe.lastState("odom", C::OK);
  EXPECT_NEAR(in_odom.goal.x, 2.51, 1e-6);
  EXPECT_NEAR(in_odom.goal.y, 1.01, 1e-6);
  EXPECT_NEAR(in_odom.goal.yaw, std::numbers::pi / 2.0, 1e-6);
  EXPECT_FALSE(in_odom.goal_moved);

  // Cancel: idle, with the goal's id.
  probe.sendPlannerGoal("odom", 0.0, 0.0, "map", 0.0, true);
  ASSERT_TRUE(probe.spinUntil([&] { return probe.lastState("odom", C::IDLE) != nullptr; }, 5s));
  planner.signal(SIGTERM);
  EXPECT_EQ(planner.wait(5s), 0) << out();
}

}  // namespace
