#include "amr/runtime/run_node.hpp"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace amr {

const char* signalName(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    case SIGQUIT:
      return "SIGQUIT";
    default:
      return "a signal";
  }
}

int prepareNode(int argc, const char* const* argv, const NodeDescription& desc,
                params::Registry& registry, RuntimeParams& runtime, NodeOptions& options) {
  try {
    registry.declare("use_sim_time", runtime.use_sim_time,
                     {.description = "take time from /clock (simulator) instead of the system"});
  } catch (const params::ParamError&) {
    // The node declared use_sim_time itself; it is then bound to the node's field.
  }
  const std::string exe = argc > 0 ? argv[0] : desc.default_name;
  try {
    options = parseNodeOptions(argc, argv, desc.default_name, std::getenv("ROS_DOMAIN_ID"));
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", exe.c_str(), e.what());
    return kExitUsage;
  }
  if (options.help) {
    std::printf("%s\nparameters:\n%s", nodeOptionsHelp(exe, desc.description).c_str(),
                registry.helpText().c_str());
    return kExitOk;
  }
  const std::string fqn = options.fullyQualifiedName();
  try {
    for (const auto& file : options.params_files)
      registry.loadFile(file, fqn);
    registry.setOverrides(options.param_overrides, fqn);
    registry.checkValid(fqn);
  } catch (const params::ParamError& e) {
    std::fprintf(stderr, "%s: %s\n", fqn.c_str(), e.what());
    return kExitUsage;
  }
  return -1;
}

int runWithSignals(NodeOptions options, RuntimeParams runtime,
                   const std::function<void(Node&)>& build) {
  // Every signal that would end the process ends it through the same clean shutdown, so the
  // base sends its zero command whatever the signal: SIGHUP is what closing the SSH terminal
  // that started a node sends.
  sigset_t signals;
  sigemptyset(&signals);
  for (const int sig : kShutdownSignals)
    sigaddset(&signals, sig);
  // A peer that closed a socket or pipe is an error return on write, not a reason to die.
  std::signal(SIGPIPE, SIG_IGN);
  // Threads created from here on (Cyclone's included) inherit the mask, so only the waiter
  // below ever sees these signals and no handler runs inside DDS code.
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const std::string fqn = options.fullyQualifiedName();
  std::unique_ptr<Node> node;
  try {
    node = std::make_unique<Node>(std::move(options), runtime);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: cannot start: %s\n", fqn.c_str(), e.what());
    return kExitFailure;
  }

  std::atomic<bool> done{false};
  std::thread waiter([&] {
    const timespec poll_interval{0, 100'000'000};
    bool shutting_down = false;
    while (!done.load()) {
      siginfo_t info{};
      const int sig = sigtimedwait(&signals, &info, &poll_interval);
      if (sig <= 0) continue;
      if (!shutting_down) {
        node->log().info("received {}, shutting down", signalName(sig));
        node->requestShutdown();
        shutting_down = true;
        continue;
      }
      // A second signal while the clean shutdown hangs (a stuck callback or driver): the user
      // insists, so exit now, as a shell would report the signal.
      node->log().warn("received {} again during shutdown: exiting at once", signalName(sig));
      std::_Exit(128 + sig);
    }
  });

  int code = kExitOk;
  try {
    build(*node);
  } catch (const ConfigError& e) {
    node->log().error("{}", e.what());
    code = kExitUsage;
  } catch (const InvalidNameError& e) {  // a topic name from a parameter
    node->log().error("{}", e.what());
    code = kExitUsage;
  } catch (const std::exception& e) {
    node->log().error("{}", e.what());
    code = kExitFailure;
  }
  done.store(true);
  waiter.join();
  node.reset();  // every DDS entity deleted before exit
  return code;
}

}  // namespace amr
