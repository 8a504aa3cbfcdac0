// Node processes talking over loopback DDS: what the acceptance of the foundation asks for.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <thread>

#include "amr/runtime/node.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;

std::string peer() {
  return amr::test::binDir() + "/amr_test_peer";
}
std::string data(const std::string& f) {
  return amr::test::sourceDir() + "/tests/data/runtime/" + f;
}

TEST(Processes, LaserScanWith1440RangesCrossesProcesses) {
  amr::test::useOwnDomain();
  const std::string topic = "--param=topic:=" + amr::test::unique("scan_xproc");
  const std::string t = amr::test::unique("scan_xproc");
  ChildProcess sub(peer(),
                   {"--name", "sub", "--param", "mode:=scan-sub", "--param", "topic:=" + t});
  ChildProcess pub(peer(),
                   {"--name", "pub", "--param", "mode:=scan-pub", "--param", "topic:=" + t});
  const auto code = sub.wait(30s);
  ASSERT_TRUE(code) << sub.output();
  EXPECT_EQ(*code, 0) << sub.output();  // 0: every field matched
  pub.signal(SIGTERM);
  EXPECT_EQ(pub.wait(10s), 0) << pub.output();  // clean shutdown on SIGTERM
}

TEST(Processes, LatchedGridReachesLateSubscriber) {
  amr::test::useOwnDomain();
  const std::string t = amr::test::unique("grid_latched");
  ChildProcess pub(peer(),
                   {"--name", "map_pub", "--param", "mode:=grid-pub", "--param", "topic:=" + t});
  ASSERT_TRUE(pub.waitForOutput("grid published", 20s)) << pub.output();
  std::this_thread::sleep_for(2s);
  ChildProcess sub(peer(),
                   {"--name", "map_sub", "--param", "mode:=grid-sub", "--param", "topic:=" + t});
  const auto code = sub.wait(30s);
  ASSERT_TRUE(code) << sub.output();
  EXPECT_EQ(*code, 0) << sub.output();
}

TEST(Processes, SubscriberLearnsPublisherWasKilled) {
  amr::NodeOptions o;
  o.name = amr::test::unique("watcher");
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  amr::Node node(o);
  const std::string t = amr::test::unique("cmd");
  int alive = 0;
  int lost_events = 0;
  std::chrono::steady_clock::time_point lost_at{};
  amr::dds::SubscriptionEvents ev;
  ev.on_liveliness_changed = [&](const amr::dds::LivelinessChanged& l) {
    alive = l.alive_count;
    if (l.not_alive_count_change > 0 || l.alive_count_change < 0) {
      ++lost_events;
      lost_at = std::chrono::steady_clock::now();
    }
  };
  uint64_t received = 0;
  auto sub = node.createSubscription<amr::msg::Twist>(
      t, amr::topics::kCmdVel.qos.reader,
      [&](const amr::msg::Twist&, const amr::dds::SampleInfo&) { ++received; }, ev);
  ChildProcess pub(peer(),
                   {"--name", "commander", "--param", "mode:=cmd-pub", "--param", "topic:=" + t});
  const auto wait_end = std::chrono::steady_clock::now() + 20s;
  while ((alive < 1 || received < 5) && std::chrono::steady_clock::now() < wait_end) {
    node.spinOnce(10ms);
  }
  ASSERT_EQ(alive, 1) << pub.output();
  ASSERT_GE(received, 5u);
  pub.signal(SIGKILL);
  const auto killed_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(pub.wait(5s));
  while (lost_events == 0 && std::chrono::steady_clock::now() - killed_at < 5s) {
    node.spinOnce(5ms);
  }
  ASSERT_EQ(lost_events, 1);
  const auto delay = std::chrono::duration<double>(lost_at - killed_at).count();
  EXPECT_LT(delay, 1.5) << "publisher loss noticed after " << delay << " s";
  EXPECT_EQ(alive, 0);
}

// Every node shuts down cleanly (exit 0, its shutdown path run) on each terminating signal a
// user or the system sends, SIGHUP included (closing the SSH terminal that started it).
TEST(Processes, EveryShutdownSignalEndsANodeCleanly) {
  amr::test::useOwnDomain();
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
    const std::string name = sigabbrev_np(sig);
    ChildProcess node(peer(), {"--name", amr::test::unique("sig_" + name), "--param",
                               "mode:=grid-pub", "--param", "topic:=" + amr::test::unique("sig")});
    // Logged once the node runs, so its signal mask is in place.
    ASSERT_TRUE(node.waitForOutput("grid published", 20s)) << node.output();
    node.signal(sig);
    const auto code = node.wait(10s);
    ASSERT_TRUE(code) << "SIG" << name << " did not end the node: " << node.output();
    EXPECT_EQ(*code, 0) << "SIG" << name << ": " << node.output();
    EXPECT_NE(node.output().find("received SIG" + name + ", shutting down"), std::string::npos)
        << node.output();
  }
}

// A second signal while the clean shutdown hangs ends the node at once (128 + N).
TEST(Processes, SecondSignalDuringAHangingShutdownExitsAtOnce) {
  amr::test::useOwnDomain();
  ChildProcess node(peer(),
                    {"--name", amr::test::unique("hang"), "--param", "mode:=grid-pub", "--param",
                     "topic:=" + amr::test::unique("hang"), "--param", "shutdown_hang_s:=60"});
  ASSERT_TRUE(node.waitForOutput("grid published", 20s)) << node.output();
  node.signal(SIGTERM);
  ASSERT_TRUE(node.waitForOutput("shutdown hangs", 10s)) << node.output();
  const auto second = std::chrono::steady_clock::now();
  node.signal(SIGINT);
  const auto code = node.wait(10s);
  ASSERT_TRUE(code) << node.output();
  EXPECT_EQ(*code, 130) << node.output();
  EXPECT_LT(std::chrono::steady_clock::now() - second, 5s);
  EXPECT_NE(node.output().find("received SIGINT again during shutdown"), std::string::npos)
      << node.output();
}

TEST(Processes, BadParameterFilesExitWithCode2) {
  struct Case {
    std::string file;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {data("unknown_key.yaml"), {"unknown_key.yaml:4", "rate_hzz", "did you mean 'rate_hz'"}},
      {data("wrong_type.yaml"), {"wrong_type.yaml:3", "rate_hz", "expected double"}},
      {data("out_of_range.yaml"), {"out_of_range.yaml:3", "rate_hz", "[0.1, 1000]", "5000"}},
      {data("missing.yaml"), {"missing.yaml", "not found"}},
  };
  for (const auto& c : cases) {
    const auto r = amr::test::runCommand(peer(), {"--params-file", c.file});
    EXPECT_EQ(r.code, 2) << c.file << "\n" << r.output;
    for (const auto& e : c.expected) {
      EXPECT_NE(r.output.find(e), std::string::npos) << "'" << e << "' not in: " << r.output;
    }
  }
  // An override with a wrong type is the same kind of error.
  const auto r = amr::test::runCommand(peer(), {"--param", "rate_hz:=abc"});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("rate_hz"), std::string::npos) << r.output;
  // An unknown option is a usage error with the same exit code.
  EXPECT_EQ(amr::test::runCommand(peer(), {"--bogus"}).code, 2);
}

TEST(Processes, HelpListsParameters) {
  const auto r = amr::test::runCommand(peer(), {"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("--params-file"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rate_hz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Hz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("use_sim_time"), std::string::npos) << r.output;
}

}  // namespace
