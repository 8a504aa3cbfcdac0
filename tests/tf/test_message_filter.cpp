// tf::MessageFilter: messages held until their transforms (and a scan's last ray's) are in the
// buffer, delivered once in stamp order; queue bound, timeout and every drop reason counted.
#include <cmath>
#include <deque>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "amr/tf/message_filter.hpp"
#include "amr/tf/transform_buffer.hpp"

namespace amr::tf {
namespace {

TimePoint at(double seconds) {
  return timeFromSeconds(seconds);
}

StampedTransform edge(const std::string& parent, const std::string& child, double stamp_s,
                      double x_m) {
  StampedTransform t{parent, child, at(stamp_s), {}};
  t.transform.translation = {x_m, 0.0, 0.0};
  return t;
}

struct Drop {
  int id;
  DropReason reason;
  std::string detail;
};

// odom -> base_link (dynamic, sent by the tests) -> laser (static).
class MessageFilterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(buffer_.setTransform(edge("base_link", "laser", 0.0, 0.3), true), SetStatus::Ok);
  }
  MessageFilter<int>& make(std::size_t queue_size = 10, double timeout_s = 1.0,
                           std::vector<std::string> targets = {"odom"}) {
    filter_.emplace_back(buffer_, MessageFilterParams{std::move(targets), queue_size, timeout_s});
    filter_.back().setDropCallback([this](const int& id, DropReason reason, std::string_view d) {
      drops_.push_back({id, reason, std::string(d)});
    });
    return filter_.back();
  }
  void odomAt(double stamp_s) {
    ASSERT_TRUE(
        isAccepted(buffer_.setTransform(edge("odom", "base_link", stamp_s, stamp_s), false)));
  }
  std::size_t poll(MessageFilter<int>& filter, double now_s) {
    return filter.poll(at(now_s), [this](int& id) { delivered_.push_back(id); });
  }

  TransformBuffer buffer_;
  std::deque<MessageFilter<int>> filter_;
  std::vector<int> delivered_;
  std::vector<Drop> drops_;
};

TEST_F(MessageFilterTest, HoldsAMessageUntilItsTransformArrivesThenDeliversItOnce) {
  auto& filter = make();
  odomAt(1.0);
  EXPECT_EQ(filter.add(7, "laser", pointTimes(at(2.0)), at(2.0)), AddStatus::Held);
  EXPECT_EQ(poll(filter, 2.0), 0u);
  EXPECT_EQ(filter.size(), 1u);
  EXPECT_TRUE(delivered_.empty());

  odomAt(2.5);
  EXPECT_EQ(poll(filter, 2.1), 1u);
  EXPECT_EQ(delivered_, std::vector<int>{7});
  // The consumer's lookup at the stamp now succeeds: 2.0 interpolated between 1.0 and 2.5.
  const auto t = buffer_.lookup("odom", "laser", at(2.0));
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR(t->transform.translation.x(), 2.3, 1e-9);

  EXPECT_EQ(poll(filter, 2.2), 0u);
  EXPECT_EQ(delivered_.size(), 1u);
  EXPECT_EQ(filter.size(), 0u);
  EXPECT_EQ(filter.counters().received, 1u);
  EXPECT_EQ(filter.counters().delivered, 1u);
  EXPECT_EQ(filter.counters().dropped(), 0u);
}

TEST(ScanTimes, SpanOfTheRaysForEitherSignOfTheIncrement) {
  const MessageTimes forward = scanTimes(at(2.0), 0.01, 101);
  EXPECT_EQ(forward.stamp, at(2.0));
  EXPECT_EQ(forward.earliest, at(2.0));
  EXPECT_EQ(forward.latest, at(3.0));
  // Our A1 driver: the first ray is the newest, the last one 1 s earlier.
  const MessageTimes backward = scanTimes(at(3.0), -0.01, 101);
  EXPECT_EQ(backward.stamp, at(3.0));
  EXPECT_EQ(backward.earliest, at(2.0));
  EXPECT_EQ(backward.latest, at(3.0));
  const MessageTimes one_ray = scanTimes(at(3.0), 0.01, 1);
  EXPECT_EQ(one_ray.earliest, at(3.0));
  EXPECT_EQ(one_ray.latest, at(3.0));
  const MessageTimes none = scanTimes(at(3.0), 0.01, 0);
  EXPECT_EQ(none.latest, at(3.0));
  EXPECT_EQ(scanTimes(at(3.0), std::nan(""), 360).stamp, TimePoint{0});
}

TEST_F(MessageFilterTest, HoldsAScanUntilItsLastRaysTransformArrives) {
  auto& filter = make();
  odomAt(1.0);
  odomAt(2.5);  // covers the first ray (2.0), not the last (3.0)
  filter.add(1, "laser", scanTimes(at(2.0), 0.01, 101), at(3.0));
  EXPECT_EQ(poll(filter, 3.0), 0u);
  odomAt(2.99);
  EXPECT_EQ(poll(filter, 3.0), 0u);
  odomAt(3.0);
  EXPECT_EQ(poll(filter, 3.0), 1u);
  EXPECT_EQ(delivered_, std::vector<int>{1});
}

TEST_F(MessageFilterTest, NegativeIncrementNeedsTheEarliestRayWhichIsTheLastOne) {
  auto& filter = make(10, 1.0);
  odomAt(2.5);
  odomAt(3.5);  // covers the stamp (3.0, first ray) but not the last ray (2.0)
  filter.add(1, "laser", scanTimes(at(3.0), -0.01, 101), at(3.5));
  EXPECT_EQ(poll(filter, 3.6), 0u);
  odomAt(1.9);  // a late sample, inside the cache window: fills the gap
  EXPECT_EQ(poll(filter, 3.7), 1u);

  // Without it, the wait ends at the timeout and the reason is TooOld (data starts later).
  filter.add(2, "laser", scanTimes(at(3.4), -0.01, 300), at(3.7));
  EXPECT_EQ(poll(filter, 4.6), 0u);
  EXPECT_EQ(filter.size(), 1u);
  EXPECT_EQ(poll(filter, 4.8), 0u);
  ASSERT_EQ(drops_.size(), 1u);
  EXPECT_EQ(drops_[0].id, 2);
  EXPECT_EQ(drops_[0].reason, DropReason::TooOld);
  EXPECT_NE(drops_[0].detail.find("past"), std::string::npos) << drops_[0].detail;
  EXPECT_EQ(filter.counters().dropped_too_old, 1u);
}

TEST_F(MessageFilterTest, AFullQueueDropsTheOldestAndCountsIt) {
  auto& filter = make(2);
  filter.add(1, "laser", pointTimes(at(1.0)), at(1.0));
  filter.add(3, "laser", pointTimes(at(3.0)), at(3.0));
  filter.add(2, "laser", pointTimes(at(2.0)), at(3.0));
  EXPECT_EQ(filter.size(), 2u);
  ASSERT_EQ(drops_.size(), 1u);
  EXPECT_EQ(drops_[0].id, 1);
  EXPECT_EQ(drops_[0].reason, DropReason::QueueFull);
  EXPECT_EQ(filter.counters().dropped_queue_full, 1u);

  odomAt(0.5);
  odomAt(3.0);
  EXPECT_EQ(poll(filter, 3.1), 2u);
  EXPECT_EQ(delivered_, (std::vector<int>{2, 3}));
}

TEST_F(MessageFilterTest, AMessageWhoseTransformDoesNotArriveInTimeIsDroppedAndCounted) {
  auto& filter = make(10, 0.5);
  odomAt(9.0);
  filter.add(4, "laser", pointTimes(at(10.0)), at(10.0));
  EXPECT_EQ(poll(filter, 10.5), 0u);  // exactly the timeout: still waits
  EXPECT_EQ(filter.size(), 1u);
  EXPECT_TRUE(drops_.empty());
  EXPECT_EQ(poll(filter, 10.6), 0u);
  EXPECT_EQ(filter.size(), 0u);
  ASSERT_EQ(drops_.size(), 1u);
  EXPECT_EQ(drops_[0].reason, DropReason::Timeout);
  EXPECT_NE(drops_[0].detail.find("future"), std::string::npos) << drops_[0].detail;
  EXPECT_EQ(filter.counters().dropped_timeout, 1u);
  odomAt(11.0);  // too late: it is gone
  EXPECT_EQ(poll(filter, 10.7), 0u);
  EXPECT_TRUE(delivered_.empty());
}

TEST_F(MessageFilterTest, AnUnknownFrameIsUnreachableAfterTheTimeout) {
  auto& filter = make(10, 0.5);
  odomAt(9.0);
  odomAt(11.0);
  filter.add(5, "ghost", pointTimes(at(10.0)), at(10.0));
  EXPECT_EQ(poll(filter, 10.2), 0u);
  EXPECT_EQ(filter.size(), 1u);  // it may still appear
  EXPECT_EQ(poll(filter, 10.6), 0u);
  ASSERT_EQ(drops_.size(), 1u);
  EXPECT_EQ(drops_[0].reason, DropReason::Unreachable);
  EXPECT_NE(drops_[0].detail.find("'ghost'"), std::string::npos) << drops_[0].detail;
  EXPECT_EQ(filter.counters().dropped_unreachable, 1u);

  // A disconnected tree is unreachable too.
  ASSERT_EQ(buffer_.setTransform(edge("world", "island", 0.0, 1.0), true), SetStatus::Ok);
  filter.add(6, "island", pointTimes(at(10.0)), at(11.0));
  EXPECT_EQ(poll(filter, 11.6), 0u);
  EXPECT_EQ(filter.counters().dropped_unreachable, 2u);
}

TEST_F(MessageFilterTest, AMessageOlderThanTheBufferHoldsIsDroppedAtOnce) {
  auto& filter = make();
  odomAt(90.0);
  odomAt(100.0);  // cache_time 10 s: nothing before 90 s can be stored any more
  EXPECT_EQ(filter.add(8, "laser", pointTimes(at(50.0)), at(100.0)), AddStatus::Dropped);
  EXPECT_EQ(filter.size(), 0u);
  ASSERT_EQ(drops_.size(), 1u);
  EXPECT_EQ(drops_[0].reason, DropReason::TooOld);
  EXPECT_EQ(filter.counters().dropped_too_old, 1u);
  // Inside the window it waits (a late sample may still come).
  EXPECT_EQ(filter.add(9, "laser", pointTimes(at(91.0)), at(100.0)), AddStatus::Held);
  EXPECT_EQ(poll(filter, 100.0), 1u);
}

TEST_F(MessageFilterTest, InvalidFramesAndStampsAreDroppedWithTheirReason) {
  auto& filter = make();
  odomAt(1.0);
  EXPECT_EQ(filter.add(1, "", pointTimes(at(1.0)), at(1.0)), AddStatus::Dropped);
  EXPECT_EQ(filter.add(2, "laser", pointTimes(TimePoint{0}), at(1.0)), AddStatus::Dropped);
  EXPECT_EQ(filter.add(3, "laser", pointTimes(at(-1.0)), at(1.0)), AddStatus::Dropped);
  EXPECT_EQ(filter.add(4, "laser", scanTimes(at(1.0), std::nan(""), 10), at(1.0)),
            AddStatus::Dropped);
  EXPECT_EQ(filter.add(5, "laser", MessageTimes{at(1.0), at(1.1), at(1.2)}, at(1.0)),
            AddStatus::Dropped);  // stamp outside its span
  EXPECT_EQ(filter.add(6, "laser", at(1.2), at(1.1), at(1.0)), AddStatus::Dropped);
  EXPECT_EQ(filter.counters().dropped_invalid_frame, 1u);
  EXPECT_EQ(filter.counters().dropped_invalid_stamp, 5u);
  EXPECT_EQ(filter.counters().received, 6u);
  EXPECT_EQ(filter.size(), 0u);
  ASSERT_EQ(drops_.size(), 6u);
  EXPECT_EQ(drops_[0].reason, DropReason::InvalidFrame);
  EXPECT_EQ(drops_[1].reason, DropReason::InvalidStamp);
}

TEST_F(MessageFilterTest, DeliversInStampOrder) {
  auto& filter = make();
  odomAt(1.0);
  filter.add(3, "laser", pointTimes(at(3.0)), at(3.0));
  filter.add(1, "laser", pointTimes(at(1.5)), at(3.0));
  filter.add(2, "laser", pointTimes(at(2.0)), at(3.0));
  filter.add(22, "laser", pointTimes(at(2.0)), at(3.0));  // same stamp: arrival order
  EXPECT_EQ(poll(filter, 3.0), 0u);
  odomAt(2.0);  // 1.5 and 2.0 are ready, 3.0 is not
  EXPECT_EQ(poll(filter, 3.0), 3u);
  EXPECT_EQ(delivered_, (std::vector<int>{1, 2, 22}));
  odomAt(3.0);
  EXPECT_EQ(poll(filter, 3.0), 1u);
  EXPECT_EQ(delivered_, (std::vector<int>{1, 2, 22, 3}));

  // Older than what was delivered: dropped, so the consumer never sees time go back.
  EXPECT_EQ(filter.add(0, "laser", pointTimes(at(2.5)), at(3.0)), AddStatus::Dropped);
  EXPECT_EQ(filter.counters().dropped_out_of_order, 1u);
}

TEST_F(MessageFilterTest, AWaitingMessageHoldsBackNewerReadyOnesUntilItIsDropped) {
  auto& filter = make(10, 0.5);
  odomAt(1.0);
  odomAt(3.0);
  filter.add(1, "ghost", pointTimes(at(1.5)), at(3.0));
  filter.add(2, "laser", pointTimes(at(2.0)), at(3.0));
  EXPECT_EQ(poll(filter, 3.2), 0u);
  EXPECT_TRUE(delivered_.empty());
  EXPECT_EQ(poll(filter, 3.6), 1u);  // the ghost timed out, then the laser one went
  EXPECT_EQ(delivered_, std::vector<int>{2});
  EXPECT_EQ(filter.counters().dropped_unreachable, 1u);
}

TEST_F(MessageFilterTest, EveryTargetFrameMustBeReachable) {
  auto& filter = make(10, 1.0, {"odom", "map"});
  odomAt(1.0);
  odomAt(3.0);
  filter.add(1, "laser", pointTimes(at(2.0)), at(3.0));
  EXPECT_EQ(poll(filter, 3.0), 0u);
  ASSERT_EQ(buffer_.setTransform(edge("map", "odom", 0.0, 5.0), true), SetStatus::Ok);
  EXPECT_EQ(poll(filter, 3.0), 1u);
}

TEST_F(MessageFilterTest, ClearDropsHeldMessagesAsClearedAndAcceptsOlderStampsAgain) {
  auto& filter = make();
  odomAt(9.0);
  odomAt(10.0);
  filter.add(1, "laser", pointTimes(at(10.0)), at(10.0));
  EXPECT_EQ(poll(filter, 10.0), 1u);
  filter.add(2, "laser", pointTimes(at(11.0)), at(11.0));
  filter.add(3, "laser", pointTimes(at(12.0)), at(12.0));

  // The clock jumped back to 2 s and the listener cleared the buffer.
  buffer_.clear();
  filter.clear();
  EXPECT_EQ(filter.size(), 0u);
  EXPECT_EQ(filter.counters().dropped_cleared, 2u);
  ASSERT_EQ(drops_.size(), 2u);
  EXPECT_EQ(drops_[0].reason, DropReason::Cleared);

  ASSERT_EQ(buffer_.setTransform(edge("base_link", "laser", 0.0, 0.3), true), SetStatus::Ok);
  odomAt(2.0);
  EXPECT_EQ(filter.add(4, "laser", pointTimes(at(2.0)), at(2.0)), AddStatus::Held);
  EXPECT_EQ(poll(filter, 2.0), 1u);
  EXPECT_EQ(delivered_, (std::vector<int>{1, 4}));
  const MessageFilterCounters& c = filter.counters();
  EXPECT_EQ(c.received, c.delivered + c.dropped() + filter.size());
}

TEST_F(MessageFilterTest, TheCallbackMayAddAndTheMessageMayBeMovedFrom) {
  MessageFilter<std::string> filter(buffer_, MessageFilterParams{{"odom"}, 10, 1.0});
  odomAt(1.0);
  odomAt(5.0);
  std::vector<std::string> got;
  filter.add("first", "laser", pointTimes(at(2.0)), at(2.0));
  const auto deliver = [&](std::string& message) {
    got.push_back(std::move(message));
    if (got.size() == 1) filter.add("second", "laser", pointTimes(at(3.0)), at(2.0));
  };
  EXPECT_EQ(filter.poll(at(2.0), deliver), 2u);
  EXPECT_EQ(got, (std::vector<std::string>{"first", "second"}));
}

TEST(MessageFilterParams, InvalidParametersAreRefused) {
  TransformBuffer buffer;
  EXPECT_FALSE(MessageFilterParams{}.validate().empty());  // no target frame
  EXPECT_TRUE((MessageFilterParams{{"odom"}, 1, 0.0}.validate().empty()));
  EXPECT_EQ((MessageFilterParams{{"odom"}, 0, 1.0}.validate().size()), 1u);
  EXPECT_EQ((MessageFilterParams{{"odom", ""}, 1, 1.0}.validate().size()), 1u);
  EXPECT_EQ((MessageFilterParams{{"odom"}, 1, -1.0}.validate().size()), 1u);
  EXPECT_EQ((MessageFilterParams{{"odom"}, 1, std::nan("")}.validate().size()), 1u);
  EXPECT_THROW((MessageFilter<int>(buffer, MessageFilterParams{{"odom"}, 0, 1.0})),
               std::invalid_argument);
}

}  // namespace
}  // namespace amr::tf
