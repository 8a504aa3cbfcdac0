// amr::Node: a node's DDS participant, publishers, subscriptions and timers, run by a
// single-threaded executor on a DDS WaitSet. Callbacks all run on the thread that calls spin();
// other threads hand work to it with post().
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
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

// The node's clock went backwards: /clock restarted (simulator restart, rosbag loop), or the
// system clock was stepped back by more than Node::kSystemClockJumpThreshold.
struct TimeJump {
  int64_t previous_ns = 0;  // time before the jump (nowNs() scale)
  int64_t current_ns = 0;   // time after it (< previous_ns)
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

  // Stops a subscription of this node: its callback never runs again, also not later in the
  // executor cycle that is running (safe from inside any callback, that subscription's own
  // included); the reader is deleted at the start of the next cycle. An owner with a shorter
  // life than the node (a tf listener) calls it from its destructor. Unknown ones are ignored.
  void removeSubscription(const std::shared_ptr<dds::SubscriptionBase>& subscription);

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
  void addSpinHook(std::function<void()> hook) {
    spin_hooks_.push_back(std::make_shared<std::function<void()>>(std::move(hook)));
  }

  // Thread-safe, from any thread (a SLAM or planner worker): queues `callable` and wakes the
  // executor, which runs it in its next spinOnce, in posting order. Returns false, and drops
  // the callable, once shutdown was requested; callables still queued at shutdown never run
  // (they are destroyed with the node). Workers must stop posting before the node is destroyed.
  bool post(std::function<void()> callable);

  // Called on the executor thread when the node's clock goes backwards, after timers were
  // re-armed at the new time. With use_sim_time: any step back of /clock. Without: a step back
  // of the system clock by more than kSystemClockJumpThreshold (NTP/chrony steps; checked once
  // per spinOnce, only while a callback is registered). Forward jumps are not reported. Returns
  // an id for removeTimeJumpCallback().
  static constexpr Duration kSystemClockJumpThreshold = std::chrono::seconds(1);
  uint64_t onTimeJump(std::function<void(const TimeJump&)> callback);
  void removeTimeJumpCallback(uint64_t id);

  // User callbacks that threw (subscription data and events, timers, spin hooks, posted
  // callables, time-jump callbacks): each is caught, logged with its context and counted here;
  // the executor keeps running. Thread-safe.
  uint64_t callbackFailures() const { return callback_failures_.load(std::memory_order_relaxed); }

 private:
  struct Timer {
    uint64_t id;
    Duration period;
    int64_t next_due_ns;  // on the node's clock
    // Shared so that a firing holds the callback without copying it (no allocation) while the
    // callback creates or cancels timers.
    std::shared_ptr<std::function<void()>> callback;
  };
  struct TimeJumpCallback {
    uint64_t id;
    std::function<void(const TimeJump&)> callback;
  };
  int64_t timerClockNs() const;
  void addWaitable(std::shared_ptr<dds::SubscriptionBase> sub);
  void runDueTimers();
  void runPosted();
  void checkSystemClockJump();
  void timeJumped(int64_t previous_ns, int64_t current_ns);
  // Runs fn, containing and reporting anything it throws (context e.g. "timer").
  template <class Fn>
  void guarded(std::string_view context, std::string_view topic, Fn&& fn) noexcept;
  void reportFailure(std::string_view context, std::string_view topic,
                     std::string_view what) noexcept;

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
  std::vector<std::shared_ptr<std::function<void()>>> spin_hooks_;  // shared: see Timer
  std::vector<dds::Waitable*> ready_;  // reused by spinOnce: no allocation per cycle
  // Removed during this cycle: skipped if still in ready_, destroyed at the next cycle's start.
  std::vector<std::shared_ptr<dds::SubscriptionBase>> retired_;
  std::mutex posted_mutex_;
  std::vector<std::function<void()>> posted_;   // guarded by posted_mutex_
  std::vector<std::function<void()>> running_;  // executor side, swapped with posted_
  std::vector<TimeJumpCallback> time_jump_callbacks_;
  uint64_t next_time_jump_id_ = 1;
  int64_t system_minus_steady_ns_ = 0;  // for checkSystemClockJump
  std::atomic<uint64_t> callback_failures_{0};
  int64_t failure_log_window_start_ns_ = 0;  // failure logs are rate limited per window
  uint32_t failure_logs_in_window_ = 0;
  uint64_t failure_logs_suppressed_ = 0;
  std::atomic<bool> shutdown_{false};
  std::atomic<int64_t> sim_time_ns_{0};
  std::shared_ptr<dds::Subscription<msg::Clock>> clock_sub_;
};

}  // namespace amr
