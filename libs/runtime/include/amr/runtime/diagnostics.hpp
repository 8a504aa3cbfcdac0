// /diagnostics for a node, in the spirit of ROS's diagnostic_updater: a DiagnosticsUpdater owned
// by the node runs named tasks, each filling one status through a DiagnosticStatusBuilder, and
// publishes them as one diagnostic_msgs/DiagnosticArray every period and on forceUpdate().
#pragma once

#include <concepts>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "amr/dds/publisher.hpp"
#include "amr/msg/types.hpp"
#include "amr/params/registry.hpp"

namespace amr {

class Node;

// Numerically equal to diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR and STALE.
enum class DiagnosticLevel : std::uint8_t { Ok = 0, Warn = 1, Error = 2, Stale = 3 };

std::string_view toString(DiagnosticLevel level);  // "OK", "WARN", "ERROR", "STALE"

// Decimals of a floating-point value unless a task asks for others.
inline constexpr int kDiagnosticDecimals = 3;

// The one number format of every node's key-values: fixed `decimals` (clamped to [0, 17]),
// "-0.000" printed as "0.000", and "nan", "inf", "-inf" for non-finite values.
std::string formatDiagnosticValue(double value, int decimals = kDiagnosticDecimals);

// One status as a task fills it (diagnostic_updater's DiagnosticStatusWrapper).
class DiagnosticStatusBuilder {
 public:
  // Sets the level and the message.
  void summary(DiagnosticLevel level, std::string message);
  // diagnostic_updater's mergeSummary: the worst level wins; two problems (both above OK) keep
  // both messages joined by "; ", a worse level replaces the message of a better one.
  void mergeSummary(DiagnosticLevel level, std::string_view message);

  DiagnosticStatusBuilder& add(std::string key, std::string value);
  DiagnosticStatusBuilder& add(std::string key, std::string_view value);
  DiagnosticStatusBuilder& add(std::string key, const char* value);
  DiagnosticStatusBuilder& add(std::string key, bool value);  // "true" / "false"
  template <std::integral T>
  requires(!std::same_as<T, bool>) DiagnosticStatusBuilder& add(std::string key, T value) {
    return add(std::move(key), std::to_string(value));
  }
  DiagnosticStatusBuilder& add(std::string key, double value, int decimals = kDiagnosticDecimals);

  // Overrides the updater's hardware id for this status.
  void hardwareId(std::string id) { hardware_id_ = std::move(id); }

  DiagnosticLevel level() const { return level_; }
  const std::string& message() const { return message_; }
  const std::string& hardwareId() const { return hardware_id_; }
  const std::vector<std::pair<std::string, std::string>>& values() const { return values_; }
  // The value of `key` (the first one added), or null.
  const std::string* find(std::string_view key) const;

  // Back to OK, no message, no values, hardware id `hardware_id`.
  void reset(std::string hardware_id);

 private:
  DiagnosticLevel level_ = DiagnosticLevel::Ok;
  std::string message_;
  std::string hardware_id_;
  std::vector<std::pair<std::string, std::string>> values_;
};

// One kind of bad input a node refuses and reports (rejected, counted, named): how often, when
// last (node clock) and what.
struct InputProblem {
  std::uint64_t count = 0;
  std::int64_t last_ns = 0;
  std::string detail;
  void note(std::int64_t now_ns, std::string what) {
    ++count;
    last_ns = now_ns;
    detail = std::move(what);
  }
  // Seen within window_s of now_ns, either side (a clock that went back keeps it recent).
  bool recent(std::int64_t now_ns, double window_s) const {
    const std::int64_t age_ns = now_ns >= last_ns ? now_ns - last_ns : last_ns - now_ns;
    return count > 0 && static_cast<double>(age_ns) * 1e-9 <= window_s;
  }
};

// Declares `diagnostics_period_s` the same way in every node (ROS's default period: 1 s).
inline constexpr double kDefaultDiagnosticsPeriodS = 1.0;
void declareDiagnosticsPeriod(params::Registry& registry, double& period_s);

// Publishes /diagnostics (topics::kDiagnostics) for `node`: every task, in the order added, as
// status "<node name>: <task name>" (diagnostic_updater's naming). Expected failures are levels
// and messages; a task that throws becomes an ERROR status and never reaches the executor.
class DiagnosticsUpdater {
 public:
  using Task = std::function<void(DiagnosticStatusBuilder&)>;

  // A period on the node's clock (steady, or /clock with use_sim_time), from
  // declareDiagnosticsPeriod(). `hardware_id` is every status's unless a task sets its own.
  explicit DiagnosticsUpdater(Node& node, double period_s = kDefaultDiagnosticsPeriodS,
                              std::string hardware_id = {});
  ~DiagnosticsUpdater();
  DiagnosticsUpdater(const DiagnosticsUpdater&) = delete;
  DiagnosticsUpdater& operator=(const DiagnosticsUpdater&) = delete;

  void setHardwareId(std::string hardware_id) { hardware_id_ = std::move(hardware_id); }
  void add(const std::string& task_name, Task task);
  // Header stamps from this clock (ns) instead of node.now(): the simulator stamps sim time.
  void setStampClock(std::function<std::int64_t()> now_ns) { stamp_ns_ = std::move(now_ns); }

  // Runs every task and publishes at once (a state change must not wait for the period).
  void forceUpdate();

  // The statuses of the last publication, for tests and logs.
  const std::vector<DiagnosticStatusBuilder>& lastStatuses() const { return builders_; }

 private:
  struct Entry {
    std::string status_name;  // "<node name>: <task name>"
    Task task;
  };

  Node& node_;
  std::string hardware_id_;
  std::function<std::int64_t()> stamp_ns_;
  std::vector<Entry> tasks_;
  std::uint64_t timer_id_ = 0;
  std::shared_ptr<dds::Publisher<msg::DiagnosticArray>> pub_;
  // Reused between publications; the message borrows from them.
  std::vector<DiagnosticStatusBuilder> builders_;
  std::vector<std::vector<msg::KeyValue>> key_values_;
  std::vector<msg::DiagnosticStatus> statuses_;
};

}  // namespace amr
