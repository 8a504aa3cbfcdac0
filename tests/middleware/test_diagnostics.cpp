// amr/runtime/diagnostics.hpp: the status builder (levels, mergeSummary, number formats) and a
// DiagnosticsUpdater on a node, read back from /diagnostics by another node.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::DiagnosticLevel;
using amr::DiagnosticStatusBuilder;
using amr::formatDiagnosticValue;

TEST(DiagnosticStatusBuilder, StartsOkAndEmpty) {
  DiagnosticStatusBuilder b;
  EXPECT_EQ(b.level(), DiagnosticLevel::Ok);
  EXPECT_EQ(b.message(), "");
  EXPECT_TRUE(b.values().empty());
  EXPECT_EQ(b.find("x"), nullptr);
}

TEST(DiagnosticStatusBuilder, LevelsAreTheMessageConstants) {
  using C = amr::msg::DiagnosticStatusConstants;
  EXPECT_EQ(static_cast<uint8_t>(DiagnosticLevel::Ok), C::OK);
  EXPECT_EQ(static_cast<uint8_t>(DiagnosticLevel::Warn), C::WARN);
  EXPECT_EQ(static_cast<uint8_t>(DiagnosticLevel::Error), C::ERROR);
  EXPECT_EQ(static_cast<uint8_t>(DiagnosticLevel::Stale), C::STALE);
  EXPECT_EQ(amr::toString(DiagnosticLevel::Ok), "OK");
  EXPECT_EQ(amr::toString(DiagnosticLevel::Warn), "WARN");
  EXPECT_EQ(amr::toString(DiagnosticLevel::Error), "ERROR");
  EXPECT_EQ(amr::toString(DiagnosticLevel::Stale), "STALE");
}

TEST(DiagnosticStatusBuilder, SummaryReplacesLevelAndMessage) {
  DiagnosticStatusBuilder b;
  b.summary(DiagnosticLevel::Error, "link down");
  b.summary(DiagnosticLevel::Ok, "ok");
  EXPECT_EQ(b.level(), DiagnosticLevel::Ok);
  EXPECT_EQ(b.message(), "ok");
}

// diagnostic_updater's DiagnosticStatusWrapper::mergeSummary, case by case.
TEST(DiagnosticStatusBuilder, MergeSummaryWorstLevelWinsAndProblemsAreJoined) {
  struct Case {
    DiagnosticLevel first;
    const char* first_text;
    DiagnosticLevel merged;
    const char* merged_text;
    DiagnosticLevel level;
    const char* message;
  };
  using L = DiagnosticLevel;
  const Case cases[] = {
      {L::Ok, "ok", L::Ok, "fine", L::Ok, "ok"},                // OK into OK: first text stays
      {L::Ok, "ok", L::Warn, "slow", L::Warn, "slow"},          // a problem replaces "ok"
      {L::Warn, "slow", L::Ok, "fine", L::Warn, "slow"},        // OK never hides a problem
      {L::Warn, "slow", L::Warn, "hot", L::Warn, "slow; hot"},  // two problems: both said
      {L::Warn, "slow", L::Error, "down", L::Error, "slow; down"},
      {L::Error, "down", L::Warn, "slow", L::Error, "down; slow"},  // never lowered
      {L::Error, "down", L::Stale, "old", L::Stale, "down; old"},   // numeric max, as in ROS
      {L::Warn, "", L::Error, "down", L::Error, "down"},            // no "; " before nothing
  };
  for (const Case& c : cases) {
    DiagnosticStatusBuilder b;
    b.summary(c.first, c.first_text);
    b.mergeSummary(c.merged, c.merged_text);
    EXPECT_EQ(b.level(), c.level) << c.first_text << " + " << c.merged_text;
    EXPECT_EQ(b.message(), c.message) << c.first_text << " + " << c.merged_text;
  }
}

TEST(DiagnosticStatusBuilder, NumbersAreFormattedOneWay) {
  EXPECT_EQ(formatDiagnosticValue(0.1234567), "0.123");  // 3 decimals unless asked
  EXPECT_EQ(formatDiagnosticValue(2.0), "2.000");
  EXPECT_EQ(formatDiagnosticValue(-3.14159, 2), "-3.14");
  EXPECT_EQ(formatDiagnosticValue(12.7, 0), "13");
  EXPECT_EQ(formatDiagnosticValue(-0.0), "0.000");     // no negative zero
  EXPECT_EQ(formatDiagnosticValue(-0.0004), "0.000");  // rounds to zero: no sign either
  EXPECT_EQ(formatDiagnosticValue(-0.4, 0), "0");
  EXPECT_EQ(formatDiagnosticValue(-0.0006), "-0.001");
  EXPECT_EQ(formatDiagnosticValue(std::nan("")), "nan");
  EXPECT_EQ(formatDiagnosticValue(-std::nan("")), "nan");
  EXPECT_EQ(formatDiagnosticValue(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(formatDiagnosticValue(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(formatDiagnosticValue(1.5, -4), "2");  // decimals clamped to [0, 17]
  EXPECT_EQ(formatDiagnosticValue(0.5, 40), "0.50000000000000000");
  EXPECT_EQ(formatDiagnosticValue(1e300, 0).size(), 301U);  // no truncation

  DiagnosticStatusBuilder b;
  b.add("int", 42)
      .add("negative", int64_t{-7})
      .add("u64", std::numeric_limits<uint64_t>::max())
      .add("u8", uint8_t{200})  // a number, not a character
      .add("flag", true)
      .add("off", false)
      .add("double", 0.5)
      .add("float", 1.25F)
      .add("volts", 24.06, 1)
      .add("literal", "text")
      .add("string", std::string("s"))
      .add("view", std::string_view("v"))
      .add("null", static_cast<const char*>(nullptr));
  const std::map<std::string, std::string> expected = {
      {"int", "42"},       {"negative", "-7"}, {"u64", "18446744073709551615"},
      {"u8", "200"},       {"flag", "true"},   {"off", "false"},
      {"double", "0.500"}, {"float", "1.250"}, {"volts", "24.1"},
      {"literal", "text"}, {"string", "s"},    {"view", "v"},
      {"null", ""}};
  ASSERT_EQ(b.values().size(), expected.size());
  for (const auto& [k, v] : expected) {
    ASSERT_NE(b.find(k), nullptr) << k;
    EXPECT_EQ(*b.find(k), v) << k;
  }
  EXPECT_EQ(b.values().front().first, "int");  // in the order added
  EXPECT_EQ(b.values().back().first, "null");
}

TEST(DiagnosticStatusBuilder, ResetForgetsEverything) {
  DiagnosticStatusBuilder b;
  b.summary(DiagnosticLevel::Error, "x");
  b.hardwareId("dev");
  b.add("k", 1);
  b.reset("default_hw");
  EXPECT_EQ(b.level(), DiagnosticLevel::Ok);
  EXPECT_EQ(b.message(), "");
  EXPECT_EQ(b.hardwareId(), "default_hw");
  EXPECT_TRUE(b.values().empty());
}

// ---- On the wire -------------------------------------------------------------------------------

struct StatusCopy {
  uint8_t level = 255;
  std::string name;
  std::string message;
  std::string hardware_id;
  std::vector<std::pair<std::string, std::string>> values;
};

struct ArrayCopy {
  int64_t stamp_ns = 0;
  std::vector<StatusCopy> status;
};

class DiagnosticsOnTheWire : public ::testing::Test {
 protected:
  void SetUp() override {
    const uint32_t domain = amr::test::useOwnDomain();
    amr::NodeOptions o;
    o.name = amr::test::unique("diag_node");
    o.domain_id = domain;
    o.log_level = "warn";
    node_ = std::make_unique<amr::Node>(o);
    o.name = amr::test::unique("diag_reader");
    reader_ = std::make_unique<amr::Node>(o);
    sub_ = reader_->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& m, const amr::dds::SampleInfo&) {
          ArrayCopy a;
          a.stamp_ns = amr::toNanoseconds(m.header.stamp);
          for (const auto& s : amr::dds::view(m.status)) {
            StatusCopy c;
            c.level = s.level;
            c.name = amr::dds::view(s.name);
            c.message = amr::dds::view(s.message);
            c.hardware_id = amr::dds::view(s.hardware_id);
            for (const auto& kv : amr::dds::view(s.values))
              c.values.emplace_back(amr::dds::view(kv.key), amr::dds::view(kv.value));
            a.status.push_back(std::move(c));
          }
          arrays.push_back(std::move(a));
        });
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil({node_.get(), reader_.get()}, done, timeout, each,
                                std::chrono::milliseconds(5));
  }

  std::unique_ptr<amr::Node> node_;
  std::unique_ptr<amr::Node> reader_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> sub_;
  std::vector<ArrayCopy> arrays;
};

TEST_F(DiagnosticsOnTheWire, ForceUpdatePublishesEveryTaskAsNodeColonTask) {
  // A period far beyond the test: only forceUpdate() publishes.
  amr::DiagnosticsUpdater updater(*node_, 60.0, "robot_hw");
  int link_calls = 0;
  updater.add("link", [&](DiagnosticStatusBuilder& s) {
    ++link_calls;
    s.summary(DiagnosticLevel::Ok, "up");
    s.add("frames", uint64_t{12}).add("rate_hz", 9.87654).add("open", true);
  });
  updater.add("battery", [](DiagnosticStatusBuilder& s) {
    s.hardwareId("bms0");
    s.summary(DiagnosticLevel::Warn, "low");
    s.mergeSummary(DiagnosticLevel::Error, "hot");
    s.add("voltage_v", 21.04, 1);
  });
  updater.add("broken", [](DiagnosticStatusBuilder&) { throw std::runtime_error("boom"); });
  updater.setStampClock([] { return int64_t{42'000'000'007}; });

  // Re-sent until the reader has matched; each call runs every task once.
  auto last = std::chrono::steady_clock::now() - 1s;
  ASSERT_TRUE(spinUntil([&] { return !arrays.empty(); }, 10s,
                        [&] {
                          if (std::chrono::steady_clock::now() - last > 100ms) {
                            updater.forceUpdate();
                            last = std::chrono::steady_clock::now();
                          }
                        }));
  const ArrayCopy& a = arrays.front();
  EXPECT_EQ(a.stamp_ns, 42'000'000'007);
  ASSERT_EQ(a.status.size(), 3U);

  const StatusCopy& link = a.status[0];
  EXPECT_EQ(link.name, node_->name() + ": link");
  EXPECT_EQ(link.level, amr::msg::DiagnosticStatusConstants::OK);
  EXPECT_EQ(link.message, "up");
  EXPECT_EQ(link.hardware_id, "robot_hw");
  const std::vector<std::pair<std::string, std::string>> link_values = {
      {"frames", "12"}, {"rate_hz", "9.877"}, {"open", "true"}};
  EXPECT_EQ(link.values, link_values);

  const StatusCopy& battery = a.status[1];
  EXPECT_EQ(battery.name, node_->name() + ": battery");
  EXPECT_EQ(battery.level, amr::msg::DiagnosticStatusConstants::ERROR);
  EXPECT_EQ(battery.message, "low; hot");
  EXPECT_EQ(battery.hardware_id, "bms0");
  ASSERT_EQ(battery.values.size(), 1U);
  EXPECT_EQ(battery.values[0].second, "21.0");

  // A throwing task is a status, not an exception in the executor.
  const StatusCopy& broken = a.status[2];
  EXPECT_EQ(broken.name, node_->name() + ": broken");
  EXPECT_EQ(broken.level, amr::msg::DiagnosticStatusConstants::ERROR);
  EXPECT_EQ(broken.message, "diagnostic task failed: boom");
  EXPECT_EQ(broken.hardware_id, "robot_hw");
  EXPECT_TRUE(broken.values.empty());

  // Every publication ran the tasks again (no stale values from the previous one).
  EXPECT_LE(static_cast<int>(arrays.size()), link_calls);
  ASSERT_EQ(updater.lastStatuses().size(), 3U);
  EXPECT_EQ(updater.lastStatuses()[1].message(), "low; hot");
}

TEST_F(DiagnosticsOnTheWire, PublishesEveryPeriodStampedWithTheNodeClock) {
  amr::DiagnosticsUpdater updater(*node_, 0.1);
  int calls = 0;
  updater.add("tick", [&](DiagnosticStatusBuilder& s) { s.add("calls", ++calls); });
  const int64_t before_ns = node_->nowNs();
  // Once matched, about 10 arrays a second on the node's timer, without forceUpdate().
  ASSERT_TRUE(spinUntil([&] { return arrays.size() >= 5; }, 10s)) << calls << " task runs";
  const int64_t after_ns = node_->nowNs();
  for (const ArrayCopy& a : arrays) {
    ASSERT_EQ(a.status.size(), 1U);
    EXPECT_EQ(a.status[0].name, node_->name() + ": tick");
    EXPECT_EQ(a.status[0].hardware_id, "");
    EXPECT_GE(a.stamp_ns, before_ns);  // node.now() (the system clock here)
    EXPECT_LE(a.stamp_ns, after_ns);
  }
  // The count increases by one per publication: each array is a fresh run of the task.
  for (std::size_t i = 1; i < arrays.size(); ++i) {
    EXPECT_EQ(std::stoi(arrays[i].status[0].values.at(0).second),
              std::stoi(arrays[i - 1].status[0].values.at(0).second) + 1);
  }
}

TEST_F(DiagnosticsOnTheWire, NoTaskNoPublication) {
  amr::DiagnosticsUpdater updater(*node_, 0.1);
  updater.forceUpdate();
  spinUntil([] { return false; }, 600ms);
  EXPECT_TRUE(arrays.empty());
}

}  // namespace
