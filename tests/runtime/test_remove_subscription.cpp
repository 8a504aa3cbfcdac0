// Node::removeSubscription: a removed subscription's callback never runs again, also not later
// in the cycle that removes it; and a tf listener destroyed while its node spins on is never
// called again (its callbacks hold `this`).
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>

#include "amr/runtime/topics.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "node_test_util.hpp"

namespace {

using namespace std::chrono_literals;

amr::msg::Twist twist(double vx) {
  amr::msg::Twist t{};
  t.linear.x = vx;
  return t;
}

TEST(RemoveSubscription, ARemovedSubscriptionIsNeverCalledAgain) {
  auto node = amr::test::makeNode("remove_sub");
  const std::string topic = amr::test::unique("remove_sub_topic");
  int a_calls = 0;
  int b_calls = 0;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Twist>> a;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Twist>> b;
  // Whichever of the two runs first in a cycle removes the other: it must not run after that.
  a = node->createSubscription<amr::msg::Twist>(
      topic, amr::dds::qos::state(10), [&](const amr::msg::Twist&, const amr::dds::SampleInfo&) {
        ++a_calls;
        node->removeSubscription(b);
        node->removeSubscription(a);  // itself, from inside its own callback
      });
  b = node->createSubscription<amr::msg::Twist>(
      topic, amr::dds::qos::state(10), [&](const amr::msg::Twist&, const amr::dds::SampleInfo&) {
        ++b_calls;
        node->removeSubscription(a);
        node->removeSubscription(b);
      });
  auto pub = node->createPublisher<amr::msg::Twist>(topic, amr::dds::qos::state(10));
  ASSERT_TRUE(pub->waitForMatched(2, 5s));
  ASSERT_TRUE(pub->publish(twist(1.0)));
  ASSERT_TRUE(amr::test::spinUntil(
      {node.get()}, [&] { return a_calls + b_calls > 0; }, 10s));
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(pub->publish(twist(2.0)));
  amr::test::spinUntil(
      {node.get()}, [] { return false; }, 500ms);
  // One sample reached one of them; the other was removed before its turn and nothing after.
  EXPECT_EQ(a_calls + b_calls, 1) << "a " << a_calls << ", b " << b_calls;
  node->removeSubscription(a);  // unknown now: ignored
  a.reset();
  b.reset();
  node->spinOnce(10ms);                // the node's last references go at a cycle's start
  EXPECT_EQ(pub->matchedCount(), 0u);  // both readers are deleted
}

TEST(RemoveSubscription, ADestroyedTfListenerIsNeverCalledAgain) {
  auto node = amr::test::makeNode("remove_listener");
  auto buffer = std::make_unique<amr::tf::TransformBuffer>();
  auto listener = std::make_unique<amr::tf_ros::TransformListener>(*node, *buffer);
  auto pub = node->createPublisher(amr::topics::kTf);
  ASSERT_TRUE(pub->waitForMatched(1, 5s));
  listener.reset();
  buffer.reset();  // a callback that still ran would write into freed memory
  amr::test::spinUntil(
      {node.get()}, [] { return false; }, 300ms);
  EXPECT_EQ(pub->matchedCount(), 0u);  // the listener's /tf reader is gone
}

}  // namespace
