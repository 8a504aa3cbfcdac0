// The one stamp conversion (amr/runtime/time.hpp): builtin_interfaces/Time <-> int64 ns, before
// the epoch, at the int32 limits of `sec`, and with a nanosec that is not normalised.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "amr/runtime/time.hpp"

namespace {

using amr::toNanoseconds;
using amr::toTimeMsg;

constexpr int64_t kSecMax = std::numeric_limits<int32_t>::max();
constexpr int64_t kSecMin = std::numeric_limits<int32_t>::min();
constexpr int64_t kLastNs = kSecMax * 1'000'000'000 + 999'999'999;  // {INT32_MAX, 999999999}
constexpr int64_t kFirstNs = kSecMin * 1'000'000'000;               // {INT32_MIN, 0}

static_assert(toNanoseconds(toTimeMsg(-1)) == -1, "usable in constant expressions");

TEST(StampConversion, RoundTripsEveryRepresentableTime) {
  for (const int64_t ns :
       {int64_t{0}, int64_t{1}, int64_t{-1}, int64_t{999'999'999}, int64_t{1'000'000'000},
        int64_t{-1'000'000'000}, int64_t{-1'000'000'001}, int64_t{-1'500'000'000},
        int64_t{1'700'000'000'123'456'789}, kLastNs, kLastNs - 1, kFirstNs, kFirstNs + 1}) {
    const amr::msg::Time t = toTimeMsg(ns);
    EXPECT_LT(t.nanosec, 1'000'000'000U) << ns;
    EXPECT_EQ(toNanoseconds(t), ns) << ns;
  }
}

TEST(StampConversion, TimesBeforeTheEpochFloorSoNanosecStaysPositive) {
  amr::msg::Time t = toTimeMsg(-1);
  EXPECT_EQ(t.sec, -1);
  EXPECT_EQ(t.nanosec, 999'999'999U);
  t = toTimeMsg(-1'500'000'000);
  EXPECT_EQ(t.sec, -2);
  EXPECT_EQ(t.nanosec, 500'000'000U);
  t = toTimeMsg(-1'000'000'000);
  EXPECT_EQ(t.sec, -1);
  EXPECT_EQ(t.nanosec, 0U);
}

TEST(StampConversion, Int32SecondLimitsAreExactAndBeyondSaturates) {
  amr::msg::Time t = toTimeMsg(kLastNs);
  EXPECT_EQ(t.sec, std::numeric_limits<int32_t>::max());
  EXPECT_EQ(t.nanosec, 999'999'999U);
  t = toTimeMsg(kFirstNs);
  EXPECT_EQ(t.sec, std::numeric_limits<int32_t>::min());
  EXPECT_EQ(t.nanosec, 0U);
  // One nanosecond beyond either end, and the int64 extremes, stick to the limit.
  for (const int64_t ns : {kLastNs + 1, std::numeric_limits<int64_t>::max()}) {
    t = toTimeMsg(ns);
    EXPECT_EQ(t.sec, std::numeric_limits<int32_t>::max()) << ns;
    EXPECT_EQ(t.nanosec, 999'999'999U) << ns;
  }
  for (const int64_t ns : {kFirstNs - 1, std::numeric_limits<int64_t>::min()}) {
    t = toTimeMsg(ns);
    EXPECT_EQ(t.sec, std::numeric_limits<int32_t>::min()) << ns;
    EXPECT_EQ(t.nanosec, 0U) << ns;
  }
}

TEST(StampConversion, NanosecOfASecondOrMoreCarriesIntoTheSeconds) {
  amr::msg::Time in{};
  in.sec = 1;
  in.nanosec = 1'500'000'000U;
  EXPECT_EQ(toNanoseconds(in), 2'500'000'000);
  const amr::msg::Time normalised = toTimeMsg(toNanoseconds(in));
  EXPECT_EQ(normalised.sec, 2);
  EXPECT_EQ(normalised.nanosec, 500'000'000U);
  // The largest message is still exact in int64.
  in.sec = std::numeric_limits<int32_t>::max();
  in.nanosec = std::numeric_limits<uint32_t>::max();
  EXPECT_EQ(toNanoseconds(in), kSecMax * 1'000'000'000 + 4'294'967'295);
  in.sec = -1;
  in.nanosec = 2'000'000'001U;
  EXPECT_EQ(toNanoseconds(in), 1'000'000'001);
}

TEST(StampConversion, SecondsAsDouble) {
  amr::msg::Time t{};
  t.sec = -2;
  t.nanosec = 500'000'000U;
  EXPECT_DOUBLE_EQ(amr::toSeconds(t), -1.5);
}

}  // namespace
