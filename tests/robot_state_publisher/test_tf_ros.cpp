// TransformListener and the broadcasters between two in-process nodes.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "amr/runtime/node.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::tf::StampedTransform;
using amr::tf::TimePoint;

std::unique_ptr<amr::Node> makeNode(const std::string& name) {
  amr::NodeOptions o;
  o.name = amr::test::unique(name);
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  return std::make_unique<amr::Node>(o);
}

using amr::test::spinUntil;

StampedTransform edge(const std::string& parent, const std::string& child, double x,
                      int64_t stamp_ns = 1'000) {
  StampedTransform t{parent, child, TimePoint{stamp_ns}, {}};
  t.transform.translation = {x, 0.0, 0.0};
  return t;
}

TEST(TfRos, StaticBroadcasterLatchesTheWholeSet) {
  auto pub_node = makeNode("static_pub");
  amr::tf_ros::StaticTransformBroadcaster statics(*pub_node);
  ASSERT_TRUE(statics.send(edge("base_link", "lidar_front", 0.3)));
  ASSERT_TRUE(statics.send(std::vector<StampedTransform>{edge("base_link", "lidar_rear", -0.3),
                                                         edge("base_link", "lidar_front", 0.4)}));
  ASSERT_EQ(statics.transforms().size(), 2u);  // lidar_front replaced, not duplicated

  // A late subscriber gets one latched message holding both.
  auto sub_node = makeNode("static_sub");
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*sub_node, buffer);
  ASSERT_TRUE(spinUntil(
      {pub_node.get(), sub_node.get()},
      [&] { return buffer.canTransform("lidar_rear", "lidar_front", amr::tf::kLatestTime); }, 20s));
  const auto front = buffer.lookup("base_link", "lidar_front", amr::tf::kLatestTime);
  ASSERT_TRUE(front.ok());
  EXPECT_DOUBLE_EQ(front->transform.translation.x(), 0.4);
  EXPECT_EQ(front->stamp.count(), 0);  // static: valid at every time
  EXPECT_EQ(buffer.timeRange("lidar_front"), std::nullopt);
  EXPECT_EQ(listener.counters().rejected, 0u);
}

TEST(TfRos, ListenerCountsRejectedTransformsAndKeepsGoing) {
  auto pub_node = makeNode("tf_pub");
  auto sub_node = makeNode("tf_sub");
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*sub_node, buffer, {.warning_period_s = 60.0});
  amr::tf_ros::TransformBroadcaster broadcaster(*pub_node);
  int64_t stamp = 1'000'000'000;
  const bool got = spinUntil(
      {pub_node.get(), sub_node.get()}, [&] { return listener.counters().messages >= 3; }, 20s,
      [&] {
        StampedTransform nan = edge("odom", "base_link", 0.0, stamp);
        nan.transform.translation.y() = std::numeric_limits<double>::quiet_NaN();
        StampedTransform self = edge("odom", "odom", 1.0, stamp);
        broadcaster.send(std::vector<StampedTransform>{nan, self, edge("map", "odom", 2.0, stamp)});
        stamp += 10'000'000;
      });
  ASSERT_TRUE(got);
  const auto c = listener.counters();
  EXPECT_EQ(c.accepted, c.messages);
  EXPECT_EQ(c.rejected, 2 * c.messages);
  EXPECT_TRUE(buffer.canTransform("map", "odom", amr::tf::kLatestTime));
  EXPECT_FALSE(buffer.hasFrame("base_link"));
  const auto odom = buffer.lookup("map", "odom", amr::tf::kLatestTime);
  ASSERT_TRUE(odom.ok());
  EXPECT_DOUBLE_EQ(odom->transform.translation.x(), 2.0);
  EXPECT_GT(odom->stamp.count(), 0);  // dynamic: the stamp of the newest sample
}

}  // namespace
