#include <cstdio>
#include <string>
#include <vector>

#include "amr/runtime/run_node.hpp"
#include "simulator_node.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  try {
    args = amr::simulator::rewriteRateFlag(args);
  } catch (const amr::UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return amr::kExitUsage;
  }
  std::vector<char*> rewritten;
  rewritten.reserve(args.size() + 1);
  for (auto& a : args)
    rewritten.push_back(a.data());
  rewritten.push_back(nullptr);
  return amr::runNode<amr::simulator::Simulator>(
      static_cast<int>(args.size()), rewritten.data(), "simulator",
      "Steps the simulated world (scenario, robot, sensors) paced to wall clock x rate and "
      "publishes its sensors, odometry, /clock and ground truth. --rate X sets the real-time "
      "factor");
}
