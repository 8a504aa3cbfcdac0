#include "amr/tf/time.hpp"

#include <cmath>
#include <limits>

namespace amr::tf {

Duration durationFromSeconds(double seconds) {
  if (!std::isfinite(seconds)) return Duration{0};
  const double ns = std::round(seconds * 1e9);
  // Saturate instead of invoking undefined behaviour on out-of-range conversion.
  constexpr double kMax = static_cast<double>(std::numeric_limits<std::int64_t>::max());
  if (ns >= kMax) return Duration{std::numeric_limits<std::int64_t>::max()};
  if (ns <= -kMax) return Duration{std::numeric_limits<std::int64_t>::min()};
  return Duration{static_cast<std::int64_t>(ns)};
}

double toSeconds(Duration duration) {
  return static_cast<double>(duration.count()) * 1e-9;
}

}  // namespace amr::tf
