// Spinning test nodes until a condition holds: the one loop the node and process tests share.
#pragma once

#include <chrono>
#include <functional>
#include <vector>

#include "amr/runtime/node.hpp"

namespace amr::test {

// Spins every node for `slice` in turn, calling `each` (e.g. to publish) before each round, until
// `done` holds or `timeout` (steady clock) passes; returns done().
inline bool spinUntil(const std::vector<Node*>& nodes, const std::function<bool()>& done,
                      std::chrono::milliseconds timeout = std::chrono::seconds(10),
                      const std::function<void()>& each = {},
                      std::chrono::milliseconds slice = std::chrono::milliseconds(10)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (each) each();
    for (Node* n : nodes)
      n->spinOnce(slice);
    if (done()) return true;
  }
  return done();
}

inline bool spinUntil(Node& node, const std::function<bool()>& done,
                      std::chrono::milliseconds timeout = std::chrono::seconds(10),
                      const std::function<void()>& each = {},
                      std::chrono::milliseconds slice = std::chrono::milliseconds(10)) {
  return spinUntil(std::vector<Node*>{&node}, done, timeout, each, slice);
}

inline void spinFor(Node& node, std::chrono::milliseconds duration,
                    const std::function<void()>& each = {}) {
  spinUntil(
      node, [] { return false; }, duration, each);
}

}  // namespace amr::test
