// Clean exit of a graph of node processes (issue 16): after stopAll (stop.hpp), no child process
// is left and DDS discovery sees no participant of theirs any more. A node that deletes its
// participant disposes it at once; one that ends without (a crash, SIGKILL) stays alive for
// remote peers until its lease runs out (2 s in config/dds/loopback.xml), so look within 1 s of
// the stop. /proc through libs/report (amr_report).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "amr/dds/discovery.hpp"
#include "amr/report/proc_cpu.hpp"
#include "amr/runtime/node.hpp"
#include "stop.hpp"

namespace amr::test {

// CPU time (user + system) a live process has used so far, in seconds; NaN once it is reaped.
inline double cpuSeconds(pid_t pid) {
  const auto stat = report::readProcStat(pid);
  if (!stat) return std::nan("");
  return static_cast<double>(stat->cpuTicks()) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// The pids whose parent is `parent` (by default this test process): what was started and not yet
// reaped, whatever started it.
inline std::vector<pid_t> childrenOf(pid_t parent = ::getpid()) {
  std::vector<pid_t> out;
  for (const auto& p : report::childProcesses(parent))
    out.push_back(p.pid);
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

// Stops `graph` (anything with stop(sig, timeout) -> ExitReports, e.g. SimGraph) with SIGINT and
// checks the clean exit: every node exits 0 within `timeout`, no process or child is left, and no
// participant of theirs stays in discovery (`participants`, made before the graph started).
// `context` goes into the failure messages (the graph's output). Returns the reports.
template <typename Graph>
std::vector<ExitReport> expectCleanStop(
    Graph& graph, const ParticipantWatch& participants, const std::string& context,
    std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  auto reports = graph.stop(SIGINT, timeout);
  EXPECT_TRUE(allExitedCleanly(reports)) << describe(reports) << context;
  for (const auto& r : reports)
    EXPECT_FALSE(processExists(r.pid)) << r.name;
  EXPECT_TRUE(childrenOf().empty()) << "a child process is left";
  const auto left = participants.waitUntilNoneRemote(std::chrono::seconds(1));
  std::string text;
  for (const auto& l : left)
    text += l + "\n";
  EXPECT_TRUE(left.empty()) << "participants left after the stop:\n" << text;
  return reports;
}

}  // namespace amr::test
