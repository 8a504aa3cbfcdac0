// The common main() of every node:
//
//   class MyNode {
//    public:
//     struct Params { double rate_hz = 10.0; std::vector<std::string> validate() const; };
//     static void declareParams(amr::params::Registry& r, Params& p);
//     MyNode(amr::Node& node, const Params& p);   // creates publishers, subscriptions, timers
//   };
//   int main(int argc, char** argv) { return amr::runNode<MyNode>(argc, argv, "my_node", "..."); }
//
// Exit codes: 0 after a clean shutdown on SIGINT, SIGTERM, SIGHUP or SIGQUIT, or --help; 2 for
// bad options, parameters or configuration (one clear message naming the file, key and
// expected type); 1 for other start-up failures (docs/architecture.md lists them all).
#pragma once

#include <csignal>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "amr/params/registry.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/node_options.hpp"

namespace amr {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// A configuration problem found while a node starts (missing map or URDF file, bad device
// name...): reported in one line and exit code 2, like a bad parameter.
class ConfigError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct NodeDescription {
  std::string default_name;
  std::string description;
};

// Everything before the node's own constructor: options, parameters, help. Returns an exit
// code when the process should stop (help, usage or parameter error), or -1 to go on.
int prepareNode(int argc, const char* const* argv, const NodeDescription& desc,
                params::Registry& registry, RuntimeParams& runtime, NodeOptions& options);

// The signals that shut a node down cleanly (zero command, entities deleted, exit 0).
inline constexpr int kShutdownSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
const char* signalName(int sig);

// Blocks kShutdownSignals in every thread (before DDS starts its threads) and runs `body` with a
// node; a signal requests the node's shutdown. Returns the exit code.
int runWithSignals(NodeOptions options, RuntimeParams runtime,
                   const std::function<void(Node&)>& build);

template <class NodeT>
int runNode(int argc, char** argv, const std::string& default_name,
            const std::string& description) {
  typename NodeT::Params params;
  params::Registry registry;
  RuntimeParams runtime;
  NodeOptions options;
  try {
    NodeT::declareParams(registry, params);
  } catch (const std::exception& e) {
    // A bad declaration is a programming error; say so plainly.
    std::fprintf(stderr, "%s: invalid parameter declaration: %s\n", default_name.c_str(), e.what());
    return kExitFailure;
  }
  registry.validateWith([&params] { return params.validate(); });
  const int early =
      prepareNode(argc, argv, {default_name, description}, registry, runtime, options);
  if (early >= 0) return early;
  return runWithSignals(std::move(options), runtime, [&](Node& node) {
    auto app = std::make_shared<NodeT>(node, params);
    node.spin();
  });
}

// Nodes without parameters use this as Params.
struct NoParams {
  std::vector<std::string> validate() const { return {}; }
};

}  // namespace amr
