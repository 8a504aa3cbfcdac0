#include "goal.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "cli_commands.hpp"
#include "cli_validate.hpp"

namespace amr::cli {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using C = msg::NavigationStatusConstants;

std::atomic<int> g_signal{0};
std::atomic<int> g_signals{0};

// Ctrl-C (or SIGTERM) asks for a cancel of the goal first; a second one ends at once.
void installHandler() {
  struct sigaction sa {};
  sa.sa_handler = [](int sig) {
    g_signal.store(sig);
    if (g_signals.fetch_add(1) >= 1) ::_exit(128 + sig);
  };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stopped() {
  return g_signal.load() != 0;
}

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A random (version 4) UUID as text: goal ids must not repeat across clients and runs.
std::string makeUuid() {
  std::random_device rd;
  std::uint8_t b[16];
  for (auto& x : b)
    x = static_cast<std::uint8_t>(rd());
  b[6] = static_cast<std::uint8_t>((b[6] & 0x0F) | 0x40);
  b[8] = static_cast<std::uint8_t>((b[8] & 0x3F) | 0x80);
  char text[37];
  std::snprintf(text, sizeof text,
                "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x", b[0], b[1],
                b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14],
                b[15]);
  return text;
}

std::string clientId(const char* program) {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return std::string(program) + "@" + host + ":" + std::to_string(::getpid());
}

const char* stateName(std::uint8_t s) {
  switch (s) {
    case C::IDLE:
      return "IDLE";
    case C::ACCEPTED:
      return "ACCEPTED";
    case C::PLANNING:
      return "PLANNING";
    case C::FOLLOWING:
      return "FOLLOWING";
    case C::RECOVERING:
      return "RECOVERING";
    case C::SUCCEEDED:
      return "SUCCEEDED";
    case C::FAILED:
      return "FAILED";
    case C::CANCELED:
      return "CANCELED";
    case C::REJECTED:
      return "REJECTED";
    default:
      return "UNKNOWN";
  }
}

bool terminal(std::uint8_t s) {
  return s == C::SUCCEEDED || s == C::FAILED || s == C::CANCELED || s == C::REJECTED;
}

// The CLI's one conversion: what it keeps of a NavigationStatus.
struct StatusView {
  std::string goal_id;
  std::uint8_t state = C::IDLE;
  double distance_remaining_m = -1.0;
  double elapsed_s = 0.0;
  double speed_mps = 0.0;
  std::uint32_t recoveries = 0;
  std::string reason;
};

StatusView fromMsg(const msg::NavigationStatus& m) {
  return StatusView{std::string(dds::view(m.goal_id)),
                    m.state,
                    m.distance_remaining_m,
                    m.elapsed_s,
                    m.speed_mps,
                    m.recoveries,
                    std::string(dds::view(m.reason))};
}

// The status topic, with its last sample per goal id of interest.
class StatusWatch {
 public:
  explicit StatusWatch(Node& node) {
    // A deeper reader queue than the catalogue's 1: a preemption's CANCELED and the next
    // ACCEPTED come back to back, and the client must see its own.
    sub_ = node.createSubscription<msg::NavigationStatus>(
        topics::kNavigationStatus.name,
        dds::Qos(topics::kNavigationStatus.qos.reader).withDepth(10),
        [this](const msg::NavigationStatus& m, const dds::SampleInfo&) {
          latest_ = fromMsg(m);
          ++count_;
          if (!goal_id_.empty() && latest_->goal_id == goal_id_) {
            mine_ = latest_;
            ++mine_count_;
          } else if (!goal_id_.empty()) {
            ++others_;
          }
        });
  }
  void watch(const std::string& goal_id) { goal_id_ = goal_id; }
  const std::optional<StatusView>& latest() const { return latest_; }
  const std::optional<StatusView>& mine() const { return mine_; }
  std::uint64_t mineCount() const { return mine_count_; }
  std::uint64_t others() const { return others_; }

 private:
  std::shared_ptr<dds::Subscription<msg::NavigationStatus>> sub_;
  std::string goal_id_;
  std::optional<StatusView> latest_;
  std::optional<StatusView> mine_;
  std::uint64_t count_ = 0;
  std::uint64_t mine_count_ = 0;
  std::uint64_t others_ = 0;
};

class Canceller {
 public:
  Canceller(Node& node, std::string client_id)
      : pub_(node.createPublisher(topics::kNavigationCancel)), client_id_(std::move(client_id)) {}
  bool matched() const { return pub_->matchedCount() > 0; }
  void send(Node& node, const std::string& goal_id) {
    msg::NavigationCancel m{};
    m.header.stamp = toTimeMsg(node.nowNs());
    dds::borrow(m.header.frame_id, empty_);
    dds::borrow(m.goal_id, goal_id);
    dds::borrow(m.client_id, client_id_);
    pub_->publish(m);
  }

 private:
  std::shared_ptr<dds::Publisher<msg::NavigationCancel>> pub_;
  std::string client_id_;
  std::string empty_;
};

// Cancels `goal_id` and waits up to `wait_s` for its CANCELED (or another end). Returns the last
// status seen for it.
std::optional<StatusView> cancelAndWait(Node& node, Canceller& canceller, StatusWatch& watch,
                                        const std::string& goal_id, double wait_s) {
  const auto start = Clock::now();
  auto next = start;
  while (secondsSince(start) < wait_s) {
    if (watch.mine() && terminal(watch.mine()->state)) break;
    if (Clock::now() >= next) {
      canceller.send(node, goal_id);
      next += 200ms;
    }
    node.spinOnce(20ms);
  }
  return watch.mine();
}

std::string progressLine(const StatusView& s, double max_distance_m, bool bar) {
  char buf[256];
  std::string line = stateName(s.state);
  line.resize(std::max<std::size_t>(line.size(), 10), ' ');
  if (bar && max_distance_m > 0.0 && s.distance_remaining_m >= 0.0) {
    const double done = std::clamp(1.0 - s.distance_remaining_m / max_distance_m, 0.0, 1.0);
    const int filled = static_cast<int>(std::lround(done * 20.0));
    line += " [" + std::string(static_cast<std::size_t>(filled), '#') +
            std::string(static_cast<std::size_t>(20 - filled), '-') + "]";
  }
  if (s.distance_remaining_m >= 0.0) {
    std::snprintf(buf, sizeof buf, " %6.2f m to go", s.distance_remaining_m);
  } else {
    std::snprintf(buf, sizeof buf, "      ? m to go");
  }
  line += buf;
  std::snprintf(buf, sizeof buf, "  %4.2f m/s  %6.1f s", s.speed_mps, s.elapsed_s);
  line += buf;
  if (s.recoveries > 0) line += "  recoveries " + std::to_string(s.recoveries);
  return line;
}

}  // namespace

CLI::App* addGoal(CLI::App& app, GoalOptions& options) {
  CLI::App* goal =
      app.add_subcommand("goal", "send a navigation goal to amr_navigator (docs/navigation.md)");
  goal->add_option("pose", options.pose, "X Y [YAW]: m, m, rad in --frame; without YAW any heading")
      ->required()
      ->expected(2, 3)
      ->check(numberIn(-1e6, 1e6));
  goal->add_option("--frame", options.frame, "frame of the pose (the navigator's global frame)")
      ->check([](const std::string& text) -> std::string {
        return text.empty() ? "the frame must not be empty" : std::string();
      });
  goal->add_flag("--wait", options.wait,
                 "follow the goal to its end: exit 0 SUCCEEDED, 2 FAILED, 3 --timeout, 130 Ctrl-C");
  goal->add_option("--timeout", options.timeout_s,
                   "with --wait: cancel the goal and exit 3 after this many seconds (0: never)")
      ->check(numberIn(0.0, 1e6));
  goal->add_option("--ack-timeout", options.ack_timeout_s,
                   "no ACCEPTED or REJECTED within this many seconds: exit 1")
      ->check(numberIn(0.1, 3600.0));
  goal->add_option("--xy-tolerance", options.xy_tolerance_m, "m; 0: the navigator's default")
      ->check(numberIn(0.0, 100.0));
  goal->add_option("--yaw-tolerance", options.yaw_tolerance_rad,
                   "rad; 0: the navigator's default (any heading without YAW)")
      ->check(numberIn(0.0, 7.0));
  goal->add_option("--goal-timeout", options.goal_timeout_s,
                   "the navigator fails the goal after this many seconds (0: its default)")
      ->check(numberIn(0.0, 1e6));
  return goal;
}

int runGoal(const GoalOptions& options) {
  installHandler();
  auto node = makeCliNode();
  const std::string goal_id = makeUuid();
  const std::string client = clientId("amr goal");
  const double yaw = options.pose.size() > 2 ? options.pose[2] : 0.0;
  // Without YAW the heading does not matter (< 0 on the wire), unless a tolerance was given.
  double yaw_tol = options.yaw_tolerance_rad;
  if (options.pose.size() < 3 && yaw_tol == 0.0) yaw_tol = -1.0;

  StatusWatch watch(*node);
  watch.watch(goal_id);
  auto goal_pub = node->createPublisher(topics::kNavigationGoal);
  Canceller canceller(*node, client);
  msg::NavigationGoal g{};
  dds::borrow(g.header.frame_id, options.frame);
  dds::borrow(g.goal_id, goal_id);
  dds::borrow(g.client_id, client);
  dds::borrow(g.target.header.frame_id, options.frame);
  g.target.pose.position.x = options.pose[0];
  g.target.pose.position.y = options.pose[1];
  g.target.pose.orientation.z = std::sin(0.5 * yaw);
  g.target.pose.orientation.w = std::cos(0.5 * yaw);
  g.xy_tolerance_m = options.xy_tolerance_m;
  g.yaw_tolerance_rad = yaw_tol;
  g.timeout_s = options.goal_timeout_s;
  const auto send = [&] {
    g.header.stamp = toTimeMsg(node->nowNs());
    g.target.header.stamp = g.header.stamp;
    goal_pub->publish(g);
  };
  const auto on_signal = [&] {
    // The goal may have reached the navigator already: cancel it in any case.
    const auto last = cancelAndWait(*node, canceller, watch, goal_id, 1.0);
    std::fprintf(stderr, "amr goal: interrupted, goal %s %s\n", goal_id.c_str(),
                 last && last->state == C::CANCELED ? "canceled" : "cancel sent");
    return 128 + g_signal.load();
  };

  // 1. Wait for the navigator's goal reader; 2. repeat the goal until it is acknowledged.
  const auto start = Clock::now();
  std::fprintf(stderr, "amr goal: goal %s to (%.3f, %.3f) in %s\n", goal_id.c_str(),
               options.pose[0], options.pose[1], options.frame.c_str());
  while (goal_pub->matchedCount() == 0) {
    if (stopped()) return 128 + g_signal.load();
    if (secondsSince(start) >= options.ack_timeout_s) {
      std::fprintf(stderr, "amr goal: no navigator (nothing reads %s within %.1f s)\n",
                   ("/" + std::string(topics::kNavigationGoal.name)).c_str(),
                   options.ack_timeout_s);
      return 1;
    }
    node->spinOnce(20ms);
  }
  auto next_send = Clock::now();
  while (!watch.mine() || watch.mine()->state == C::IDLE) {
    if (stopped()) return on_signal();
    if (secondsSince(start) >= options.ack_timeout_s) {
      std::fprintf(stderr, "amr goal: no navigator answered goal %s within %.1f s\n",
                   goal_id.c_str(), options.ack_timeout_s);
      return 1;
    }
    if (Clock::now() >= next_send) {
      send();
      next_send += 200ms;
    }
    node->spinOnce(20ms);
  }
  if (watch.mine()->state == C::REJECTED) {
    std::fprintf(stderr, "amr goal: REJECTED: %s\n", watch.mine()->reason.c_str());
    return 4;
  }
  if (!options.wait) {
    std::printf("goal %s %s\n", goal_id.c_str(), stateName(watch.mine()->state));
    return 0;
  }

  // 3. Follow it. On a terminal a live line redrawn in place, otherwise a line per change and
  // one a second.
  const bool tty = ::isatty(STDOUT_FILENO) == 1;
  double max_distance_m = 0.0;
  std::uint64_t seen = 0;
  std::uint8_t last_state = 0xFF;
  auto next_line = Clock::now();
  auto next_repeat = Clock::now();
  std::uint64_t others_seen = watch.others();
  const auto wait_start = Clock::now();
  while (true) {
    node->spinOnce(50ms);
    if (stopped()) {
      if (tty) std::printf("\n");
      return on_signal();
    }
    const StatusView& s = *watch.mine();
    max_distance_m = std::max(max_distance_m, s.distance_remaining_m);
    const bool changed = s.state != last_state;
    if (watch.mineCount() != seen && (changed || Clock::now() >= next_line || tty)) {
      seen = watch.mineCount();
      if (tty) {
        std::printf("\r\033[K%s", progressLine(s, max_distance_m, true).c_str());
      } else {
        std::printf("%s\n", progressLine(s, max_distance_m, false).c_str());
      }
      std::fflush(stdout);
      last_state = s.state;
      next_line = Clock::now() + 1s;
    }
    if (terminal(s.state)) {
      if (tty) std::printf("\n");
      if (s.state == C::SUCCEEDED) {
        std::printf("goal %s SUCCEEDED in %.1f s\n", goal_id.c_str(), s.elapsed_s);
        return 0;
      }
      std::fprintf(stderr, "amr goal: %s: %s\n", stateName(s.state), s.reason.c_str());
      return 2;
    }
    // Another goal's status while ours still runs: ours may have been preempted and its last
    // status overwritten on the way; a repeat is answered with it (idempotent by goal_id).
    if (watch.others() != others_seen && Clock::now() >= next_repeat) {
      others_seen = watch.others();
      send();
      next_repeat = Clock::now() + 200ms;
    }
    if (options.timeout_s > 0.0 && secondsSince(wait_start) >= options.timeout_s) {
      if (tty) std::printf("\n");
      const auto last = cancelAndWait(*node, canceller, watch, goal_id, 1.0);
      std::fprintf(stderr, "amr goal: timed out after %g s, goal %s\n", options.timeout_s,
                   last && last->state == C::CANCELED ? "canceled" : "cancel sent");
      return 3;
    }
  }
}

CLI::App* addCancel(CLI::App& app, CancelOptions& options) {
  CLI::App* cancel = app.add_subcommand(
      "cancel", "cancel a navigation goal (no GOAL_ID: the goal of the latest status)");
  cancel->add_option("goal_id", options.goal_id, "the goal's id, as amr goal printed it");
  cancel
      ->add_option("--timeout", options.timeout_s,
                   "give up after this many seconds without an answer")
      ->check(numberIn(0.1, 3600.0));
  return cancel;
}

int runCancel(const CancelOptions& options) {
  installHandler();
  auto node = makeCliNode();
  StatusWatch watch(*node);
  Canceller canceller(*node, clientId("amr cancel"));
  const auto start = Clock::now();
  std::string goal_id = options.goal_id;
  if (goal_id.empty()) {
    // The latched status names the navigator's latest goal.
    while (!watch.latest()) {
      if (stopped()) return 128 + g_signal.load();
      if (secondsSince(start) >= options.timeout_s) {
        std::fprintf(stderr, "amr cancel: no navigation status within %.1f s\n", options.timeout_s);
        return 1;
      }
      node->spinOnce(20ms);
    }
    const StatusView latest = *watch.latest();
    if (terminal(latest.state) || latest.state == C::IDLE) {
      std::fprintf(stderr, "amr cancel: no active goal (the latest, %s, is %s)\n",
                   latest.goal_id.c_str(), stateName(latest.state));
      return 1;
    }
    goal_id = latest.goal_id;
  }
  watch.watch(goal_id);
  while (!canceller.matched()) {
    if (stopped()) return 128 + g_signal.load();
    if (secondsSince(start) >= options.timeout_s) {
      std::fprintf(stderr, "amr cancel: no navigator (nothing reads %s within %.1f s)\n",
                   ("/" + std::string(topics::kNavigationCancel.name)).c_str(), options.timeout_s);
      return 1;
    }
    node->spinOnce(20ms);
  }
  const double left_s = std::max(0.1, options.timeout_s - secondsSince(start));
  const auto last = cancelAndWait(*node, canceller, watch, goal_id, left_s);
  if (stopped()) return 128 + g_signal.load();
  if (last && last->state == C::CANCELED) {
    std::printf("goal %s CANCELED\n", goal_id.c_str());
    return 0;
  }
  if (last && terminal(last->state)) {
    std::fprintf(stderr, "amr cancel: goal %s had already ended: %s\n", goal_id.c_str(),
                 stateName(last->state));
    return 1;
  }
  std::fprintf(stderr, "amr cancel: no CANCELED for goal %s within %.1f s (not the active goal?)\n",
               goal_id.c_str(), options.timeout_s);
  return 1;
}

}  // namespace amr::cli
