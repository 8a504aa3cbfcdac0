// tf_ros::MessageFilter on real nodes in the test's own domain: a LaserScan published on a
// topic is held until /tf covers its last ray, then delivered once; the node timer drops what
// times out; a jump back of /clock (the listener clears its buffer) drops what is held; with a
// maximum extrapolation a scan shortly past the newest transform goes at once.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/cloud_intake.hpp"
#include "amr/tf_ros/message_filter.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "sim_clock.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::kMs;
using amr::test::kS;
using amr::tf::DropReason;
using amr::tf::StampedTransform;
using amr::tf::TimePoint;

// What the consumer keeps of a scan: the DDS sample is a loan, so it is copied out.
struct Scan {
  std::string frame;
  int64_t stamp_ns = 0;
  std::vector<float> ranges_m;
};

std::optional<Scan> toScan(const amr::msg::LaserScan& m) {
  const auto ranges = amr::dds::view(m.ranges);
  return Scan{std::string(amr::dds::view(m.header.frame_id)),
              amr::toNanoseconds(m.header.stamp),
              {ranges.begin(), ranges.end()}};
}

StampedTransform edge(const std::string& parent, const std::string& child, double x,
                      int64_t stamp_ns) {
  StampedTransform t{parent, child, TimePoint{stamp_ns}, {}};
  t.transform.translation = {x, 0.0, 0.0};
  return t;
}

TEST(MessageFilterNode, AScanIsHeldUntilTfCoversItsLastRayThenDeliveredOnce) {
  auto sub = amr::test::makeNode("mf_sub");
  auto pub = amr::test::makeNode("mf_pub");
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*sub, buffer);
  int arrivals = 0;
  const uint64_t arrivals_id = listener.onTransforms([&] { ++arrivals; });
  std::vector<Scan> delivered;
  amr::tf_ros::MessageFilter<Scan> filter(
      *sub, listener, {.target_frames = {"odom"}, .queue_size = 5, .timeout_s = 30.0},
      [&](Scan& scan) { delivered.push_back(std::move(scan)); });
  filter.subscribe(amr::topics::kScanFront, toScan);

  amr::tf_ros::TransformBroadcaster tf(*pub);
  amr::tf_ros::StaticTransformBroadcaster statics(*pub);
  auto scans = pub->createPublisher(amr::topics::kScanFront);
  ASSERT_TRUE(scans->waitForMatched(1, std::chrono::seconds(10)));

  // tf up to 999.95 s; the scan is stamped 1000 s with a negative increment (our A1 driver):
  // its first ray is at 1000 s, its last 0.1 s earlier, so 1000 s is the time it needs.
  ASSERT_TRUE(statics.send(edge("base_link", "laser", 0.3, 0)));
  const auto have_tf = [&] {
    return buffer.canTransform("odom", "laser", TimePoint{999'950 * kMs});
  };
  ASSERT_TRUE(amr::test::spinUntil({pub.get(), sub.get()}, have_tf, 10s, [&] {
    tf.send(std::vector<StampedTransform>{edge("odom", "base_link", 1.0, 999'800 * kMs),
                                          edge("odom", "base_link", 1.0, 999'950 * kMs)});
  }));
  EXPECT_GT(arrivals, 0);

  std::vector<float> ranges(101, 2.0F);
  amr::msg::LaserScan scan{};
  std::string frame = "laser";
  amr::dds::borrow(scan.header.frame_id, frame);
  scan.header.stamp = amr::toTimeMsg(1000 * kS);
  scan.time_increment = -0.001F;
  amr::dds::borrow(scan.ranges, ranges);
  ASSERT_TRUE(scans->publish(scan));
  ASSERT_TRUE(amr::test::spinUntil(
      {pub.get(), sub.get()}, [&] { return filter.counters().received == 1; }, 10s));
  amr::test::spinUntil(
      {pub.get(), sub.get()}, [] { return false; }, 200ms);
  EXPECT_TRUE(delivered.empty());  // 1000 s is not covered yet
  EXPECT_EQ(filter.size(), 1u);

  ASSERT_TRUE(amr::test::spinUntil(
      {pub.get(), sub.get()}, [&] { return !delivered.empty(); }, 10s,
      [&] { tf.send(edge("odom", "base_link", 1.0, 1000 * kS)); }));
  amr::test::spinUntil(
      {pub.get(), sub.get()}, [] { return false; }, 200ms);
  ASSERT_EQ(delivered.size(), 1u);  // once, though /tf kept coming
  EXPECT_EQ(delivered[0].frame, "laser");
  EXPECT_EQ(delivered[0].stamp_ns, 1000 * kS);
  EXPECT_EQ(delivered[0].ranges_m.size(), 101u);
  // What the consumer de-skews with is there, at the first ray and at the last.
  EXPECT_TRUE(buffer.canTransform("odom", "laser", TimePoint{1000 * kS}));
  EXPECT_TRUE(buffer.canTransform("odom", "laser", TimePoint{999'900 * kMs - 1000}));
  EXPECT_EQ(filter.counters().delivered, 1u);
  EXPECT_EQ(filter.counters().dropped(), 0u);
  EXPECT_EQ(sub->callbackFailures(), 0u);

  listener.removeCallback(arrivals_id);
  const int before = arrivals;
  ASSERT_TRUE(amr::test::spinUntil(
      {pub.get(), sub.get()},
      [&] { return buffer.canTransform("odom", "laser", TimePoint{1001 * kS}); }, 10s,
      [&] { tf.send(edge("odom", "base_link", 1.0, 1001 * kS)); }));
  EXPECT_EQ(arrivals, before);  // removed
}

TEST(MessageFilterNode, TheNodeTimerDropsWhatTimesOut) {
  auto node = amr::test::makeNode("mf_timeout");
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*node, buffer);
  int delivered = 0;
  std::vector<DropReason> drops;
  amr::tf_ros::MessageFilter<int> filter(
      *node, listener, {.target_frames = {"odom"}, .timeout_s = 0.2}, [&](int&) { ++delivered; });
  filter.setDropCallback(
      [&](const int&, DropReason reason, std::string_view) { drops.push_back(reason); });
  ASSERT_EQ(buffer.setTransform(edge("odom", "laser", 1.0, 10 * kS), false),
            amr::tf::SetStatus::Ok);
  // Taken after the newest transform, which never comes: only the timer can end the wait.
  EXPECT_EQ(filter.add(1, "laser", amr::tf::pointTimes(TimePoint{11 * kS})),
            amr::tf::AddStatus::Held);
  EXPECT_EQ(filter.add(2, "laser", amr::tf::pointTimes(TimePoint{10 * kS})),
            amr::tf::AddStatus::Held);
  EXPECT_EQ(delivered, 1);  // 10 s was ready; older, so not held back by 11 s
  EXPECT_EQ(filter.size(), 1u);
  ASSERT_TRUE(amr::test::spinUntil(
      {node.get()}, [&] { return filter.size() == 0; }, 10s));
  EXPECT_EQ(filter.counters().dropped_timeout, 1u);
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0], DropReason::Timeout);

  amr::DiagnosticStatusBuilder status;
  amr::tf_ros::addDiagnostics(status, filter.counters(), "front_");
  ASSERT_NE(status.find("front_dropped_timeout"), nullptr);
  EXPECT_EQ(*status.find("front_dropped_timeout"), "1");
  EXPECT_EQ(*status.find("front_received"), "2");
  EXPECT_EQ(*status.find("front_delivered"), "1");
  EXPECT_EQ(*status.find("front_dropped"), "1");
}

TEST(MessageFilterNode, WithMaxExtrapolationAScanShortlyPastTheNewestTransformGoesAtOnce) {
  auto node = amr::test::makeNode("mf_extrapolation");
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*node, buffer);
  std::vector<int> delivered;
  amr::tf_ros::MessageFilter<int> filter(*node, listener,
                                         {.target_frames = {"odom"}, .timeout_s = 30.0},
                                         [&](int& id) { delivered.push_back(id); });
  filter.setMaxExtrapolation(0.03);
  for (const int64_t t : {9'800 * kMs, 9'980 * kMs, 10 * kS})
    ASSERT_EQ(buffer.setTransform(edge("odom", "laser", 1.0, t), false), amr::tf::SetStatus::Ok);
  // A1-style scans (negative increment: the stamp is the last ray), 0.1 s of rays.
  const auto scanEndingAt = [](int64_t end_ns) {
    return amr::tf::scanTimes(TimePoint{end_ns}, -0.001, 101);
  };
  EXPECT_EQ(filter.add(1, "laser", scanEndingAt(10'020 * kMs)), amr::tf::AddStatus::Held);
  EXPECT_EQ(delivered, std::vector<int>{1});  // 20 ms past the newest transform: at once
  EXPECT_EQ(filter.add(2, "laser", scanEndingAt(10'050 * kMs)), amr::tf::AddStatus::Held);
  EXPECT_EQ(delivered.size(), 1u);  // 50 ms past: waits
  EXPECT_EQ(filter.size(), 1u);
  ASSERT_EQ(buffer.setTransform(edge("odom", "laser", 1.0, 10'020 * kMs), false),
            amr::tf::SetStatus::Ok);
  filter.poll();
  EXPECT_EQ(delivered, (std::vector<int>{1, 2}));  // now 30 ms past: within the bound
  EXPECT_EQ(filter.counters().dropped(), 0u);
}

TEST(MessageFilterNode, ExtrapolationTimesMoveTheLatestCheckBack) {
  const auto scan = amr::tf::scanTimes(TimePoint{10 * kS}, 0.001, 101);  // 10 s .. 10.1 s
  const auto moved = amr::tf_ros::extrapolationTimes(scan, 0.03);
  EXPECT_EQ(moved.stamp.count(), 10 * kS);
  EXPECT_EQ(moved.earliest.count(), 10 * kS);
  EXPECT_EQ(moved.latest.count(), 10'070 * kMs);
  const auto image = amr::tf_ros::extrapolationTimes(amr::tf::pointTimes(TimePoint{10 * kS}), 0.03);
  EXPECT_EQ(image.stamp.count(), 9'970 * kMs);
  EXPECT_EQ(image.earliest.count(), 9'970 * kMs);
  EXPECT_EQ(image.latest.count(), 9'970 * kMs);
  const auto same = amr::tf_ros::extrapolationTimes(scan, 0.0);
  EXPECT_EQ(same.latest, scan.latest);
  EXPECT_EQ(same.earliest, scan.earliest);
}

// What CloudIntake hands on for a cloud stamped shortly past the newest odometry.
TEST(MessageFilterNode, LookupExtrapolatedContinuesAtTheNewestVelocityWithinTheBound) {
  amr::tf::TransformBuffer buffer;
  // 0.5 m/s along x, sampled every 20 ms up to 10 s.
  for (int64_t t = 9'800 * kMs; t <= 10 * kS; t += 20 * kMs) {
    const double x = 0.5 * static_cast<double>(t - 9 * kS) * 1e-9;
    ASSERT_EQ(buffer.setTransform(edge("odom", "base_link", x, t), false), amr::tf::SetStatus::Ok);
  }
  bool extrapolated = false;
  const auto at = amr::tf_ros::lookupExtrapolated(buffer, "odom", "base_link",
                                                  TimePoint{10'020 * kMs}, 0.03, &extrapolated);
  ASSERT_TRUE(at.ok());
  EXPECT_TRUE(extrapolated);
  EXPECT_NEAR(at.value().translation.x(), 0.5 * 1.02, 1e-9);
  const auto inside = amr::tf_ros::lookupExtrapolated(buffer, "odom", "base_link",
                                                      TimePoint{9'990 * kMs}, 0.03, &extrapolated);
  ASSERT_TRUE(inside.ok());
  EXPECT_FALSE(extrapolated);
  EXPECT_NEAR(inside.value().translation.x(), 0.5 * 0.99, 1e-9);
  EXPECT_FALSE(
      amr::tf_ros::lookupExtrapolated(buffer, "odom", "base_link", TimePoint{10'050 * kMs}, 0.03)
          .ok());  // past the bound
  EXPECT_FALSE(
      amr::tf_ros::lookupExtrapolated(buffer, "odom", "base_link", TimePoint{10'020 * kMs}, 0.0)
          .ok());  // 0: no extrapolation
}

TEST(MessageFilterNode, AJumpBackInTimeDropsHeldMessagesAsCleared) {
  auto sim = amr::test::makeNode("mf_jump", true);
  auto pub = amr::test::makeNode("mf_jump_pub");
  amr::test::SimClock clock(*pub, *sim);
  amr::tf::TransformBuffer buffer;
  amr::tf_ros::TransformListener listener(*sim, buffer);
  std::vector<int> delivered;
  std::vector<DropReason> drops;
  amr::tf_ros::MessageFilter<int> filter(*sim, listener,
                                         {.target_frames = {"odom"}, .timeout_s = 60.0},
                                         [&](int& id) { delivered.push_back(id); });
  filter.setDropCallback(
      [&](const int&, DropReason reason, std::string_view) { drops.push_back(reason); });
  ASSERT_TRUE(clock.waitForReader());
  ASSERT_TRUE(clock.set(10 * kS));
  ASSERT_EQ(buffer.setTransform(edge("odom", "laser", 1.0, 10 * kS), false),
            amr::tf::SetStatus::Ok);
  filter.add(1, "laser", amr::tf::pointTimes(TimePoint{10 * kS}));
  filter.add(2, "laser", amr::tf::pointTimes(TimePoint{10 * kS + 500 * kMs}));
  filter.add(3, "laser", amr::tf::pointTimes(TimePoint{10 * kS + 600 * kMs}));
  EXPECT_EQ(delivered, std::vector<int>{1});
  EXPECT_EQ(filter.size(), 2u);

  ASSERT_TRUE(clock.set(2 * kS));  // the simulator restarted
  EXPECT_EQ(listener.counters().clears, 1u);
  EXPECT_EQ(filter.size(), 0u);
  EXPECT_EQ(filter.counters().dropped_cleared, 2u);
  EXPECT_EQ(drops, (std::vector<DropReason>{DropReason::Cleared, DropReason::Cleared}));

  // The new run's data goes through, though its stamps are older than what was delivered.
  ASSERT_EQ(buffer.setTransform(edge("odom", "laser", 1.0, 2 * kS), false), amr::tf::SetStatus::Ok);
  EXPECT_EQ(filter.add(4, "laser", amr::tf::pointTimes(TimePoint{2 * kS})),
            amr::tf::AddStatus::Held);
  EXPECT_EQ(delivered, (std::vector<int>{1, 4}));
  EXPECT_EQ(sim->callbackFailures(), 0u);
}

TEST(MessageFilterNode, FramesAndTimesOfAScanAndAnImage) {
  amr::msg::LaserScan scan{};
  std::string laser = "laser";
  amr::dds::borrow(scan.header.frame_id, laser);
  scan.header.stamp = amr::toTimeMsg(5 * kS);
  scan.time_increment = 0.001F;
  std::vector<float> ranges(11, 1.0F);
  amr::dds::borrow(scan.ranges, ranges);
  const auto forward = amr::tf_ros::frameAndTimes(scan);
  EXPECT_EQ(forward.frame, "laser");
  EXPECT_EQ(forward.times.stamp.count(), 5 * kS);
  EXPECT_EQ(forward.times.earliest.count(), 5 * kS);
  EXPECT_NEAR(static_cast<double>(forward.times.latest.count() - 5 * kS), 10e6, 1.0);
  scan.time_increment = -0.001F;
  const auto backward = amr::tf_ros::frameAndTimes(scan);
  EXPECT_NEAR(static_cast<double>(5 * kS - backward.times.earliest.count()), 10e6, 1.0);
  EXPECT_EQ(backward.times.latest.count(), 5 * kS);

  amr::msg::Image image{};
  std::string camera = "camera_depth_optical_frame";
  amr::dds::borrow(image.header.frame_id, camera);
  image.header.stamp = amr::toTimeMsg(7 * kS + 5);
  const auto at = amr::tf_ros::frameAndTimes(image);
  EXPECT_EQ(at.frame, camera);
  EXPECT_EQ(at.times.earliest.count(), 7 * kS + 5);
  EXPECT_EQ(at.times.latest.count(), 7 * kS + 5);
}

}  // namespace
