// Clean exit of a graph of node processes (issue 16): stop every node with a signal, as
// `amr launch` does, and check that each exits 0 in time, that no process is left, and that DDS
// discovery sees no participant of theirs any more. A node that deletes its participant disposes
// it at once; one that ends without (a crash, SIGKILL) stays alive for remote peers until its
// lease runs out (2 s in config/dds/loopback.xml), so look within 1 s of the stop.
#pragma once

#include <dirent.h>
#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "amr/dds/discovery.hpp"
#include "amr/runtime/node.hpp"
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

// /proc/<pid>/stat after the command name: state, ppid, ..., utime (14), stime (15) in clock
// ticks. Empty when the process does not exist.
inline std::vector<std::string> procStatFields(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(in, line);
  const auto close = line.rfind(')');
  if (close == std::string::npos) return {};
  std::istringstream rest(line.substr(close + 1));
  std::vector<std::string> fields;
  for (std::string f; rest >> f;)
    fields.push_back(f);
  return fields;  // fields[0] is field 3 (state)
}

// CPU time (user + system) a live process has used so far, in seconds; NaN once it is reaped.
inline double cpuSeconds(pid_t pid) {
  const auto f = procStatFields(pid);
  if (f.size() < 13) return std::nan("");
  const double ticks = std::strtod(f[11].c_str(), nullptr) + std::strtod(f[12].c_str(), nullptr);
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// Whether a process with this pid exists (running or a zombie not yet reaped).
inline bool processExists(pid_t pid) {
  return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
}

// The pids whose parent is `parent` (by default this test process): what was started and not yet
// reaped, whatever started it.
inline std::vector<pid_t> childrenOf(pid_t parent = ::getpid()) {
  std::vector<pid_t> out;
  DIR* dir = ::opendir("/proc");
  if (dir == nullptr) return out;
  while (const dirent* e = ::readdir(dir)) {
    char* end = nullptr;
    const long pid = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0') continue;
    const auto f = procStatFields(static_cast<pid_t>(pid));
    if (f.size() > 1 && std::strtol(f[1].c_str(), nullptr, 10) == parent)
      out.push_back(static_cast<pid_t>(pid));
  }
  ::closedir(dir);
  return out;
}

// The participants DDS discovery shows `observer` (a node of this test, created before the graph
// so it discovers every node), except its own and those named in `own_names` (other nodes of
// this process).
class ParticipantWatch {
 public:
  explicit ParticipantWatch(Node& observer, std::vector<std::string> own_names = {})
      : graph_(observer.participant()), own_(std::move(own_names)) {
    own_.push_back(observer.name());
  }

  // The user data ("name=...;namespace=...;") of every alive participant not of this process.
  std::vector<std::string> remote() const {
    std::vector<std::string> out;
    for (const auto& p : graph_.participants()) {
      bool own = false;
      for (const auto& name : own_)
        own = own || p.user_data.rfind("name=" + name + ";", 0) == 0;
      if (!own) out.push_back(p.user_data.empty() ? "(no user data)" : p.user_data);
    }
    return out;
  }

  // Polls until no remote participant is alive or `timeout` passed; returns what is left.
  std::vector<std::string> waitUntilNoneRemote(std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    auto left = remote();
    while (!left.empty() && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      left = remote();
    }
    return left;
  }

 private:
  dds::GraphObserver graph_;
  std::vector<std::string> own_;
};

}  // namespace amr::test
