// The closed-loop comparison of docs/control.md (Closed-loop acceptance): every (scenario,
// algorithm) over the same seeds through harness::NavigationStack with the shipped parameters,
// only the algorithm (and eta_v) changed. Prints success, collisions, min clearance (min and
// median over the seeds), time to goal (median of the successes) and path length per row.
//   amr_bench_navigation [--seeds N] [--scenarios a,b,...] [--algorithms a,b,...] [--runs]
// scenarios: corridor_static narrow_passage headon_0.3 headon_0.5 crossing (default all);
// algorithms: dapf dapf_eta0 apf dwa (default all); --runs also prints every run's row.
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "amr/harness/navigation_stack.hpp"

namespace {

using amr::harness::NavigationStackConfig;
using amr::harness::RunResult;

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::filesystem::path scenarioFile(const std::string& name, const std::filesystem::path& tmp) {
  if (name == "headon_0.3") return amr::harness::writeHeadonScenario(0.3, tmp);
  if (name == "headon_0.5") return amr::harness::writeHeadonScenario(0.5, tmp);
  return amr::harness::shippedScenario(name);
}

NavigationStackConfig configFor(const std::string& algorithm) {
  NavigationStackConfig c = amr::harness::shippedNavigationConfig();
  if (algorithm == "dapf_eta0") c.controller.dapf.eta_v = 0.0;
  if (algorithm == "apf") c.controller.algorithm = amr::control::Algorithm::kApf;
  if (algorithm == "dwa") c.controller.algorithm = amr::control::Algorithm::kDwa;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 20;
  std::vector<std::string> scenarios = {"corridor_static", "narrow_passage", "headon_0.3",
                                        "headon_0.5", "crossing"};
  std::vector<std::string> algorithms = {"dapf", "dapf_eta0", "apf", "dwa"};
  bool print_runs = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--scenarios" && i + 1 < argc) {
      scenarios = split(argv[++i]);
    } else if (a == "--algorithms" && i + 1 < argc) {
      algorithms = split(argv[++i]);
    } else if (a == "--runs") {
      print_runs = true;
    } else {
      std::fprintf(stderr,
                   "usage: %s [--seeds N] [--scenarios a,b] [--algorithms dapf,dapf_eta0,apf,dwa] "
                   "[--runs]\n",
                   argv[0]);
      return 2;
    }
  }
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("amr_bench_navigation_" + std::to_string(static_cast<long>(::getpid())));
  std::vector<std::uint64_t> seed_list(static_cast<std::size_t>(std::max(seeds, 0)));
  std::iota(seed_list.begin(), seed_list.end(), 1);

  std::printf("%-16s %-10s %8s %10s %9s %9s %8s %8s %9s %7s\n", "scenario", "algorithm", "success",
              "collisions", "clear_min", "clear_med", "time_med", "path_med", "clean>=.15",
              "cpu_s");
  for (const auto& scenario : scenarios) {
    const auto file = scenarioFile(scenario, tmp);
    for (const auto& algorithm : algorithms) {
      const NavigationStackConfig config = configFor(algorithm);
      const auto t0 = std::clock();
      std::vector<RunResult> runs;
      runs.reserve(seed_list.size());
      for (const auto seed : seed_list)
        runs.push_back(amr::harness::runScenario(file, seed, config));
      const double cpu_s = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
      int ok = 0;
      int collisions = 0;
      int clean = 0;
      std::vector<double> clear;
      std::vector<double> times;
      std::vector<double> paths;
      for (const auto& r : runs) {
        ok += r.success ? 1 : 0;
        collisions += r.collisions;
        clean += (r.success && r.collisions == 0 && r.min_clearance_m >= 0.15) ? 1 : 0;
        clear.push_back(r.min_clearance_m);
        if (r.success) times.push_back(r.time_to_goal_s);
        paths.push_back(r.path_length_m);
      }
      std::printf("%-16s %-10s %5d/%-2zu %10d %9.3f %9.3f %8.1f %8.2f %6d/%-2zu %7.1f\n",
                  scenario.c_str(), algorithm.c_str(), ok, runs.size(), collisions,
                  clear.empty() ? 0.0 : *std::min_element(clear.begin(), clear.end()),
                  median(clear), median(times), median(paths), clean, runs.size(), cpu_s);
      if (print_runs)
        std::printf("%s\n",
                    amr::harness::formatRuns(scenario + " " + algorithm, seed_list, runs).c_str());
      std::fflush(stdout);
    }
  }
  std::filesystem::remove_all(tmp);
  return 0;
}
