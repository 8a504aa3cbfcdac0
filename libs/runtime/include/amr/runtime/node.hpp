// amr::Node: a node's DDS participant, publishers, subscriptions and timers, run by a
// single-threaded executor on a DDS WaitSet. Callbacks all run on the thread that calls spin().
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amr/dds/participant.hpp"
#include "amr/dds/publisher.hpp"
#include "amr/dds/qos.hpp"
#include "amr/dds/subscription.hpp"
#include "amr/dds/waitset.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/logging.hpp"
#include "amr/runtime/names.hpp"
#include "amr/runtime/node_options.hpp"
#include "amr/runtime/topics.hpp"

namespace amr {

using Duration = std::chrono::nanoseconds;

// The DDS configuration used when CYCLONEDDS_URI is unset: config/dds/loopback.xml, embedded at
// build time so a node never depends on the working directory.
std::string_view defaultDdsConfig();

struct RuntimeParams {
  bool use_sim_time = false;  // time from /clock instead of the system clock
};

class Node {
 public:
  Node(NodeOptions options, RuntimeParams runtime = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return options_.name; }
  const std::string& nodeNamespace() const { return options_.node_namespace; }
  std::string fullyQualifiedName() const { return options_.fullyQualifiedName(); }
  Logger& log() { return logger_; }
  dds::Participant& participant() { return *participant_; }

  // ROS name of a topic as this node sees it (namespace and remaps applied).
  std::string resolveTopic(std::string_view name) const {
    return resolveTopicName(name, options_.node_namespace, options_.name, options_.remaps);
  }

  template <dds::DdsMessage T>
  std::shared_ptr<dds::Publisher<T>> createPublisher(std::string_view topic, const dds::Qos& qos) {
    auto pub = std::make_shared<dds::Publisher<T>>(*participant_,
                                                   toDdsTopicName(resolveTopic(topic)), qos);
    publishers_.push_back(pub);
    return pub;
  }
  template <dds::DdsMessage T>
  std::shared_ptr<dds::Publisher<T>> createPublisher(const topics::Topic<T>& topic) {
    return createPublisher<T>(topic.name, topic.qos.writer);
  }

  template <dds::DdsMessage T>
  std::shared_ptr<dds::Subscription<T>> createSubscription(
      std::string_view topic, const dds::Qos& qos, typename dds::Subscription<T>::Callback callback,
      dds::SubscriptionEvents events = {}) {
    auto sub =
        std::make_shared<dds::Subscription<T>>(*participant_, toDdsTopicName(resolveTopic(topic)),
                                               qos, std::move(callback), std::move(events));
    addWaitable(sub);
    return sub;
  }
  template <dds::DdsMessage T>
  std::shared_ptr<dds::Subscription<T>> createSubscription(
      const topics::Topic<T>& topic, typename dds::Subscription<T>::Callback callback,
      dds::SubscriptionEvents events = {}) {
    return createSubscription<T>(topic.name, topic.qos.reader, std::move(callback),
                                 std::move(events));
  }

  // Untyped subscription (the CLI echoes topics whose type is only known at run time).
  std::shared_ptr<dds::SubscriptionBase> createRawSubscription(
      const dds_topic_descriptor* type, std::string_view topic, const dds::Qos& qos,
      dds::SubscriptionBase::RawCallback callback, dds::SubscriptionEvents events = {});

  // Periodic callback on the node's clock (steady, or /clock with use_sim_time). Returns an id
  // for cancelTimer().
  uint64_t createTimer(Duration period, std::function<void()> callback);
  void cancelTimer(uint64_t id);

  // Current time for stamps: wall clock (ns since the epoch) or simulated time.
  int64_t nowNs() const;
  msg::Time now() const;
  bool usesSimTime() const { return runtime_.use_sim_time; }

  // Runs until requestShutdown() (or SIGINT/SIGTERM through runNode).
  void spin();
  // Waits at most `timeout` for work and does it. Returns false once shutdown was requested.
  bool spinOnce(Duration timeout);
  void requestShutdown() noexcept;  // thread-safe and async-signal-unsafe: call from threads
  bool ok() const { return !shutdown_.load(); }

  // Called on every executor iteration (e.g. the systemd watchdog ping).
  void addSpinHook(std::function<void()> hook) { spin_hooks_.push_back(std::move(hook)); }

 private:
  struct Timer {
    uint64_t id;
    Duration period;
    int64_t next_due_ns;  // on the node's clock
    std::function<void()> callback;
  };
  int64_t timerClockNs() const;
  void addWaitable(std::shared_ptr<dds::SubscriptionBase> sub);
  void runDueTimers();

  NodeOptions options_;
  RuntimeParams runtime_;
  Logger logger_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::WaitSet> waitset_;
  std::unique_ptr<dds::GuardCondition> wakeup_;
  std::vector<std::shared_ptr<dds::PublisherBase>> publishers_;
  std::vector<std::shared_ptr<dds::SubscriptionBase>> subscriptions_;
  std::vector<Timer> timers_;
  uint64_t next_timer_id_ = 1;
  std::vector<std::function<void()>> spin_hooks_;
  std::vector<dds::Waitable*> ready_;  // reused by spinOnce: no allocation per cycle
  std::atomic<bool> shutdown_{false};
  std::atomic<int64_t> sim_time_ns_{0};
  std::shared_ptr<dds::Subscription<msg::Clock>> clock_sub_;
};

}  // namespace amr
