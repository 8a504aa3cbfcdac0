// CPU time of processes from procfs (/proc/<pid>/stat: utime + stime), for the demo's CPU figure
// of the navigation nodes. Reads files; no clock (the caller gives the wall time).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace amr::report {

struct ProcStat {
  pid_t pid = 0;
  std::string comm;  // executable name, at most 15 characters (the kernel cuts it)
  pid_t ppid = 0;
  std::uint64_t utime_ticks = 0;  // user time, clock ticks (sysconf(_SC_CLK_TCK))
  std::uint64_t stime_ticks = 0;  // system time
  std::uint64_t cpuTicks() const { return utime_ticks + stime_ticks; }
};

// One /proc/<pid>/stat line; nullopt when it is not one. The comm field may hold spaces and
// parentheses, so fields are counted after the last ')'.
std::optional<ProcStat> parseProcStat(std::string_view line);

// /proc/<pid>/stat under proc_root; nullopt when the process is gone (or the file is not one).
std::optional<ProcStat> readProcStat(pid_t pid, const std::filesystem::path& proc_root = "/proc");

// Every process whose parent is ppid, by pid.
std::vector<ProcStat> childProcesses(pid_t ppid, const std::filesystem::path& proc_root = "/proc");

// CPU use of a set of processes between two samples, in % of one core: the tick difference of
// each pid present in both (a process that ended or started in between is left out) over the
// wall time.
double cpuPercent(const std::vector<ProcStat>& before, const std::vector<ProcStat>& after,
                  double wall_s, double ticks_per_s);

}  // namespace amr::report
