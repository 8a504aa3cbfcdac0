// Drives a use_sim_time node's /clock from a publisher in the test.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>

#include "amr/runtime/time.hpp"
#include "node_test_util.hpp"

namespace amr::test {

class SimClock {
 public:
  // `clock_node` publishes; `sim_node` is the use_sim_time node that must see each step.
  SimClock(Node& clock_node, Node& sim_node)
      : clock_node_(clock_node),
        sim_node_(sim_node),
        pub_(clock_node.createPublisher(topics::kClock)) {}

  // Publishes `ns` and spins both nodes until the sim node's clock reads it (re-publishing
  // now and then: /clock may be best effort). False if it never arrived.
  bool set(int64_t ns) {
    msg::Clock c{};
    c.clock = toTimeMsg(ns);
    auto last = std::chrono::steady_clock::time_point{};
    return spinUntil(
        {&clock_node_, &sim_node_}, [&] { return sim_node_.nowNs() == ns; },
        std::chrono::seconds(10),
        [&] {
          const auto now = std::chrono::steady_clock::now();
          if (now - last > std::chrono::milliseconds(100)) {
            (void)pub_->publish(c);
            last = now;
          }
        });
  }
  bool waitForReader() { return pub_->waitForMatched(1, std::chrono::seconds(10)); }

 private:
  Node& clock_node_;
  Node& sim_node_;
  std::shared_ptr<dds::Publisher<msg::Clock>> pub_;
};

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kS = 1'000'000'000;

}  // namespace amr::test
