// Copies of /diagnostics statuses for node tests: one copy function and one filter by the
// "<node name>: <task>" naming (diagnostic_updater's), instead of a loop per test.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/topics.hpp"

namespace amr::test {

struct DiagnosticCopy {
  std::uint8_t level = 255;  // 255: nothing copied yet (OK is 0)
  std::string name;
  std::string message;
  std::string hardware_id;
  std::map<std::string, std::string> values;

  // The value of `key`, "" when absent.
  std::string value(const std::string& key) const {
    const auto it = values.find(key);
    return it == values.end() ? std::string() : it->second;
  }
  // A number, NaN when absent.
  double number(const std::string& key) const {
    const auto it = values.find(key);
    return it == values.end() ? std::nan("") : std::stod(it->second);
  }
  // An integer value (a counter), -1 when absent.
  long long counter(const std::string& key) const {
    const auto it = values.find(key);
    return it == values.end() ? -1 : std::stoll(it->second);
  }
};

inline DiagnosticCopy copyOf(const msg::DiagnosticStatus& status) {
  DiagnosticCopy c;
  c.level = status.level;
  c.name = std::string(dds::view(status.name));
  c.message = std::string(dds::view(status.message));
  c.hardware_id = std::string(dds::view(status.hardware_id));
  for (const auto& kv : dds::view(status.values))
    c.values[std::string(dds::view(kv.key))] = std::string(dds::view(kv.value));
  return c;
}

// Calls f(task, copy) for each status of `array` named "<prefix><task>" (every status, with its
// whole name as the task, when `prefix` is empty).
template <typename F>
void forEachStatus(const msg::DiagnosticArray& array, std::string_view prefix, F&& f) {
  for (const auto& status : dds::view(array.status)) {
    const std::string_view name = dds::view(status.name);
    if (name.substr(0, prefix.size()) != prefix) continue;
    f(std::string(name.substr(prefix.size())), copyOf(status));
  }
}

}  // namespace amr::test
