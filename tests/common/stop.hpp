// Stopping child processes as `amr launch` does: one signal to all at once, one deadline, and how
// each ended. SimGraph::stop and the clean-exit checks (clean_exit.hpp) use it.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "process.hpp"

namespace amr::test {

struct NamedProcess {
  std::string name;
  ChildProcess* process = nullptr;
};

struct ExitReport {
  std::string name;
  pid_t pid = -1;
  std::optional<int> code;  // nullopt: still running at the deadline
  bool killed_by_signal = false;
};

// Sends `sig` to every process still running, all at once, then waits until each has ended or
// `timeout` passed (one deadline for all).
inline std::vector<ExitReport> stopAll(const std::vector<NamedProcess>& processes, int sig,
                                       std::chrono::milliseconds timeout) {
  using namespace std::chrono;
  for (const auto& p : processes)
    if (!p.process->wait(milliseconds(0)).has_value()) p.process->signal(sig);
  const auto end = steady_clock::now() + timeout;
  std::vector<ExitReport> out;
  for (const auto& p : processes) {
    const auto left = duration_cast<milliseconds>(end - steady_clock::now());
    ExitReport r{p.name, p.process->pid(), p.process->wait(std::max(left, milliseconds(0))), false};
    r.killed_by_signal = p.process->killedBySignal();
    out.push_back(r);
  }
  return out;
}

// True when every report is exit code 0.
inline bool allExitedCleanly(const std::vector<ExitReport>& reports) {
  for (const auto& r : reports)
    if (r.code != 0) return false;
  return !reports.empty();
}

// One line per process: "controller (pid 123): 0", "... still running", "... 130 (signal)".
inline std::string describe(const std::vector<ExitReport>& reports) {
  std::string out;
  for (const auto& r : reports) {
    out += r.name + " (pid " + std::to_string(r.pid) + "): ";
    if (!r.code.has_value())
      out += "still running";
    else
      out += std::to_string(*r.code) + (r.killed_by_signal ? " (killed by a signal)" : "");
    out += "\n";
  }
  return out;
}

// Whether a process with this pid exists (running or a zombie not yet reaped).
inline bool processExists(pid_t pid) {
  return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
}

}  // namespace amr::test
