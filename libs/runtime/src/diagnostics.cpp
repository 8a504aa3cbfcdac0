#include "amr/runtime/diagnostics.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"

namespace amr {

static_assert(static_cast<std::uint8_t>(DiagnosticLevel::Warn) ==
              msg::DiagnosticStatusConstants::WARN);
static_assert(static_cast<std::uint8_t>(DiagnosticLevel::Stale) ==
              msg::DiagnosticStatusConstants::STALE);

std::string_view toString(DiagnosticLevel level) {
  switch (level) {
    case DiagnosticLevel::Ok:
      return "OK";
    case DiagnosticLevel::Warn:
      return "WARN";
    case DiagnosticLevel::Error:
      return "ERROR";
    case DiagnosticLevel::Stale:
      return "STALE";
  }
  return "UNKNOWN";
}

std::string formatDiagnosticValue(double value, int decimals) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0.0 ? "inf" : "-inf";
  decimals = std::clamp(decimals, 0, 17);
  std::array<char, 512> buf{};  // enough for any double in %f with 17 decimals
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, value);
  std::string text(buf.data());
  // A value that rounds to zero prints without a sign, whichever side it came from.
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

void DiagnosticStatusBuilder::summary(DiagnosticLevel level, std::string message) {
  level_ = level;
  message_ = std::move(message);
}

void DiagnosticStatusBuilder::mergeSummary(DiagnosticLevel level, std::string_view message) {
  const bool both_problems = level != DiagnosticLevel::Ok && level_ != DiagnosticLevel::Ok;
  if (both_problems) {
    if (!message_.empty()) message_ += "; ";
    message_ += message;
  } else if (level > level_) {
    message_ = std::string(message);
  }
  level_ = std::max(level_, level);
}

DiagnosticStatusBuilder& DiagnosticStatusBuilder::add(std::string key, std::string value) {
  values_.emplace_back(std::move(key), std::move(value));
  return *this;
}

DiagnosticStatusBuilder& DiagnosticStatusBuilder::add(std::string key, std::string_view value) {
  return add(std::move(key), std::string(value));
}

DiagnosticStatusBuilder& DiagnosticStatusBuilder::add(std::string key, const char* value) {
  return add(std::move(key), std::string(value ? value : ""));
}

DiagnosticStatusBuilder& DiagnosticStatusBuilder::add(std::string key, bool value) {
  return add(std::move(key), std::string(value ? "true" : "false"));
}

DiagnosticStatusBuilder& DiagnosticStatusBuilder::add(std::string key, double value, int decimals) {
  return add(std::move(key), formatDiagnosticValue(value, decimals));
}

const std::string* DiagnosticStatusBuilder::find(std::string_view key) const {
  for (const auto& [k, v] : values_) {
    if (k == key) return &v;
  }
  return nullptr;
}

void DiagnosticStatusBuilder::reset(std::string hardware_id) {
  level_ = DiagnosticLevel::Ok;
  message_.clear();
  hardware_id_ = std::move(hardware_id);
  values_.clear();
}

void declareDiagnosticsPeriod(params::Registry& registry, double& period_s) {
  registry.declare("diagnostics_period_s", period_s,
                   {.description = "/diagnostics period (ROS diagnostic_updater default: 1 s)",
                    .unit = "s",
                    .min = 0.1,
                    .max = 60.0});
}

DiagnosticsUpdater::DiagnosticsUpdater(Node& node, double period_s, std::string hardware_id)
    : node_(node), hardware_id_(std::move(hardware_id)) {
  pub_ = node.createPublisher(topics::kDiagnostics);
  const auto period =
      std::chrono::duration_cast<Duration>(std::chrono::duration<double>(std::max(period_s, 1e-3)));
  timer_id_ = node.createTimer(period, [this] { forceUpdate(); });
}

DiagnosticsUpdater::~DiagnosticsUpdater() {
  node_.cancelTimer(timer_id_);
}

void DiagnosticsUpdater::add(const std::string& task_name, Task task) {
  tasks_.push_back({node_.name() + ": " + task_name, std::move(task)});
}

void DiagnosticsUpdater::forceUpdate() {
  if (tasks_.empty()) return;
  builders_.resize(tasks_.size());
  key_values_.resize(tasks_.size());
  statuses_.assign(tasks_.size(), msg::DiagnosticStatus{});
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    DiagnosticStatusBuilder& b = builders_[i];
    b.reset(hardware_id_);
    try {
      tasks_[i].task(b);
    } catch (const std::exception& e) {
      b.summary(DiagnosticLevel::Error, std::string("diagnostic task failed: ") + e.what());
    } catch (...) {
      b.summary(DiagnosticLevel::Error, "diagnostic task failed");
    }
    auto& kv = key_values_[i];
    kv.assign(b.values().size(), msg::KeyValue{});
    for (std::size_t j = 0; j < kv.size(); ++j) {
      dds::borrow(kv[j].key, b.values()[j].first);
      dds::borrow(kv[j].value, b.values()[j].second);
    }
    msg::DiagnosticStatus& st = statuses_[i];
    st.level = static_cast<std::uint8_t>(b.level());
    dds::borrow(st.name, tasks_[i].status_name);
    dds::borrow(st.message, b.message());
    dds::borrow(st.hardware_id, b.hardwareId());
    dds::borrow(st.values, kv);
  }
  msg::DiagnosticArray array{};
  array.header.stamp = stamp_ns_ ? toTimeMsg(stamp_ns_()) : node_.now();
  dds::borrow(array.status, statuses_);
  pub_->publish(array);
}

}  // namespace amr
