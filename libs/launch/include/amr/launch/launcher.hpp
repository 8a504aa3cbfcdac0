#pragma once

#include <amr/launch/launch_description.hpp>

#include <atomic>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace amr::launch {

// run() exit codes besides 0 and a required node's own code (or 128 + signal).
inline constexpr int kExitStartFailure = 127;

struct OutputLine {
  enum class Source { kStdout, kStderr, kLaunch };
  std::string_view label;  // node name (full name when names clash), "launch" for own messages
  Source source = Source::kStdout;
  std::string_view text;  // without the newline
};

struct LauncherOptions {
  std::filesystem::path exec_dir;  // where plain executable names live; empty: search PATH
  std::ostream* out = nullptr;     // child stdout and launcher messages; nullptr: std::cout
  std::ostream* err = nullptr;     // child stderr; nullptr: std::cerr
  // When set, receives every line instead of out/err (called on the run() thread).
  std::function<void(const OutputLine&)> line_sink;
  std::optional<double> grace_period_s;  // overrides the launch file's; default 5 s
  // Handle SIGINT/SIGTERM through a signalfd: run() blocks them in the calling thread, so they
  // must also be blocked in every other thread of the process (block before creating threads).
  bool handle_signals = false;
  double respawn_max_delay_s = 30.0;
  double respawn_reset_after_s = 10.0;  // a run this long resets the back-off

  std::vector<std::string> validate() const;
};

// Supervises the nodes of a launch description: one poll() loop on the run() thread.
// Each node gets its own process group and PR_SET_PDEATHSIG(SIGTERM) bound to the thread that
// called run(), so keep that thread alive until run() returns. run() also forks a guard process
// ("launch-guard", not a child of the caller) that, should the launcher die in any way (SIGKILL
// included), sends SIGTERM to every node's group, then SIGKILL after the grace period. A process
// that leaves its node's group (setsid, setpgid) is beyond both. run() returns once the guard,
// too, has exited.
class Launcher {
 public:
  // Resolves executables and checks params files; throws LaunchError.
  Launcher(LaunchDescription description, LauncherOptions options);
  ~Launcher();
  Launcher(const Launcher&) = delete;
  Launcher& operator=(const Launcher&) = delete;

  // Blocks until every child is reaped. 0 after a requested stop (signal or requestStop) or when
  // all nodes ended on their own; a required node's exit code (128 + signal when killed) when it
  // ended the launch; kExitStartFailure when a node could not be started. Call once.
  int run();

  // Thread-safe and async-signal-safe. A second call while stopping skips the grace period.
  void requestStop() noexcept;

  const LaunchDescription& description() const noexcept { return description_; }

 private:
  struct Impl;
  LaunchDescription description_;
  LauncherOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amr::launch
