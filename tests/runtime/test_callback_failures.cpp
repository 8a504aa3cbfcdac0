// What user callbacks throw is contained: logged with its context, counted, and the executor
// keeps running.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <vector>

#include "node_test_util.hpp"

namespace {

using namespace std::chrono_literals;

TEST(CallbackFailures, ThrowingSubscriptionCallbacksAreLoggedCountedAndContained) {
  auto pub_node = amr::test::makeNode("fail_pub");
  auto sub_node = amr::test::makeNode("fail_sub");
  auto log = amr::test::CapturedLog::attach(*sub_node);
  const std::string topic = "/" + amr::test::unique("throwing");
  std::vector<double> delivered;
  amr::dds::SubscriptionEvents events;
  events.on_matched = [](const amr::dds::MatchedChanged&) {
    throw std::logic_error("matched handler broke");
  };
  auto sub = sub_node->createSubscription<amr::msg::Twist>(
      topic, amr::dds::qos::state(),
      [&](const amr::msg::Twist& t, const amr::dds::SampleInfo&) {
        if (t.linear.x == 1.0) throw std::runtime_error("bad twist 1");
        if (t.linear.x == 2.0) throw 7;  // not a std::exception
        delivered.push_back(t.linear.x);
      },
      std::move(events));
  auto pub = pub_node->createPublisher<amr::msg::Twist>(topic, amr::dds::qos::state());
  ASSERT_TRUE(pub->waitForMatched(1, 10s));
  ASSERT_TRUE(amr::test::spinUntil({sub_node.get()}, [&] { return sub->callbackErrors() == 1; }));
  EXPECT_EQ(log->matching("matched event callback for '" + topic + "' threw: matched handler broke")
                .size(),
            1u);

  for (double x : {1.0, 2.0, 3.0}) {
    amr::msg::Twist t{};
    t.linear.x = x;
    ASSERT_TRUE(pub->publish(t));
  }
  ASSERT_TRUE(
      amr::test::spinUntil({pub_node.get(), sub_node.get()}, [&] { return !delivered.empty(); }));
  EXPECT_EQ(delivered, std::vector<double>{3.0});  // the sample after the failures
  EXPECT_TRUE(sub_node->ok());
  EXPECT_EQ(sub->callbackErrors(), 3u);
  EXPECT_EQ(sub_node->callbackFailures(), 3u);
  const auto what = log->matching("subscription callback for '" + topic + "' threw: ");
  ASSERT_EQ(what.size(), 2u);
  EXPECT_EQ(what[0], "error subscription callback for '" + topic + "' threw: bad twist 1");
  EXPECT_EQ(what[1], "error subscription callback for '" + topic + "' threw: unknown exception");
}

TEST(CallbackFailures, TimersHooksAndPostsAreContainedToo) {
  auto node = amr::test::makeNode("fail_timer");
  auto log = amr::test::CapturedLog::attach(*node);
  int ticks = 0;
  node->createTimer(10ms, [&] {
    if (++ticks == 1) throw std::runtime_error("timer broke");
    if (ticks == 2) throw 42;
  });
  bool hook_threw = false;
  node->addSpinHook([&] {
    if (!hook_threw) {
      hook_threw = true;
      throw std::out_of_range("hook broke");
    }
  });
  ASSERT_TRUE(node->post([] { throw std::runtime_error("posted work broke"); }));
  ASSERT_TRUE(amr::test::spinUntil({node.get()}, [&] { return ticks >= 5; }));
  EXPECT_TRUE(node->ok());
  EXPECT_EQ(node->callbackFailures(), 4u);
  EXPECT_EQ(log->matching("error timer callback threw: timer broke").size(), 1u);
  EXPECT_EQ(log->matching("error timer callback threw: unknown exception").size(), 1u);
  EXPECT_EQ(log->matching("error spin hook threw: hook broke").size(), 1u);
  EXPECT_EQ(log->matching("error posted callable threw: posted work broke").size(), 1u);
}

TEST(CallbackFailures, ReportsAreRateLimitedButAllCounted) {
  auto node = amr::test::makeNode("fail_flood");
  auto log = amr::test::CapturedLog::attach(*node);
  for (int i = 0; i < 20; ++i)
    ASSERT_TRUE(node->post([] { throw std::runtime_error("flood"); }));
  node->spinOnce(1s);
  EXPECT_EQ(node->callbackFailures(), 20u);
  EXPECT_EQ(log->matching("threw: flood").size(), 5u);
  // The next window reports how many were left out.
  std::this_thread::sleep_for(1100ms);
  ASSERT_TRUE(node->post([] { throw std::runtime_error("later"); }));
  node->spinOnce(1s);
  EXPECT_EQ(node->callbackFailures(), 21u);
  EXPECT_EQ(log->matching("15 callback failures were not logged").size(), 1u);
  EXPECT_EQ(log->matching("threw: later").size(), 1u);
}

}  // namespace
