// The parameter checks the controllers' validate() share (private to amr_control).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace amr::control::detail {

// NaN and inf fail both.
inline void positive(std::vector<std::string>& errors, double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    errors.push_back(std::string(name) + " must be finite and > 0 (got " + std::to_string(value) +
                     ")");
  }
}

inline void nonNegative(std::vector<std::string>& errors, double value, const char* name) {
  if (!std::isfinite(value) || value < 0.0) {
    errors.push_back(std::string(name) + " must be finite and >= 0 (got " + std::to_string(value) +
                     ")");
  }
}

inline void append(std::vector<std::string>& errors, const std::vector<std::string>& more,
                   const char* prefix) {
  for (const std::string& e : more)
    errors.push_back(std::string(prefix) + e);
}

// For constructor initialisers: throws the first error of `checked_params.validate()`, else
// returns `value` unchanged.
template <typename T, typename P>
T checked(T value, const P& checked_params, const char* what) {
  const auto errors = checked_params.validate();
  if (!errors.empty()) throw std::invalid_argument(std::string(what) + ": " + errors.front());
  return value;
}

// The same for a value that validates itself.
template <typename T>
T checked(T value, const char* what) {
  const auto errors = value.validate();
  if (!errors.empty()) throw std::invalid_argument(std::string(what) + ": " + errors.front());
  return value;
}

}  // namespace amr::control::detail
