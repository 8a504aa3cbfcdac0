// Leveled logging with the node name as prefix: "[INFO] [1700000000.123456] [/ns/node]: text".
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace amr {

class Logger {
 public:
  Logger(const std::string& node_fqn, const std::string& level);
  template <class... Args>
  void debug(spdlog::format_string_t<Args...> fmt, Args&&... args) {
    logger_->debug(fmt, std::forward<Args>(args)...);
  }
  template <class... Args>
  void info(spdlog::format_string_t<Args...> fmt, Args&&... args) {
    logger_->info(fmt, std::forward<Args>(args)...);
  }
  template <class... Args>
  void warn(spdlog::format_string_t<Args...> fmt, Args&&... args) {
    logger_->warn(fmt, std::forward<Args>(args)...);
  }
  template <class... Args>
  void error(spdlog::format_string_t<Args...> fmt, Args&&... args) {
    logger_->error(fmt, std::forward<Args>(args)...);
  }
  spdlog::logger& raw() { return *logger_; }
  // Sends every line to `sink` too (tests capture the output with an ostream sink). Not
  // thread-safe: add sinks before the node spins.
  void addSink(spdlog::sink_ptr sink) { logger_->sinks().push_back(std::move(sink)); }

 private:
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace amr
