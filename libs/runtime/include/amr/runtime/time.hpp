// Message stamps (builtin_interfaces/Time) <-> nanoseconds since the clock epoch: the one
// conversion between the two (libs/tf keeps plain int64 ns and knows no message type). Stamps
// are wall-clock (CLOCK_REALTIME) or simulated time.
#pragma once

#include <cstdint>
#include <limits>

#include "amr/msg/types.hpp"

namespace amr {

inline constexpr int64_t kNsPerSecond = 1'000'000'000;

// Floors, so nanosec stays in [0, 1e9) before the epoch too (-1 ns is {-1, 999999999}). A time
// beyond what the int32 `sec` holds saturates at its limits instead of wrapping around.
constexpr msg::Time toTimeMsg(int64_t ns) {
  constexpr int64_t kMinSec = std::numeric_limits<int32_t>::min();
  constexpr int64_t kMaxSec = std::numeric_limits<int32_t>::max();
  int64_t sec = ns / kNsPerSecond;
  int64_t rem = ns % kNsPerSecond;
  if (rem < 0) {
    rem += kNsPerSecond;
    --sec;
  }
  msg::Time t{};
  if (sec < kMinSec) {
    t.sec = static_cast<int32_t>(kMinSec);
    t.nanosec = 0;
  } else if (sec > kMaxSec) {
    t.sec = static_cast<int32_t>(kMaxSec);
    t.nanosec = static_cast<uint32_t>(kNsPerSecond - 1);
  } else {
    t.sec = static_cast<int32_t>(sec);
    t.nanosec = static_cast<uint32_t>(rem);
  }
  return t;
}

// Exact for every message; a nanosec of 1e9 or more (not normalised) carries into the seconds.
constexpr int64_t toNanoseconds(const msg::Time& t) {
  return static_cast<int64_t>(t.sec) * kNsPerSecond + static_cast<int64_t>(t.nanosec);
}

inline double toSeconds(const msg::Time& t) {
  return static_cast<double>(t.sec) + static_cast<double>(t.nanosec) * 1e-9;
}

}  // namespace amr
