// The clean-exit checks of clean_exit.hpp can fail: a node stopped with SIGINT exits 0 and its
// participant is disposed at once, while a node killed with SIGKILL (no shutdown code) exits 137
// and leaves its participant alive for remote peers until its lease (2 s on loopback) runs out.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "amr/runtime/node.hpp"
#include "clean_exit.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;

std::unique_ptr<amr::Node> observer() {
  amr::NodeOptions o;
  o.name = amr::test::unique("clean_exit_probe");
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  return std::make_unique<amr::Node>(o);
}

bool listed(const std::vector<std::string>& participants, const std::string& name) {
  for (const auto& p : participants)
    if (p.rfind("name=" + name + ";", 0) == 0) return true;
  return false;
}

TEST(CleanExit, SigintDisposesTheParticipantAndSigkillLeavesIt) {
  auto node = observer();
  amr::test::ParticipantWatch watch(*node);
  const std::string bin = amr::test::binDir() + "/amr_scan_monitor";
  ChildProcess clean(bin, {"--name", "clean_monitor"});
  ChildProcess killed(bin, {"--name", "killed_monitor"});
  const auto both = [&] {
    const auto r = watch.remote();
    return listed(r, "clean_monitor") && listed(r, "killed_monitor");
  };
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!both() && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(both()) << clean.output() << killed.output();

  const auto reports = amr::test::stopAll({{"clean", &clean}}, SIGINT, 5s);
  EXPECT_TRUE(amr::test::allExitedCleanly(reports)) << amr::test::describe(reports);
  // Disposed as the node deletes its participant: gone at once, long before a lease would run
  // out (2 s in config/dds/loopback.xml).
  const auto gone = [&](const std::string& name, std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (listed(watch.remote(), name) && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(20ms);
    return !listed(watch.remote(), name);
  };
  EXPECT_TRUE(gone("clean_monitor", 1s));
  EXPECT_TRUE(listed(watch.remote(), "killed_monitor"));

  killed.signal(SIGKILL);
  EXPECT_EQ(killed.wait(5s), 128 + SIGKILL);
  EXPECT_TRUE(killed.killedBySignal());
  const auto kill_report = amr::test::stopAll({{"killed", &killed}}, SIGINT, 1s);
  EXPECT_FALSE(amr::test::allExitedCleanly(kill_report)) << "137 is not a clean exit";
  // No shutdown code ran: peers still see the participant until its lease runs out.
  EXPECT_TRUE(listed(watch.remote(), "killed_monitor"));
  EXPECT_FALSE(gone("killed_monitor", 100ms));
  EXPECT_TRUE(gone("killed_monitor", 10s)) << "the lease ends it";
  EXPECT_FALSE(amr::test::processExists(clean.pid()));
  EXPECT_FALSE(amr::test::processExists(killed.pid()));
  EXPECT_TRUE(amr::test::childrenOf().empty());
  EXPECT_TRUE(watch.waitUntilNoneRemote(1s).empty());
}

TEST(CleanExit, ChildrenOfSeesAProcessUntilItIsReaped) {
  amr::test::useOwnDomain();
  ChildProcess sleeper("/bin/sleep", {"30"});
  std::this_thread::sleep_for(50ms);
  const auto children = amr::test::childrenOf();
  EXPECT_NE(std::find(children.begin(), children.end(), sleeper.pid()), children.end());
  EXPECT_GT(amr::test::cpuSeconds(sleeper.pid()), -1.0);  // finite while it exists
  const auto reports = amr::test::stopAll({{"sleep", &sleeper}}, SIGINT, 5s);
  ASSERT_EQ(reports.size(), 1U);
  EXPECT_EQ(reports[0].code, 128 + SIGINT);  // sleep does not handle SIGINT
  EXPECT_TRUE(amr::test::childrenOf().empty());
  EXPECT_FALSE(amr::test::processExists(sleeper.pid()));
  EXPECT_TRUE(std::isnan(amr::test::cpuSeconds(sleeper.pid())));
}

}  // namespace
