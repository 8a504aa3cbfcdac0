// The tf listener clears its buffer when /clock jumps back (simulator restart, bag loop), keeps
// the static transforms, and says so.
#include <gtest/gtest.h>

#include <chrono>

#include "amr/tf_ros/transform_broadcaster.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "sim_clock.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::kMs;
using amr::test::kS;
using amr::tf::StampedTransform;
using amr::tf::TimePoint;

StampedTransform edge(const std::string& parent, const std::string& child, double x,
                      int64_t stamp_ns) {
  StampedTransform t{parent, child, TimePoint{stamp_ns}, {}};
  t.transform.translation = {x, 0.0, 0.0};
  return t;
}

TEST(TfTimeJump, JumpBackClearsDynamicTransformsKeepsStaticOnesAndWarns) {
  auto sim = amr::test::makeNode("tf_jump_sub", true);
  auto log = amr::test::CapturedLog::attach(*sim);
  auto pub = amr::test::makeNode("tf_jump_pub");
  amr::test::SimClock clock(*pub, *sim);
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*sim, buffer);
  amr::tf_ros::TransformBroadcaster tf(*pub);
  amr::tf_ros::StaticTransformBroadcaster statics(*pub);
  ASSERT_TRUE(clock.waitForReader());
  ASSERT_TRUE(clock.set(10 * kS));

  ASSERT_TRUE(statics.send(edge("base_link", "lidar", 0.3, 0)));
  const auto at_ten = [&] { return buffer.lookup("odom", "lidar", TimePoint{10 * kS}).ok(); };
  ASSERT_TRUE(amr::test::spinUntil({pub.get(), sim.get()}, at_ten, 10s, [&] {
    tf.send(std::vector<StampedTransform>{edge("odom", "base_link", 1.0, 9 * kS + 900 * kMs),
                                          edge("odom", "base_link", 1.1, 10 * kS)});
  }));
  EXPECT_NEAR(buffer.lookup("odom", "lidar", TimePoint{10 * kS})->transform.translation.x(), 1.4,
              1e-9);
  EXPECT_EQ(listener.counters().clears, 0u);

  ASSERT_TRUE(clock.set(2 * kS));  // the simulator restarted
  EXPECT_EQ(listener.counters().clears, 1u);
  EXPECT_EQ(buffer.sampleCount("base_link"), 0u);  // no stale dynamic data left
  const auto stale = buffer.lookup("odom", "base_link", TimePoint{2 * kS});
  EXPECT_FALSE(stale.ok());  // fails cleanly: a status, not an extrapolation of old data
  EXPECT_FALSE(buffer.canTransform("odom", "lidar", amr::tf::kLatestTime));
  const auto lidar = buffer.lookup("base_link", "lidar", amr::tf::kLatestTime);
  ASSERT_TRUE(lidar.ok());  // static: kept, its latched sample would not come again
  EXPECT_DOUBLE_EQ(lidar->transform.translation.x(), 0.3);
  const auto warnings = log->matching("detected jump back in time of 8.000 s");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("warning ", 0), 0u) << warnings[0];

  // Re-published after the restart: the new values, at the new time.
  ASSERT_TRUE(amr::test::spinUntil(
      {pub.get(), sim.get()},
      [&] { return buffer.canTransform("odom", "lidar", amr::tf::kLatestTime); }, 10s,
      [&] { tf.send(edge("odom", "base_link", 5.0, 2 * kS)); }));
  const auto fresh = buffer.lookup("odom", "lidar", amr::tf::kLatestTime);
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ(fresh->stamp.count(), 2 * kS);
  EXPECT_NEAR(fresh->transform.translation.x(), 5.3, 1e-9);
}

TEST(TfTimeJump, ADestroyedListenerIsNoLongerCalled) {
  auto sim = amr::test::makeNode("tf_jump_gone", true);
  auto pub = amr::test::makeNode("tf_jump_gone_pub");
  amr::test::SimClock clock(*pub, *sim);
  amr::tf::TransformBuffer buffer;
  ASSERT_TRUE(buffer.setTransform(edge("odom", "base_link", 1.0, 10 * kS), false) ==
              amr::tf::SetStatus::Ok);
  { amr::tf_ros::TransformListener listener(*sim, buffer); }
  ASSERT_TRUE(clock.waitForReader());
  ASSERT_TRUE(clock.set(10 * kS));
  ASSERT_TRUE(clock.set(2 * kS));
  EXPECT_EQ(buffer.sampleCount("base_link"), 1u);  // the listener's callback was removed
  EXPECT_EQ(sim->callbackFailures(), 0u);
}

}  // namespace
