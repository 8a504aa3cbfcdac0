#include "cli_commands.hpp"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <thread>
#include <vector>

#include "amr/dds/discovery.hpp"
#include "amr/launch/launch_description.hpp"
#include "amr/launch/launcher.hpp"
#include "amr/msg/reflection.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"

namespace amr::cli {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};

// The CLI's own signal handling: Ctrl-C stops echo/hz/pub loops cleanly.
void installStopHandler() {
  struct sigaction sa {};
  sa.sa_handler = [](int sig) {
    g_stop_signal.store(sig);
    g_stop.store(true);
  };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void spinFor(Node& node, std::chrono::duration<double> d) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(d);
  while (!g_stop.load() && Clock::now() < end) {
    node.spinOnce(
        std::min<Duration>(50ms, std::chrono::duration_cast<Duration>(end - Clock::now())));
  }
}

// Exit code of a command stopped by a signal: 128 + N (130 for Ctrl-C), as a shell reports it.
int stoppedExitCode() {
  return 128 + g_stop_signal.load();
}

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The name was validated at parse time (cli_validate.hpp); relative names are from the root.
std::string resolveCliTopic(const std::string& topic) {
  return topic.front() == '/' ? topic : "/" + topic;
}

// Waits until a publication of `ros_topic` is discovered; returns its endpoints.
std::vector<dds::EndpointInfo> findPublications(Node& node, const std::string& ros_topic,
                                                double wait_s) {
  dds::GraphObserver graph(node.participant());
  const std::string dds_name = toDdsTopicName(ros_topic);
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(wait_s));
  while (!g_stop.load()) {
    std::vector<dds::EndpointInfo> found;
    for (auto& ep : graph.publications()) {
      if (ep.topic_name == dds_name) found.push_back(std::move(ep));
    }
    if (!found.empty() || Clock::now() >= end) return found;
    node.spinOnce(50ms);
  }
  return {};
}

// A reader QoS that matches every discovered writer: transient-local only when all writers
// offer it (to get latched data), reliable only when all are reliable.
dds::Qos readerQosFor(const std::vector<dds::EndpointInfo>& writers) {
  bool all_reliable = true;
  bool all_tl = true;
  for (const auto& w : writers) {
    all_reliable = all_reliable && w.qos.reliability == dds::Reliability::Reliable;
    all_tl = all_tl && w.qos.durability == dds::Durability::TransientLocal;
  }
  dds::Qos q = all_reliable ? dds::qos::state(10) : dds::qos::sensor(10);
  if (all_tl && all_reliable) q.durability = dds::Durability::TransientLocal;
  return q;
}

struct Subscribed {
  const msg::TypeInfo* type = nullptr;
  std::shared_ptr<dds::SubscriptionBase> sub;
};

Subscribed subscribeDiscovered(Node& node, const std::string& ros_topic, double wait_s,
                               dds::SubscriptionBase::RawCallback cb) {
  Subscribed out;
  const auto start = Clock::now();
  const auto writers = findPublications(node, ros_topic, wait_s);
  if (writers.empty()) {
    // Stopped by Ctrl-C: no claim about what was not found.
    if (!g_stop.load()) {
      std::fprintf(stderr, "amr: no publisher of %s found (waited %.1f s)\n", ros_topic.c_str(),
                   secondsSince(start));
    }
    return out;
  }
  out.type = msg::findType(writers.front().type_name);
  if (out.type == nullptr) {
    std::cerr << "amr: " << ros_topic << " has type " << writers.front().type_name
              << ", which amrnav does not know\n";
    return out;
  }
  out.sub = node.createRawSubscription(out.type->descriptor, ros_topic, readerQosFor(writers),
                                       std::move(cb));
  return out;
}

}  // namespace

std::unique_ptr<Node> makeCliNode() {
  NodeOptions o;
  o.name = "_amr_cli_" + std::to_string(::getpid());  // '_' prefix: hidden from node list
  o.log_level = "warn";
  if (const char* d = std::getenv("ROS_DOMAIN_ID"); d != nullptr && *d != '\0') {
    o.domain_id = static_cast<uint32_t>(std::strtoul(d, nullptr, 10));
  }
  return std::make_unique<Node>(o);
}

int runLaunch(const std::string& file, const std::filesystem::path& exe_dir, double grace_s,
              const std::vector<std::string>& params) {
  // The launcher's signalfd needs these blocked in every thread.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  try {
    launch::LaunchDescription desc = launch::parseLaunchFile(file);
    for (const std::string& spec : params)
      launch::applyParameterOverride(desc, spec);
    launch::LauncherOptions opts;
    opts.exec_dir = exe_dir;
    opts.handle_signals = true;
    if (grace_s >= 0.0) opts.grace_period_s = grace_s;
    launch::Launcher launcher(std::move(desc), opts);
    return launcher.run();
  } catch (const launch::LaunchError& e) {
    std::cerr << "amr launch: " << e.what() << "\n";
    return 2;
  }
}

int runTopicList(const CommonOptions& common, bool show_types) {
  installStopHandler();
  auto node = makeCliNode();
  dds::GraphObserver graph(node->participant());
  spinFor(*node, std::chrono::duration<double>(common.discovery_wait_s));
  std::map<std::string, std::set<std::string>> topics;
  auto add = [&](const std::vector<dds::EndpointInfo>& eps) {
    for (const auto& ep : eps) {
      if (auto ros = fromDdsTopicName(ep.topic_name))
        topics[*ros].insert(rosTypeName(ep.type_name));
    }
  };
  add(graph.publications());
  add(graph.subscriptions());
  for (const auto& [name, types] : topics) {
    std::cout << name;
    if (show_types) {
      std::cout << " [";
      bool first = true;
      for (const auto& t : types)
        std::cout << (first ? "" : ", ") << t, first = false;
      std::cout << "]";
    }
    std::cout << "\n";
  }
  return 0;
}

int runTopicEcho(const CommonOptions& common, const EchoOptions& options) {
  installStopHandler();
  auto node = makeCliNode();
  const std::string topic = resolveCliTopic(options.topic);
  const uint64_t limit = options.once ? 1 : options.count;
  uint64_t printed = 0;
  msg::Printer::Options popts;
  popts.print_arrays = !options.no_arrays;
  popts.max_array_items = options.max_items;
  const msg::TypeInfo* type = nullptr;
  // --timeout bounds the whole command, discovery included; without it, wait until Ctrl-C.
  const auto start = Clock::now();
  const double wait_s = options.timeout_s > 0 ? options.timeout_s : 1e9;
  (void)common;
  auto sub =
      subscribeDiscovered(*node, topic, wait_s, [&](const void* sample, const dds::SampleInfo&) {
        if (limit != 0 && printed >= limit) return;
        msg::printSample(*type, sample, std::cout, popts);
        std::cout << "---" << std::endl;
        ++printed;
      });
  type = sub.type;
  if (g_stop.load()) return stoppedExitCode();
  if (!sub.sub) return 1;
  while (!g_stop.load() && (limit == 0 || printed < limit)) {
    node->spinOnce(50ms);
    if (options.timeout_s > 0 && secondsSince(start) >= options.timeout_s &&
        (limit == 0 || printed < limit)) {
      std::fprintf(stderr, "amr: no message on %s within %.1f s\n", topic.c_str(),
                   secondsSince(start));
      return 1;
    }
  }
  if (g_stop.load() && (limit == 0 || printed < limit)) return stoppedExitCode();
  return 0;
}

int runTopicHz(const CommonOptions& common, const HzOptions& options) {
  installStopHandler();
  auto node = makeCliNode();
  const std::string topic = resolveCliTopic(options.topic);
  std::vector<double> stamps;  // s, steady clock, arrival times
  auto sub = subscribeDiscovered(
      *node, topic, std::max(common.discovery_wait_s, 10.0),
      [&](const void*, const dds::SampleInfo&) {
        stamps.push_back(std::chrono::duration<double>(Clock::now().time_since_epoch()).count());
        if (stamps.size() > options.window + 1) {
          stamps.erase(stamps.begin());
        }
      });
  if (g_stop.load()) return stoppedExitCode();
  if (!sub.sub) return 1;
  const auto start = Clock::now();
  auto next_report = start + 1s;
  bool any = false;
  while (!g_stop.load()) {
    node->spinOnce(50ms);
    const auto now = Clock::now();
    if (now >= next_report) {
      next_report += 1s;
      if (stamps.size() >= 2) {
        std::vector<double> d;
        for (std::size_t i = 1; i < stamps.size(); ++i)
          d.push_back(stamps[i] - stamps[i - 1]);
        double mean = 0;
        for (double x : d)
          mean += x;
        mean /= static_cast<double>(d.size());
        double var = 0;
        for (double x : d)
          var += (x - mean) * (x - mean);
        const double sd = std::sqrt(var / static_cast<double>(d.size()));
        const auto [mn, mx] = std::minmax_element(d.begin(), d.end());
        std::printf("average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %zu\n",
                    1.0 / mean, *mn, *mx, sd, d.size() + 1);
        std::fflush(stdout);
        any = true;
      } else {
        std::printf("no new messages\n");
        std::fflush(stdout);
      }
    }
    if (options.duration_s > 0 &&
        now - start >= std::chrono::duration<double>(options.duration_s)) {
      break;
    }
  }
  if (g_stop.load()) return stoppedExitCode();
  return any ? 0 : 1;
}

int runTopicPub(const CommonOptions& common, const PubOptions& options) {
  installStopHandler();
  const msg::TypeInfo* type = msg::findType(options.type);
  if (type == nullptr) {
    std::cerr << "amr topic pub: unknown type '" << options.type << "' (see amr types)\n";
    return 2;
  }
  msg::DynamicSample sample(*type);
  if (auto err = msg::readSampleYaml(*type, options.yaml, sample)) {
    std::cerr << "amr topic pub: " << *err << "\n";
    return 2;
  }
  auto node = makeCliNode();
  const std::string topic = resolveCliTopic(options.topic);
  // Catalogue topics get their own QoS so that the real subscribers match (cmd_vel's lease).
  dds::Qos qos = dds::qos::state(10);
  if (const auto* entry = topics::findInCatalogue(topic)) {
    if (entry->ros_type != type->ros_name) {
      std::cerr << "amr topic pub: " << topic << " carries " << entry->ros_type << ", not "
                << type->ros_name << "\n";
      return 2;
    }
    qos = entry->qos.writer;
  }
  dds::PublisherBase pub(node->participant(), type->descriptor, toDdsTopicName(topic), qos);
  const uint64_t times = options.once ? 1 : options.times;
  // Give discovery a moment so the first sample is not lost.
  const auto match_deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(common.discovery_wait_s));
  while (!g_stop.load() && pub.matchedCount() == 0 && Clock::now() < match_deadline) {
    std::this_thread::sleep_for(20ms);
  }
  const auto period = std::chrono::duration<double>(1.0 / std::max(options.rate_hz, 1e-3));
  uint64_t sent = 0;
  auto next = Clock::now();
  while (!g_stop.load() && (times == 0 || sent < times)) {
    if (!pub.writeRaw(sample.data())) {
      std::cerr << "amr topic pub: write failed\n";
      return 1;
    }
    ++sent;
    std::cout << "publishing #" << sent << std::endl;
    if (times != 0 && sent >= times) break;
    next += std::chrono::duration_cast<Clock::duration>(period);
    while (!g_stop.load() && Clock::now() < next)
      std::this_thread::sleep_for(10ms);
  }
  (void)pub.waitForAcks(1s);
  return g_stop.load() ? stoppedExitCode() : 0;
}

int runNodeList(const CommonOptions& common) {
  installStopHandler();
  auto node = makeCliNode();
  dds::GraphObserver graph(node->participant());
  spinFor(*node, std::chrono::duration<double>(common.discovery_wait_s));
  std::set<std::string> names;
  for (const auto& p : graph.participants()) {
    std::string name;
    std::string ns = "/";
    std::size_t pos = 0;
    while (pos < p.user_data.size()) {
      const std::size_t end = p.user_data.find(';', pos);
      const std::string item =
          p.user_data.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
      if (item.starts_with("name=")) name = item.substr(5);
      if (item.starts_with("namespace=")) ns = item.substr(10);
      if (end == std::string::npos) break;
      pos = end + 1;
    }
    if (name.empty() || name.front() == '_') continue;
    names.insert((ns == "/" ? "" : ns) + "/" + name);
  }
  for (const auto& n : names)
    std::cout << n << "\n";
  return 0;
}

int runTypes() {
  for (const auto& t : msg::allTypes())
    std::cout << t.ros_name << "\n";
  return 0;
}

}  // namespace amr::cli
