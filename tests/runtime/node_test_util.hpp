// Helpers for executor tests: nodes in the test's own domain, spinning until a condition, and
// a captured log.
#pragma once

#include <spdlog/sinks/base_sink.h>

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "amr/runtime/node.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace amr::test {

inline std::unique_ptr<Node> makeNode(const std::string& name, bool use_sim_time = false) {
  NodeOptions o;
  o.name = unique(name);
  o.domain_id = useOwnDomain();
  o.log_level = "info";
  return std::make_unique<Node>(o, RuntimeParams{.use_sim_time = use_sim_time});
}

// Every line a logger writes, as "<level> <text>" (e.g. "warning detected jump ...").
class CapturedLog : public spdlog::sinks::base_sink<std::mutex> {
 public:
  static std::shared_ptr<CapturedLog> attach(Node& node) {
    auto sink = std::make_shared<CapturedLog>();
    node.log().addSink(sink);
    return sink;
  }
  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }
  // Lines containing `text`.
  std::vector<std::string> matching(const std::string& text) {
    std::vector<std::string> out;
    for (const auto& l : lines())
      if (l.find(text) != std::string::npos) out.push_back(l);
    return out;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    const auto level = spdlog::level::to_string_view(msg.level);
    lines_.push_back(std::string(level.data(), level.size()) + " " +
                     std::string(msg.payload.data(), msg.payload.size()));
  }
  void flush_() override {}

 private:
  std::vector<std::string> lines_;  // guarded by the base sink's mutex_
};

}  // namespace amr::test
