#pragma once

#include <chrono>
#include <cstdint>

namespace amr::tf {

/// A stamp: nanoseconds since the clock epoch of whoever fills the buffer (system or sim time).
/// Plain value; the buffer never reads a clock. TimePoint{0} means "latest common time" in
/// lookups, as in tf2. Message stamps convert in one place, outside this DDS-free library:
/// amr/runtime/time.hpp (toTimeMsg, toNanoseconds).
using TimePoint = std::chrono::nanoseconds;
using Duration = std::chrono::nanoseconds;

inline constexpr TimePoint kLatestTime{0};

/// Rounded to the nearest nanosecond; non-finite input gives 0.
Duration durationFromSeconds(double seconds);
inline TimePoint timeFromSeconds(double seconds) {
  return durationFromSeconds(seconds);
}

double toSeconds(Duration duration);

}  // namespace amr::tf
