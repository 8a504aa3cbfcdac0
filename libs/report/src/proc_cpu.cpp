#include "amr/report/proc_cpu.hpp"

#include <charconv>
#include <map>
#include <system_error>

#include "amr/files/read_file.hpp"

namespace amr::report {

namespace {

// A stat line is under 1 KiB; procfs reports size 0, so the bounded reader is what limits it.
constexpr std::uint64_t kMaxStatBytes = 4096;

template <class T>
bool parseNumber(std::string_view text, T& out) {
  const auto res = std::from_chars(text.data(), text.data() + text.size(), out);
  return res.ec == std::errc() && res.ptr == text.data() + text.size();
}

}  // namespace

std::optional<ProcStat> parseProcStat(std::string_view line) {
  const auto open = line.find('(');
  const auto close = line.rfind(')');
  if (open == std::string_view::npos || close == std::string_view::npos || close < open)
    return std::nullopt;
  ProcStat s;
  std::string_view pid_text = line.substr(0, open);
  while (!pid_text.empty() && pid_text.back() == ' ')
    pid_text.remove_suffix(1);
  if (!parseNumber(pid_text, s.pid)) return std::nullopt;
  s.comm = std::string(line.substr(open + 1, close - open - 1));
  // Fields after the comm, 1-based as in proc(5) from field 3: state, ppid (4), ..., utime (14),
  // stime (15).
  std::vector<std::string_view> fields;
  std::size_t pos = close + 1;
  while (pos < line.size() && fields.size() < 13) {
    while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\n'))
      ++pos;
    const std::size_t end = line.find_first_of(" \n", pos);
    const std::size_t stop = end == std::string_view::npos ? line.size() : end;
    if (stop > pos) fields.push_back(line.substr(pos, stop - pos));
    pos = stop;
  }
  if (fields.size() < 13) return std::nullopt;
  if (!parseNumber(fields[1], s.ppid) || !parseNumber(fields[11], s.utime_ticks) ||
      !parseNumber(fields[12], s.stime_ticks))
    return std::nullopt;
  return s;
}

std::optional<ProcStat> readProcStat(pid_t pid, const std::filesystem::path& proc_root) {
  const auto text = files::readTextFile(proc_root / std::to_string(pid) / "stat", kMaxStatBytes);
  if (!text) return std::nullopt;
  return parseProcStat(text.value());
}

std::vector<ProcStat> childProcesses(pid_t ppid, const std::filesystem::path& proc_root) {
  std::map<pid_t, ProcStat> children;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(proc_root, ec)) {
    pid_t pid = 0;
    const std::string name = entry.path().filename().string();
    if (!parseNumber(std::string_view(name), pid)) continue;
    auto stat = readProcStat(pid, proc_root);  // gone in between: skipped
    if (stat && stat->ppid == ppid) children.emplace(pid, std::move(*stat));
  }
  std::vector<ProcStat> out;
  out.reserve(children.size());
  for (auto& [pid, stat] : children)
    out.push_back(std::move(stat));
  return out;
}

double cpuPercent(const std::vector<ProcStat>& before, const std::vector<ProcStat>& after,
                  double wall_s, double ticks_per_s) {
  if (!(wall_s > 0.0) || !(ticks_per_s > 0.0)) return 0.0;
  std::map<pid_t, std::uint64_t> start;
  for (const ProcStat& s : before)
    start[s.pid] = s.cpuTicks();
  std::uint64_t ticks = 0;
  for (const ProcStat& s : after) {
    const auto it = start.find(s.pid);
    if (it != start.end() && s.cpuTicks() >= it->second) ticks += s.cpuTicks() - it->second;
  }
  return 100.0 * static_cast<double>(ticks) / ticks_per_s / wall_s;
}

}  // namespace amr::report
