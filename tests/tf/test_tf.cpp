#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "amr/geometry/angles.hpp"
#include "amr/tf/transform_buffer.hpp"

namespace amr::tf {
namespace {

using geometry::kPi;
using geometry::quaternionFromYaw;
using geometry::Transform3;
using geometry::yawFromQuaternion;

constexpr double kTol = 1e-12;

StampedTransform edge(const std::string& parent, const std::string& child, double stamp_s,
                      const Eigen::Vector3d& translation, double yaw_rad) {
  return {parent, child, timeFromSeconds(stamp_s), {translation, quaternionFromYaw(yaw_rad)}};
}

TimePoint at(double seconds) {
  return timeFromSeconds(seconds);
}

// map -> odom -> base_link -> {laser, camera}: five frames, four edges, two of them dynamic.
class TreeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(buffer_.setTransform(edge("map", "odom", 0.0, {1.0, 0.0, 0.0}, 0.0), true),
              SetStatus::Ok);
    ASSERT_EQ(buffer_.setTransform(edge("odom", "base_link", 1.0, {2.0, 1.0, 0.0}, kPi / 2), false),
              SetStatus::Ok);
    ASSERT_EQ(buffer_.setTransform(edge("base_link", "laser", 1.0, {0.5, 0.0, 0.2}, 0.0), false),
              SetStatus::Ok);
    ASSERT_EQ(
        buffer_.setTransform(edge("base_link", "camera", 0.0, {0.0, 0.3, 0.0}, -kPi / 2), true),
        SetStatus::Ok);
  }
  TransformBuffer buffer_;
};

TEST_F(TreeTest, ComposesUpTheTreeByHand) {
  const auto result = buffer_.lookup("map", "laser", at(1.0));
  ASSERT_TRUE(result.ok()) << result.error().message;
  // Laser origin in base_link (0.5, 0, 0.2); base_link is rotated +90 deg at (2, 1) in odom, so
  // (0, 0.5, 0.2) + (2, 1, 0) = (2, 1.5, 0.2); odom is at (1, 0, 0) in map.
  EXPECT_TRUE(result->transform.translation.isApprox(Eigen::Vector3d(3.0, 1.5, 0.2), kTol));
  EXPECT_NEAR(yawFromQuaternion(result->transform.rotation), kPi / 2, kTol);
  EXPECT_EQ(result->parent_frame, "map");
  EXPECT_EQ(result->child_frame, "laser");
  EXPECT_EQ(result->stamp, at(1.0));
}

TEST_F(TreeTest, ComposesAcrossBranchesThroughCommonAncestor) {
  // T_laser_camera = T_base_laser^-1 * T_base_camera.
  const auto result = buffer_.lookup("laser", "camera", at(1.0));
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_TRUE(result->transform.translation.isApprox(Eigen::Vector3d(-0.5, 0.3, -0.2), kTol));
  EXPECT_NEAR(yawFromQuaternion(result->transform.rotation), -kPi / 2, kTol);
  // The camera's +x axis points to the laser's -y.
  const Eigen::Vector3d p = result->transform.apply({1.0, 0.0, 0.0});
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(-0.5, -0.7, -0.2), kTol));
}

TEST_F(TreeTest, DownwardLookupIsTheInverse) {
  const auto up = buffer_.lookup("map", "camera", at(1.0));
  const auto down = buffer_.lookup("camera", "map", at(1.0));
  ASSERT_TRUE(up.ok() && down.ok());
  EXPECT_TRUE((up->transform * down->transform).isApprox(Transform3::identity(), 1e-12, 1e-12));
  // Camera origin by hand: base (2, 1) + R(90)(0, 0.3) = (1.7, 1), + map offset = (2.7, 1, 0).
  EXPECT_TRUE(up->transform.translation.isApprox(Eigen::Vector3d(2.7, 1.0, 0.0), kTol));
  EXPECT_NEAR(yawFromQuaternion(up->transform.rotation), 0.0, kTol);
}

TEST_F(TreeTest, SameFrameIsIdentity) {
  const auto result = buffer_.lookup("laser", "laser", at(123.0));
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result->transform.isApprox(Transform3::identity(), 0.0, 0.0));
}

TEST_F(TreeTest, FrameQueries) {
  EXPECT_EQ(buffer_.allFrames(),
            (std::vector<std::string>{"base_link", "camera", "laser", "map", "odom"}));
  EXPECT_EQ(buffer_.parentOf("laser"), "base_link");
  EXPECT_EQ(buffer_.parentOf("odom"), "map");
  EXPECT_EQ(buffer_.parentOf("map"), std::nullopt);
  EXPECT_EQ(buffer_.parentOf("nowhere"), std::nullopt);
  EXPECT_TRUE(buffer_.hasFrame("camera"));
  EXPECT_FALSE(buffer_.hasFrame("nowhere"));
  EXPECT_EQ(buffer_.sampleCount("camera"), 1u);
  EXPECT_FALSE(buffer_.timeRange("camera").has_value());  // static
  ASSERT_TRUE(buffer_.timeRange("base_link").has_value());
  EXPECT_EQ(buffer_.timeRange("base_link")->newest, at(1.0));
}

TEST_F(TreeTest, UnknownFrameIsTyped) {
  const auto result = buffer_.lookup("map", "gripper", at(1.0));
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.code(), LookupError::UnknownFrame);
  EXPECT_NE(result.error().message.find("gripper"), std::string::npos);
  EXPECT_EQ(buffer_.lookup("", "map", at(1.0)).code(), LookupError::UnknownFrame);
  std::string why;
  EXPECT_FALSE(buffer_.canTransform("gripper", "map", at(1.0), &why));
  EXPECT_NE(why.find("gripper"), std::string::npos);
  EXPECT_TRUE(buffer_.canTransform("map", "laser", at(1.0)));
}

TEST_F(TreeTest, DisconnectedTreesAreTyped) {
  ASSERT_EQ(buffer_.setTransform(edge("world", "dock", 1.0, {0.0, 0.0, 0.0}, 0.0), true),
            SetStatus::Ok);
  const auto result = buffer_.lookup("laser", "dock", at(1.0));
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.code(), LookupError::Disconnected);
  EXPECT_NE(result.error().message.find("laser"), std::string::npos);
  EXPECT_NE(result.error().message.find("dock"), std::string::npos);
  EXPECT_NE(result.error().message.find("world"), std::string::npos);
  EXPECT_EQ(buffer_.latestCommonTime("map", "dock").code(), LookupError::Disconnected);
}

TEST(TransformBuffer, InterpolatesBetweenSamples) {
  TransformBuffer buffer;
  ASSERT_EQ(buffer.setTransform(edge("odom", "base_link", 1.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::Ok);
  ASSERT_EQ(buffer.setTransform(edge("odom", "base_link", 3.0, {2.0, 4.0, -1.0}, kPi / 2), false),
            SetStatus::Ok);

  const auto mid = buffer.lookup("odom", "base_link", at(2.0));
  ASSERT_TRUE(mid.ok()) << mid.error().message;
  EXPECT_TRUE(mid->transform.translation.isApprox(Eigen::Vector3d(1.0, 2.0, -0.5), kTol));
  EXPECT_NEAR(yawFromQuaternion(mid->transform.rotation), kPi / 4, kTol);

  const auto quarter = buffer.lookup("odom", "base_link", at(1.5));
  ASSERT_TRUE(quarter.ok());
  EXPECT_TRUE(quarter->transform.translation.isApprox(Eigen::Vector3d(0.5, 1.0, -0.25), kTol));
  const Eigen::Quaterniond expected =
      quaternionFromYaw(0.0).slerp(0.25, quaternionFromYaw(kPi / 2));
  EXPECT_TRUE(quarter->transform.rotation.isApprox(expected, 1e-12));
  EXPECT_NEAR(yawFromQuaternion(quarter->transform.rotation), kPi / 8, kTol);

  // The inverse lookup interpolates the same edge.
  const auto inverse = buffer.lookup("base_link", "odom", at(2.0));
  ASSERT_TRUE(inverse.ok());
  EXPECT_TRUE((inverse->transform * mid->transform).isApprox(Transform3::identity(), kTol, kTol));

  // Exact sample stamps return the samples themselves.
  const auto end = buffer.lookup("odom", "base_link", at(3.0));
  ASSERT_TRUE(end.ok());
  EXPECT_TRUE(end->transform.translation.isApprox(Eigen::Vector3d(2.0, 4.0, -1.0), kTol));
}

TEST(TransformBuffer, InterpolatesAcrossNanosecondStamps) {
  TransformBuffer buffer;
  const TimePoint t0{1'700'000'000'000'000'000};
  const TimePoint t1 = t0 + TimePoint{100};  // 100 ns apart, huge epoch offset
  buffer.setTransform({"a", "b", t0, {Eigen::Vector3d(0.0, 0.0, 0.0), quaternionFromYaw(0.0)}},
                      false);
  buffer.setTransform({"a", "b", t1, {Eigen::Vector3d(1.0, 0.0, 0.0), quaternionFromYaw(0.0)}},
                      false);
  const auto result = buffer.lookup("a", "b", t0 + TimePoint{25});
  ASSERT_TRUE(result.ok());
  EXPECT_NEAR(result->transform.translation.x(), 0.25, kTol);
}

TEST(TransformBuffer, OutOfOrderSamplesAreSorted) {
  TransformBuffer buffer;
  for (const double t : {3.0, 1.0, 2.0}) {
    ASSERT_EQ(buffer.setTransform(edge("a", "b", t, {t, 0.0, 0.0}, 0.0), false), SetStatus::Ok);
  }
  EXPECT_EQ(buffer.sampleCount("b"), 3u);
  const auto result = buffer.lookup("a", "b", at(1.25));
  ASSERT_TRUE(result.ok());
  EXPECT_NEAR(result->transform.translation.x(), 1.25, kTol);
  // An equal stamp replaces the sample rather than duplicating it.
  ASSERT_EQ(buffer.setTransform(edge("a", "b", 2.0, {7.0, 0.0, 0.0}, 0.0), false), SetStatus::Ok);
  EXPECT_EQ(buffer.sampleCount("b"), 3u);
  EXPECT_NEAR(buffer.lookup("a", "b", at(2.0))->transform.translation.x(), 7.0, kTol);
}

TEST(TransformBuffer, LatestTimeIsNewestCommonTime) {
  TransformBuffer buffer;
  // odom->base_link has data up to 3 s, base_link->arm only up to 2 s.
  buffer.setTransform(edge("odom", "base_link", 1.0, {0.0, 0.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("odom", "base_link", 3.0, {2.0, 0.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("base_link", "arm", 0.5, {0.0, 1.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("base_link", "arm", 2.0, {0.0, 1.0, 0.0}, 0.0), false);
  EXPECT_EQ(*buffer.latestCommonTime("odom", "arm"), at(2.0));
  EXPECT_EQ(*buffer.latestCommonTime("odom", "base_link"), at(3.0));

  const auto result = buffer.lookup("odom", "arm", kLatestTime);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_EQ(result->stamp, at(2.0));
  EXPECT_TRUE(result->transform.translation.isApprox(Eigen::Vector3d(1.0, 1.0, 0.0), kTol));
}

TEST(TransformBuffer, StaticEdgesAreValidAtAnyTime) {
  TransformBuffer buffer;
  ASSERT_EQ(buffer.setTransform(edge("base_link", "laser", 5.0, {0.1, 0.0, 0.3}, kPi), true),
            SetStatus::Ok);
  for (const TimePoint t : {kLatestTime, at(0.001), at(5.0), at(1e6), at(-100.0)}) {
    const auto result = buffer.lookup("base_link", "laser", t);
    ASSERT_TRUE(result.ok()) << result.error().message;
    EXPECT_TRUE(result->transform.translation.isApprox(Eigen::Vector3d(0.1, 0.0, 0.3), kTol));
  }
  // An all-static path at "latest" reports stamp 0, like tf2.
  EXPECT_EQ(buffer.lookup("base_link", "laser", kLatestTime)->stamp, kLatestTime);

  // Mixed with a dynamic edge, only the dynamic one limits the time.
  buffer.setTransform(edge("odom", "base_link", 10.0, {1.0, 0.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("odom", "base_link", 20.0, {2.0, 0.0, 0.0}, 0.0), false);
  const auto mixed = buffer.lookup("odom", "laser", at(15.0));
  ASSERT_TRUE(mixed.ok());
  EXPECT_TRUE(mixed->transform.translation.isApprox(Eigen::Vector3d(1.6, 0.0, 0.3), kTol));
  EXPECT_EQ(buffer.lookup("odom", "laser", kLatestTime)->stamp, at(20.0));

  // Re-sending a static edge replaces it.
  ASSERT_EQ(buffer.setTransform(edge("base_link", "laser", 6.0, {0.2, 0.0, 0.3}, kPi), true),
            SetStatus::Ok);
  EXPECT_NEAR(buffer.lookup("base_link", "laser", at(1.0))->transform.translation.x(), 0.2, kTol);
}

TEST(TransformBuffer, RefusesExtrapolationWithoutTolerance) {
  TransformBuffer buffer;  // tolerance 0
  buffer.setTransform(edge("odom", "base_link", 1.0, {0.0, 0.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("odom", "base_link", 3.0, {2.0, 0.0, 0.0}, 0.0), false);

  const auto future = buffer.lookup("odom", "base_link", at(3.001));
  ASSERT_FALSE(future.ok());
  EXPECT_EQ(future.code(), LookupError::ExtrapolationFuture);
  EXPECT_NE(future.error().message.find("base_link"), std::string::npos);
  EXPECT_NE(future.error().message.find("3.001000000 s"), std::string::npos);
  EXPECT_NE(future.error().message.find("3.000000000 s"), std::string::npos);

  const auto past = buffer.lookup("odom", "base_link", at(0.999));
  ASSERT_FALSE(past.ok());
  EXPECT_EQ(past.code(), LookupError::ExtrapolationPast);
  EXPECT_NE(past.error().message.find("past"), std::string::npos);

  // The very first nanosecond past the end is already refused.
  EXPECT_EQ(buffer.lookup("odom", "base_link", at(3.0) + TimePoint{1}).code(),
            LookupError::ExtrapolationFuture);
  EXPECT_FALSE(buffer.canTransform("odom", "base_link", at(4.0)));
}

TEST(TransformBuffer, SingleSampleIsOnlyValidAtItsStamp) {
  TransformBuffer buffer;
  buffer.setTransform(edge("odom", "base_link", 2.0, {1.0, 0.0, 0.0}, 0.0), false);
  EXPECT_TRUE(buffer.lookup("odom", "base_link", at(2.0)).ok());
  EXPECT_TRUE(buffer.lookup("odom", "base_link", kLatestTime).ok());
  EXPECT_EQ(buffer.lookup("odom", "base_link", at(2.5)).code(), LookupError::ExtrapolationFuture);
  EXPECT_EQ(buffer.lookup("odom", "base_link", at(1.5)).code(), LookupError::ExtrapolationPast);
}

TEST(TransformBuffer, AcceptsExtrapolationWithinToleranceByClamping) {
  TransformBuffer buffer({.cache_time_s = 10.0, .extrapolation_tolerance_s = 0.2});
  buffer.setTransform(edge("map", "odom", 0.0, {0.0, 1.0, 0.0}, 0.0), true);
  buffer.setTransform(edge("odom", "base_link", 1.0, {0.0, 0.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("odom", "base_link", 3.0, {2.0, 0.0, 0.0}, kPi / 2), false);

  const auto ahead = buffer.lookup("map", "base_link", at(3.15));
  ASSERT_TRUE(ahead.ok()) << ahead.error().message;
  EXPECT_TRUE(ahead->transform.translation.isApprox(Eigen::Vector3d(2.0, 1.0, 0.0), kTol));
  EXPECT_NEAR(yawFromQuaternion(ahead->transform.rotation), kPi / 2, kTol);
  EXPECT_EQ(ahead->stamp, at(3.15));  // the requested time, data clamped to the newest sample

  const auto behind = buffer.lookup("map", "base_link", at(0.85));
  ASSERT_TRUE(behind.ok());
  EXPECT_TRUE(behind->transform.translation.isApprox(Eigen::Vector3d(0.0, 1.0, 0.0), kTol));

  EXPECT_TRUE(buffer.lookup("map", "base_link", at(3.2)).ok());  // exactly at the tolerance
  EXPECT_EQ(buffer.lookup("map", "base_link", at(3.25)).code(), LookupError::ExtrapolationFuture);
  EXPECT_EQ(buffer.lookup("map", "base_link", at(0.75)).code(), LookupError::ExtrapolationPast);
}

TEST(TransformBuffer, DropsHistoryOlderThanCacheTime) {
  TransformBuffer buffer({.cache_time_s = 10.0, .extrapolation_tolerance_s = 0.0});
  for (int i = 0; i <= 20; ++i) {
    ASSERT_EQ(buffer.setTransform(edge("odom", "base_link", i, {1.0 * i, 0.0, 0.0}, 0.0), false),
              SetStatus::Ok);
  }
  ASSERT_TRUE(buffer.timeRange("base_link").has_value());
  EXPECT_EQ(buffer.timeRange("base_link")->oldest, at(10.0));
  EXPECT_EQ(buffer.timeRange("base_link")->newest, at(20.0));
  EXPECT_EQ(buffer.sampleCount("base_link"), 11u);
  EXPECT_EQ(buffer.counters().samples_expired, 10u);

  EXPECT_EQ(buffer.lookup("odom", "base_link", at(5.0)).code(), LookupError::ExtrapolationPast);
  EXPECT_NEAR(buffer.lookup("odom", "base_link", at(10.5))->transform.translation.x(), 10.5, kTol);

  // A sample that would be dropped immediately is refused and changes nothing.
  EXPECT_EQ(buffer.setTransform(edge("odom", "base_link", 9.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::TooOld);
  EXPECT_EQ(buffer.sampleCount("base_link"), 11u);
  // Older than the oldest but within cache_time is still accepted.
  buffer.setTransform(edge("odom", "base_link", 30.0, {30.0, 0.0, 0.0}, 0.0), false);
  EXPECT_EQ(buffer.timeRange("base_link")->oldest, at(20.0));
  EXPECT_EQ(buffer.setTransform(edge("odom", "base_link", 19.5, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::TooOld);
  EXPECT_EQ(buffer.setTransform(edge("odom", "base_link", 20.5, {20.5, 0.0, 0.0}, 0.0), false),
            SetStatus::Ok);
}

TEST(TransformBuffer, RejectsBadInputWithoutChangingState) {
  TransformBuffer buffer;
  ASSERT_EQ(buffer.setTransform(edge("odom", "base_link", 1.0, {1.0, 0.0, 0.0}, 0.0), false),
            SetStatus::Ok);

  StampedTransform nan_translation = edge("odom", "base_link", 2.0, {NAN, 0.0, 0.0}, 0.0);
  EXPECT_EQ(buffer.setTransform(nan_translation, false), SetStatus::NonFinite);
  StampedTransform nan_rotation = edge("odom", "base_link", 2.0, {0.0, 0.0, 0.0}, 0.0);
  nan_rotation.transform.rotation.x() = NAN;
  EXPECT_EQ(buffer.setTransform(nan_rotation, false), SetStatus::NonFinite);
  StampedTransform zero_rotation = edge("odom", "base_link", 2.0, {0.0, 0.0, 0.0}, 0.0);
  zero_rotation.transform.rotation.coeffs().setZero();
  EXPECT_EQ(buffer.setTransform(zero_rotation, false), SetStatus::InvalidRotation);
  EXPECT_EQ(buffer.setTransform(edge("", "base_link", 2.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::EmptyFrameName);
  EXPECT_EQ(buffer.setTransform(edge("odom", "", 2.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::EmptyFrameName);
  EXPECT_EQ(buffer.setTransform(edge("odom", "odom", 2.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::SelfParent);
  EXPECT_EQ(buffer.setTransform(edge("odom", "base_link", 2.0, {0.0, 0.0, 0.0}, 0.0), true),
            SetStatus::StaticDynamicConflict);

  EXPECT_EQ(buffer.sampleCount("base_link"), 1u);
  EXPECT_EQ(buffer.allFrames(), (std::vector<std::string>{"base_link", "odom"}));
  EXPECT_EQ(buffer.counters().accepted, 1u);
  EXPECT_EQ(buffer.counters().rejected, 7u);
  EXPECT_NEAR(buffer.lookup("odom", "base_link", at(1.0))->transform.translation.x(), 1.0, kTol);
}

TEST(TransformBuffer, NormalisesSlightlyOffUnitQuaternions) {
  TransformBuffer buffer;
  StampedTransform t = edge("a", "b", 1.0, {0.0, 0.0, 0.0}, 0.3);
  t.transform.rotation.coeffs() *= 1.0005;
  ASSERT_EQ(buffer.setTransform(t, true), SetStatus::Ok);
  EXPECT_NEAR(buffer.lookup("a", "b", at(1.0))->transform.rotation.norm(), 1.0, kTol);
}

TEST(TransformBuffer, SecondParentRules) {
  TransformBuffer buffer;
  buffer.setTransform(edge("map", "odom", 0.0, {0.0, 0.0, 0.0}, 0.0), true);
  buffer.setTransform(edge("world", "other", 0.0, {0.0, 0.0, 0.0}, 0.0), true);

  // A static child cannot get another parent.
  EXPECT_EQ(buffer.setTransform(edge("world", "odom", 1.0, {0.0, 0.0, 0.0}, 0.0), true),
            SetStatus::ConflictingParent);
  EXPECT_EQ(buffer.parentOf("odom"), "map");

  // A dynamic child: an older or same-time sample from another parent is refused...
  buffer.setTransform(edge("odom", "base_link", 5.0, {1.0, 0.0, 0.0}, 0.0), false);
  EXPECT_EQ(buffer.setTransform(edge("other", "base_link", 4.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::ConflictingParent);
  EXPECT_EQ(buffer.setTransform(edge("other", "base_link", 5.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::ConflictingParent);
  EXPECT_EQ(buffer.parentOf("base_link"), "odom");

  // ...and a newer one wins: the old history is dropped.
  EXPECT_EQ(buffer.setTransform(edge("other", "base_link", 6.0, {0.0, 2.0, 0.0}, 0.0), false),
            SetStatus::Reparented);
  EXPECT_EQ(buffer.parentOf("base_link"), "other");
  EXPECT_EQ(buffer.sampleCount("base_link"), 1u);
  EXPECT_EQ(buffer.counters().reparented, 1u);
  const auto result = buffer.lookup("world", "base_link", at(6.0));
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_NEAR(result->transform.translation.y(), 2.0, kTol);
  EXPECT_EQ(buffer.lookup("map", "base_link", at(6.0)).code(), LookupError::Disconnected);
}

TEST(TransformBuffer, RefusesCycles) {
  TransformBuffer buffer;
  buffer.setTransform(edge("a", "b", 1.0, {0.0, 0.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("b", "c", 1.0, {0.0, 0.0, 0.0}, 0.0), false);
  buffer.setTransform(edge("c", "d", 1.0, {0.0, 0.0, 0.0}, 0.0), true);
  EXPECT_EQ(buffer.setTransform(edge("d", "a", 1.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::WouldCreateCycle);
  // Re-parenting b under its own descendant is a cycle too.
  EXPECT_EQ(buffer.setTransform(edge("d", "b", 2.0, {0.0, 0.0, 0.0}, 0.0), false),
            SetStatus::WouldCreateCycle);
  EXPECT_EQ(buffer.parentOf("a"), std::nullopt);
  EXPECT_EQ(buffer.parentOf("b"), "a");
  EXPECT_TRUE(buffer.lookup("a", "d", at(1.0)).ok());
}

TEST(TransformBuffer, ClearForgetsEverything) {
  TransformBuffer buffer;
  buffer.setTransform(edge("a", "b", 1.0, {0.0, 0.0, 0.0}, 0.0), false);
  buffer.clear();
  EXPECT_TRUE(buffer.allFrames().empty());
  EXPECT_EQ(buffer.lookup("a", "b", at(1.0)).code(), LookupError::UnknownFrame);
}

TEST(BufferParams, ValidateAndConstructor) {
  EXPECT_TRUE(BufferParams{}.validate().empty());
  EXPECT_EQ(
      (BufferParams{.cache_time_s = -1.0, .extrapolation_tolerance_s = NAN}).validate().size(), 2u);
  EXPECT_THROW(TransformBuffer(BufferParams{.cache_time_s = INFINITY}), std::invalid_argument);
}

TEST(Result, AccessingTheWrongSideThrows) {
  const Result<int> good = 3;
  EXPECT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  EXPECT_THROW((void)good.error(), std::logic_error);
  const Result<int> bad = Result<int>::failure(LookupError::Disconnected, "no path");
  EXPECT_FALSE(bad);
  EXPECT_EQ(bad.code(), LookupError::Disconnected);
  EXPECT_EQ(bad.valueOr(7), 7);
  EXPECT_THROW((void)bad.value(), std::logic_error);
  EXPECT_EQ(toString(LookupError::ExtrapolationFuture), "ExtrapolationFuture");
  EXPECT_EQ(toString(SetStatus::Reparented), "Reparented");
}

// Message stamps are converted in amr/runtime/time.hpp (tests/middleware/test_time.cpp).
TEST(Time, SecondsConversions) {
  EXPECT_EQ(timeFromSeconds(12.5), TimePoint{12'500'000'000});
  EXPECT_DOUBLE_EQ(toSeconds(timeFromSeconds(0.25)), 0.25);
  EXPECT_EQ(durationFromSeconds(NAN), Duration{0});
  EXPECT_EQ(durationFromSeconds(1e-9 * 0.6), Duration{1});  // rounded, not truncated
}

}  // namespace
}  // namespace amr::tf
