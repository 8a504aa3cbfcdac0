#include "amr/runtime/node.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include "amr/runtime/time.hpp"

namespace amr {

namespace {
constexpr Duration kSimTimeWait = std::chrono::milliseconds(20);
// A callback throwing at sensor rate must not flood the log: at most this many failure reports
// per window, then one line with the number left out.
constexpr int64_t kFailureLogWindowNs = 1'000'000'000;
constexpr uint32_t kMaxFailureLogsPerWindow = 5;

// Longest span of the two system-clock reads that bracket a steady-clock read in
// checkSystemClockJump.
constexpr int64_t kClockReadSpanNs = 10'000'000;

double seconds(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int64_t systemNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

template <class Fn>
void Node::guarded(std::string_view context, std::string_view topic, Fn&& fn) noexcept {
  try {
    fn();
  } catch (const std::exception& e) {
    reportFailure(context, topic, e.what());
  } catch (...) {
    reportFailure(context, topic, "unknown exception");
  }
}

Node::Node(NodeOptions options, RuntimeParams runtime)
    : options_(std::move(options)),
      runtime_(runtime),
      logger_(options_.fullyQualifiedName(), options_.log_level) {
  dds::ParticipantOptions po;
  po.domain_id = options_.domain_id;
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0') po.config = std::string(defaultDdsConfig());
  po.node_name = options_.name;
  po.node_namespace = options_.node_namespace;
  participant_ = std::make_unique<dds::Participant>(po);
  waitset_ = std::make_unique<dds::WaitSet>(*participant_);
  wakeup_ = std::make_unique<dds::GuardCondition>(*participant_);
  waitset_->attach(*wakeup_);
  if (runtime_.use_sim_time) {
    clock_sub_ = createSubscription<msg::Clock>(
        topics::kClock, [this](const msg::Clock& c, const dds::SampleInfo&) {
          const int64_t t = toNanoseconds(c.clock);
          const int64_t previous = sim_time_ns_.load();
          if (t < previous) {
            // Simulation restarted or a bag looped: re-arm timers relative to the new time.
            for (auto& timer : timers_)
              timer.next_due_ns = t + timer.period.count();
          }
          sim_time_ns_.store(t);
          if (t < previous) timeJumped(previous, t);
        });
  }
}

Node::~Node() {
  // Delete readers and writers before the participant (the participant would delete them too,
  // but the shared_ptrs held by users must find closed handles, not reused ones).
  clock_sub_.reset();
  retired_.clear();
  subscriptions_.clear();
  publishers_.clear();
  waitset_.reset();
  wakeup_.reset();
  participant_.reset();
}

std::shared_ptr<dds::SubscriptionBase> Node::createRawSubscription(
    const dds_topic_descriptor* type, std::string_view topic, const dds::Qos& qos,
    dds::SubscriptionBase::RawCallback callback, dds::SubscriptionEvents events) {
  auto sub = std::make_shared<dds::SubscriptionBase>(*participant_, type,
                                                     toDdsTopicName(resolveTopic(topic)), qos,
                                                     std::move(callback), std::move(events));
  addWaitable(sub);
  return sub;
}

void Node::removeSubscription(const std::shared_ptr<dds::SubscriptionBase>& subscription) {
  const auto it = std::find(subscriptions_.begin(), subscriptions_.end(), subscription);
  if (it == subscriptions_.end()) return;
  waitset_->detach(**it);
  retired_.push_back(std::move(*it));
  subscriptions_.erase(it);
}

void Node::addWaitable(std::shared_ptr<dds::SubscriptionBase> sub) {
  sub->setErrorHandler(
      [this](const dds::SubscriptionBase& s, std::string_view callback, std::string_view what) {
        const std::optional<std::string> ros_name = fromDdsTopicName(s.topicName());
        reportFailure(callback, ros_name ? *ros_name : s.topicName(), what);
      });
  waitset_->attach(*sub);
  subscriptions_.push_back(std::move(sub));
}

int64_t Node::timerClockNs() const {
  return runtime_.use_sim_time ? sim_time_ns_.load() : steadyNs();
}

uint64_t Node::createTimer(Duration period, std::function<void()> callback) {
  if (period.count() <= 0) throw std::invalid_argument("timer period must be positive");
  const uint64_t id = next_timer_id_++;
  timers_.push_back(Timer{id, period, timerClockNs() + period.count(),
                          std::make_shared<std::function<void()>>(std::move(callback))});
  return id;
}

void Node::cancelTimer(uint64_t id) {
  timers_.erase(
      std::remove_if(timers_.begin(), timers_.end(), [id](const Timer& t) { return t.id == id; }),
      timers_.end());
}

int64_t Node::nowNs() const {
  return runtime_.use_sim_time ? sim_time_ns_.load() : systemNs();
}

msg::Time Node::now() const {
  return toTimeMsg(nowNs());
}

bool Node::post(std::function<void()> callable) {
  if (!ok()) return false;
  {
    std::lock_guard<std::mutex> lock(posted_mutex_);
    posted_.push_back(std::move(callable));
  }
  wakeup_->trigger();
  return true;
}

void Node::runPosted() {
  {
    std::lock_guard<std::mutex> lock(posted_mutex_);
    if (posted_.empty()) return;
    // Both vectors keep their capacity: no allocation per cycle once they have grown.
    posted_.swap(running_);
  }
  for (auto& callable : running_)
    guarded("posted callable", {}, callable);
  running_.clear();
}

uint64_t Node::onTimeJump(std::function<void(const TimeJump&)> callback) {
  if (time_jump_callbacks_.empty())
    system_minus_steady_ns_ = systemNs() - steadyNs();  // the baseline checkSystemClockJump uses
  const uint64_t id = next_time_jump_id_++;
  time_jump_callbacks_.push_back(TimeJumpCallback{id, std::move(callback)});
  return id;
}

void Node::removeTimeJumpCallback(uint64_t id) {
  std::erase_if(time_jump_callbacks_, [id](const TimeJumpCallback& c) { return c.id == id; });
}

void Node::checkSystemClockJump() {
  if (runtime_.use_sim_time || time_jump_callbacks_.empty()) return;
  const int64_t system_before = systemNs();
  const int64_t steady = steadyNs();
  const int64_t system_after = systemNs();
  // Pre-empted between the reads (the offset would be off by the delay) or stepped in between:
  // decide on the next cycle.
  if (system_after < system_before || system_after - system_before > kClockReadSpanNs) return;
  const int64_t offset = system_before - steady;
  const int64_t previous_offset = std::exchange(system_minus_steady_ns_, offset);
  // Slewing moves the offset by microseconds per second; only a step exceeds the threshold.
  if (previous_offset - offset > kSystemClockJumpThreshold.count())
    timeJumped(steady + previous_offset, system_before);
}

void Node::timeJumped(int64_t previous_ns, int64_t current_ns) {
  logger_.info("clock jumped back by {:.3f} s ({:.3f} s -> {:.3f} s)",
               seconds(previous_ns - current_ns), seconds(previous_ns), seconds(current_ns));
  const TimeJump jump{previous_ns, current_ns};
  // Copy (jumps are rare): a callback may register or remove callbacks.
  const std::vector<TimeJumpCallback> callbacks = time_jump_callbacks_;
  for (const auto& c : callbacks)
    guarded("time-jump callback", {}, [&] { c.callback(jump); });
}

void Node::reportFailure(std::string_view context, std::string_view topic,
                         std::string_view what) noexcept {
  callback_failures_.fetch_add(1, std::memory_order_relaxed);
  const int64_t now = steadyNs();
  if (now - failure_log_window_start_ns_ >= kFailureLogWindowNs) {
    failure_log_window_start_ns_ = now;
    failure_logs_in_window_ = 0;
  }
  if (failure_logs_in_window_ >= kMaxFailureLogsPerWindow) {
    ++failure_logs_suppressed_;
    return;
  }
  ++failure_logs_in_window_;
  try {
    if (const uint64_t left_out = std::exchange(failure_logs_suppressed_, 0); left_out > 0) {
      logger_.error("{} callback failures were not logged (at most {} reports per second)",
                    left_out, kMaxFailureLogsPerWindow);
    }
    if (topic.empty()) {
      logger_.error("{} threw: {}", context, what);
    } else {
      logger_.error("{} for '{}' threw: {}", context, topic, what);
    }
  } catch (...) {
  }
}

void Node::requestShutdown() noexcept {
  shutdown_.store(true);
  if (wakeup_) wakeup_->trigger();
}

void Node::runDueTimers() {
  const int64_t now = timerClockNs();
  // Index loop: a callback may create or cancel timers.
  for (std::size_t i = 0; i < timers_.size(); ++i) {
    if (timers_[i].next_due_ns > now) continue;
    const int64_t period = timers_[i].period.count();
    timers_[i].next_due_ns += period;
    if (timers_[i].next_due_ns <= now) timers_[i].next_due_ns = now + period;  // fell behind
    // Share, don't copy, the callback: the vector may change inside it (created or cancelled
    // timers), and a std::function copy could allocate.
    const std::shared_ptr<std::function<void()>> callback = timers_[i].callback;
    guarded("timer callback", {}, *callback);
  }
}

bool Node::spinOnce(Duration timeout) {
  if (!ok()) return false;
  retired_.clear();  // removed in an earlier cycle: no callback of theirs is running now
  Duration wait = timeout;
  if (!timers_.empty()) {
    const int64_t now = timerClockNs();
    int64_t next = timers_.front().next_due_ns;
    for (const auto& t : timers_)
      next = std::min(next, t.next_due_ns);
    wait = std::min(wait, Duration(std::max<int64_t>(0, next - now)));
  }
  if (runtime_.use_sim_time) wait = std::min(wait, kSimTimeWait);
  const auto& triggered = waitset_->wait(wait);
  // Shutdown requested while waiting (another thread, a signal): nothing more runs, as
  // post() promises for queued callables.
  if (!ok()) return false;
  // Copy: callbacks may create subscriptions, which changes the waitset's vectors.
  ready_.assign(triggered.begin(), triggered.end());
  // Reset the wake-up before draining the posted queue: a post() from now on triggers it again,
  // so the next wait returns at once instead of leaving the callable queued.
  (void)wakeup_->takeTriggered();
  for (dds::Waitable* w : ready_) {
    const bool removed =
        std::any_of(retired_.begin(), retired_.end(), [w](const auto& r) { return r.get() == w; });
    if (!removed) w->process();  // never throws: subscriptions contain their callbacks
  }
  if (!ok()) return false;  // a callback requested shutdown
  runPosted();
  checkSystemClockJump();
  runDueTimers();
  // Index loop: a hook may add hooks.
  for (std::size_t i = 0; i < spin_hooks_.size(); ++i) {
    const std::shared_ptr<std::function<void()>> hook = spin_hooks_[i];
    guarded("spin hook", {}, *hook);
  }
  return ok();
}

void Node::spin() {
  while (spinOnce(std::chrono::seconds(1))) {
  }
}

}  // namespace amr
