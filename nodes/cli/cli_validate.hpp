// Range checks for the CLI's numeric and name options, as strict as the node parameters: a bad
// value is a clear message and exit code 2 before anything starts. CLI::Range alone lets NaN
// through (every comparison with NaN is false) and an unsigned option takes "-1" as 2^64 - 1.
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

#include "amr/runtime/names.hpp"

namespace amr::cli {

namespace detail {
inline std::string formatBound(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}
}  // namespace detail

// A finite number in [lo, hi]; `whole` also asks for an integer.
inline CLI::Validator numberIn(double lo, double hi, bool whole = false) {
  const std::string range = "[" + detail::formatBound(lo) + ", " + detail::formatBound(hi) + "]";
  const std::string what = whole ? "a whole number in " + range : "a number in " + range;
  return CLI::Validator(
      [lo, hi, whole, what](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = end != text.c_str() && *end == '\0';
        if (!parsed || !std::isfinite(v) || v < lo || v > hi || (whole && v != std::floor(v))) {
          return "'" + text + "' is not " + what;
        }
        return {};
      },
      whole ? "INT in " + range : "NUMBER in " + range);
}

inline CLI::Validator wholeNumberIn(double lo, double hi) {
  return numberIn(lo, hi, true);
}

// A ROS topic name with the rules the nodes apply (amr::isValidName); relative names are taken
// from the root, as `ros2 topic` does.
inline CLI::Validator topicName() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string absolute = !text.empty() && text.front() == '/' ? text : "/" + text;
        if (text.empty() || absolute == "/" || !isValidName(absolute)) {
          return "invalid topic name '" + text +
                 "' (tokens of letters, digits and '_' separated by single '/', no token "
                 "starting with a digit, no trailing '/')";
        }
        return {};
      },
      "TOPIC");
}

}  // namespace amr::cli
