// The parameter checks the fusion filters' validate() share (private to amr_fusion).
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace amr::fusion::detail {

inline constexpr double kNsPerS = 1e9;

// NaN and inf fail both.
inline void positive(std::vector<std::string>& errors, double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) errors.push_back(std::string(name) + " must be > 0");
}

inline void nonNegative(std::vector<std::string>& errors, double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value))
    errors.push_back(std::string(name) + " must be >= 0");
}

}  // namespace amr::fusion::detail
