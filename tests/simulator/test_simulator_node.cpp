// amr_simulator as a process: sensor rates in sim time, /clock pace with --rate, /cmd_vel moving
// the ground truth and the odometry, goal and collision events, the CLI against it, start-up
// errors, and the same run twice with the same seed.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using Clock = std::chrono::steady_clock;

std::string simulator() {
  return amr::test::binDir() + "/amr_simulator";
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

// Cameras off unless a test needs them: they cost most of the CPU and parallel tests share it.
std::vector<std::string> simArgs(std::vector<std::string> extra) {
  std::vector<std::string> args = {"--name",        "simulator",
                                   "--param",       "camera.enabled:=false",
                                   "--params-file", source("config/params/sim.yaml")};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::unique_ptr<amr::Node> makeNode(const std::string& name) {
  amr::NodeOptions o;
  o.name = amr::test::unique(name);
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  return std::make_unique<amr::Node>(o);
}

using amr::test::spinFor;
using amr::test::spinUntil;

struct ClockWatch {
  std::int64_t latest_ns = -1;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Clock>> sub;
  explicit ClockWatch(amr::Node& node) {
    sub = node.createSubscription(amr::topics::kClock,
                                  [this](const amr::msg::Clock& c, const amr::dds::SampleInfo&) {
                                    latest_ns = amr::toNanoseconds(c.clock);
                                  });
  }
};

struct TruthWatch {
  bool received = false;
  double x = NAN;
  double y = NAN;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Odometry>> sub;
  TruthWatch(amr::Node& node, const amr::topics::Topic<amr::msg::Odometry>& topic) {
    sub = node.createSubscription(topic,
                                  [this](const amr::msg::Odometry& o, const amr::dds::SampleInfo&) {
                                    received = true;
                                    x = o.pose.pose.position.x;
                                    y = o.pose.pose.position.y;
                                  });
  }
};

class CmdVelSender {
 public:
  explicit CmdVelSender(amr::Node& node) : pub_(node.createPublisher(amr::topics::kCmdVel)) {}
  void send(double vx) {
    amr::msg::Twist t{};
    t.linear.x = vx;
    pub_->publish(t);
  }

 private:
  std::shared_ptr<amr::dds::Publisher<amr::msg::Twist>> pub_;
};

TEST(SimulatorNode, ScanFrontArrivesAtTheConfiguredRateInSimTime) {
  auto node = makeNode("scan_rate_probe");
  ClockWatch clock(*node);
  std::vector<std::int64_t> stamps;
  std::string frame;
  auto sub = node->createSubscription(
      amr::topics::kScanFront, [&](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) {
        stamps.push_back(amr::toNanoseconds(s.header.stamp));
        frame = std::string(amr::dds::view(s.header.frame_id));
      });
  ChildProcess sim(simulator(), simArgs({"--param", "lidar.rate_hz:=10.0"}));
  ASSERT_TRUE(spinUntil(
      *node, [&] { return stamps.size() >= 3; }, 10s))
      << sim.output();
  stamps.clear();
  spinFor(*node, 2500ms);
  ASSERT_GE(stamps.size(), 2U) << sim.output();
  // Scans per simulated second (the CPU sets how fast sim time runs; the rate is in sim time).
  const double sim_window_s = 1e-9 * static_cast<double>(stamps.back() - stamps.front());
  const double rate_hz = static_cast<double>(stamps.size() - 1) / sim_window_s;
  EXPECT_NEAR(rate_hz, 10.0, 1.0) << stamps.size() << " scans in " << sim_window_s << " s";
  EXPECT_EQ(frame, "lidar_front");
  // Stamps are sim time from the scenario start (clock_start_s 0), not the wall clock.
  EXPECT_LT(stamps.back(), 60'000'000'000);
  EXPECT_LE(stamps.back(), clock.latest_ns + 200'000'000);
}

TEST(SimulatorNode, ClockRunsAtRateTimesWallTime) {
  auto node = makeNode("clock_probe");
  ClockWatch clock(*node);
  ChildProcess sim(simulator(), simArgs({"--rate", "4"}));
  ASSERT_TRUE(spinUntil(
      *node, [&] { return clock.latest_ns > 500'000'000; }, 10s))
      << sim.output();
  const std::int64_t sim0 = clock.latest_ns;
  const auto wall0 = Clock::now();
  spinFor(*node, 2000ms);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  const double factor = 1e-9 * static_cast<double>(clock.latest_ns - sim0) / wall_s;
  // Never faster than asked; slower only if the CPU cannot keep up (shared CI cores).
  EXPECT_LT(factor, 4.4);
  EXPECT_GT(factor, 2.5) << "sim ran at x" << factor << "\n" << sim.output();
}

TEST(SimulatorNode, CmdVelMovesGroundTruthAndOdometry) {
  auto node = makeNode("drive_probe");
  TruthWatch truth(*node, amr::topics::kSimGroundTruth);
  TruthWatch odom(*node, amr::topics::kOdom);
  ClockWatch clock(*node);
  CmdVelSender cmd(*node);
  ChildProcess sim(simulator(), simArgs({"--rate", "2"}));
  ASSERT_TRUE(spinUntil(
      *node, [&] { return truth.received && odom.received; }, 10s))
      << sim.output();
  const double x0 = truth.x;
  const double y0 = truth.y;
  EXPECT_NEAR(x0, 1.0, 1e-6);  // corridor_static start
  EXPECT_NEAR(y0, 0.0, 1e-6);
  const std::int64_t t0 = clock.latest_ns;
  auto last_send = Clock::now() - 1s;
  // 0.4 m/s forward for 2.5 s of sim time.
  spinUntil(
      *node, [&] { return clock.latest_ns - t0 > 2'500'000'000; }, 10s,
      [&] {
        if (Clock::now() - last_send > 20ms) {
          cmd.send(0.4);
          last_send = Clock::now();
        }
      });
  spinFor(*node, 300ms);
  const double moved = truth.x - x0;
  // 0.4 m/s for 2.5 s less the 1 m/s^2 acceleration ramp: about 0.9 m; allow for the start-up
  // of the command stream and the stop at the end.
  EXPECT_GT(moved, 0.6);
  EXPECT_LT(moved, 1.2);
  EXPECT_NEAR(truth.y, y0, 0.05);
  // Encoder odometry (odom frame starts at the start pose) follows within a few percent.
  EXPECT_NEAR(odom.x, moved, 0.1 * moved);
}

TEST(SimulatorNode, DrivingIntoAWallGivesTheGoalThenOneCollision) {
  auto node = makeNode("event_probe");
  CmdVelSender cmd(*node);
  ClockWatch clock(*node);
  std::vector<std::pair<std::uint8_t, std::string>> events;
  auto sub = node->createSubscription(
      amr::topics::kSimEvents, [&](const amr::msg::SimEvent& e, const amr::dds::SampleInfo&) {
        events.emplace_back(e.kind, std::string(amr::dds::view(e.detail)));
      });
  ChildProcess sim(simulator(),
                   simArgs({"--rate", "2", "--param",
                            "scenario_file:=" + source("tests/simulator/data/wall_ahead.yaml")}));
  ASSERT_TRUE(spinUntil(
      *node, [&] { return clock.latest_ns >= 0; }, 10s))
      << sim.output();
  const std::int64_t t0 = clock.latest_ns;
  auto last_send = Clock::now() - 1s;
  // 0.5 m/s towards the wall 2 m ahead (minus half the robot) for 6 s of sim time: well into it.
  spinUntil(
      *node, [&] { return clock.latest_ns - t0 > 6'000'000'000; }, 15s,
      [&] {
        if (Clock::now() - last_send > 20ms) {
          cmd.send(0.5);
          last_send = Clock::now();
        }
      });
  spinFor(*node, 500ms);
  int collisions = 0;
  int goals = 0;
  for (const auto& [kind, detail] : events) {
    if (kind == amr::msg::SimEventConstants::COLLISION) {
      ++collisions;
      EXPECT_EQ(detail, "wall");
    }
    if (kind == amr::msg::SimEventConstants::GOAL_REACHED) ++goals;
  }
  EXPECT_EQ(collisions, 1) << sim.output();
  EXPECT_EQ(goals, 1) << sim.output();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().first, amr::msg::SimEventConstants::GOAL_REACHED);
}

// The simulator's own /diagnostics status, by key.
struct SimDiagnostics {
  using Status = amr::test::DiagnosticCopy;
  std::vector<Status> received;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> sub;
  explicit SimDiagnostics(amr::Node& node) {
    sub = node.createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          amr::test::forEachStatus(a, "simulator: ", [this](const std::string& task, Status c) {
            if (task == "simulation") received.push_back(std::move(c));
          });
        });
  }
  std::string latest(const std::string& key) const {
    if (received.empty()) return "";
    const auto it = received.back().values.find(key);
    return it == received.back().values.end() ? "" : it->second;
  }
};

// Acceptance (issue 9): a command reader that is not the base rejects NaN and inf, counts the
// rejection and says it on /diagnostics, and a valid command after them still drives.
TEST(SimulatorNode, NaNAndInfCmdVelAreRejectedCountedOnDiagnosticsAndAValidOneStillDrives) {
  auto node = makeNode("reject_probe");
  TruthWatch truth(*node, amr::topics::kSimGroundTruth);
  ClockWatch clock(*node);
  SimDiagnostics diag(*node);
  auto pub = node->createPublisher(amr::topics::kCmdVel);
  ChildProcess sim(simulator(), simArgs({"--rate", "2", "--param", "diagnostics_period_s:=0.2"}));
  ASSERT_TRUE(spinUntil(
      *node, [&] { return truth.received && !diag.received.empty(); }, 10s))
      << sim.output();
  ASSERT_TRUE(pub->waitForMatched(1, 5s));
  EXPECT_EQ(diag.latest("rejected_commands"), "0");
  EXPECT_EQ(diag.latest("last_command_rejection"), "none");
  EXPECT_EQ(diag.received.back().hardware_id, "simulation");
  // Ground truth is on /sim/*, never on /diagnostics.
  for (const char* truth_key : {"collisions", "goals_reached", "in_collision"})
    EXPECT_EQ(diag.received.back().values.count(truth_key), 0U) << truth_key;
  const double x0 = truth.x;
  const double y0 = truth.y;

  // One at a time: the reader keeps the last command only, so a second one sent at once could
  // replace the first before the simulator reads it.
  amr::msg::Twist nan_twist{};
  nan_twist.linear.x = std::numeric_limits<double>::quiet_NaN();
  pub->publish(nan_twist);
  ASSERT_TRUE(spinUntil(
      *node, [&] { return diag.latest("rejected_commands") == "1"; }, 5s))
      << sim.output();
  EXPECT_EQ(diag.received.back().level, amr::msg::DiagnosticStatusConstants::WARN);
  EXPECT_EQ(diag.received.back().message, "/cmd_vel rejected: linear.x is NaN");
  amr::msg::Twist inf_twist{};
  inf_twist.linear.x = std::numeric_limits<double>::infinity();
  pub->publish(inf_twist);
  ASSERT_TRUE(spinUntil(
      *node, [&] { return diag.latest("rejected_commands") == "2"; }, 5s))
      << sim.output();
  EXPECT_EQ(diag.latest("last_command_rejection"), "linear.x is +inf");
  EXPECT_EQ(diag.received.back().level, amr::msg::DiagnosticStatusConstants::WARN);
  EXPECT_EQ(diag.latest("commands"), "2");

  // The robot did not move (a NaN or inf that reached the world would make its pose NaN or fly).
  const std::int64_t t_rejected = clock.latest_ns;
  ASSERT_TRUE(spinUntil(
      *node, [&] { return clock.latest_ns - t_rejected > 500'000'000; }, 5s));
  EXPECT_NEAR(truth.x, x0, 1e-9);
  EXPECT_NEAR(truth.y, y0, 1e-9);

  // A valid command afterwards drives: 0.4 m/s for 1.5 s of sim time.
  const std::int64_t t0 = clock.latest_ns;
  auto last_send = Clock::now() - 1s;
  spinUntil(
      *node, [&] { return clock.latest_ns - t0 > 1'500'000'000; }, 10s,
      [&] {
        if (Clock::now() - last_send > 20ms) {
          amr::msg::Twist t{};
          t.linear.x = 0.4;
          pub->publish(t);
          last_send = Clock::now();
        }
      });
  spinFor(*node, 300ms);
  EXPECT_GT(truth.x - x0, 0.3) << sim.output();
  EXPECT_NEAR(truth.y, y0, 0.05);
  // Back to OK; the count and the last reason stay.
  EXPECT_EQ(diag.received.back().level, amr::msg::DiagnosticStatusConstants::OK)
      << diag.received.back().message;
  EXPECT_EQ(diag.latest("rejected_commands"), "2");
  EXPECT_EQ(diag.latest("last_command_rejection"), "linear.x is +inf");
}

TEST(SimulatorNode, AmrTopicHzMeasuresScanFront) {
  amr::test::useOwnDomain();
  ChildProcess sim(simulator(), simArgs({}));
  ASSERT_TRUE(sim.waitForOutput("scenario '", 10s)) << sim.output();
  const auto r = amr::test::runCommand(amr::test::binDir() + "/amr",
                                       {"topic", "hz", "/scan_front", "--duration", "3"}, 20s);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("average rate"), std::string::npos) << r.output;
}

TEST(SimulatorNode, SameSeedGivesTheSameScans) {
  auto node = makeNode("determinism_probe");
  std::map<std::int64_t, std::vector<float>> runs[2];
  int run = 0;
  auto sub = node->createSubscription(
      amr::topics::kScanFront, [&](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) {
        if (run > 1) return;
        const auto r = amr::dds::view(s.ranges);
        runs[run][amr::toNanoseconds(s.header.stamp)] = std::vector<float>(r.begin(), r.end());
      });
  for (run = 0; run < 2; ++run) {
    ChildProcess sim(simulator(), simArgs({"--rate", "2", "--param", "seed:=11"}));
    ASSERT_TRUE(spinUntil(
        *node, [&] { return runs[run].size() >= 8; }, 10s))
        << sim.output();
    sim.signal(SIGTERM);
    EXPECT_EQ(sim.wait(5s), 0);
    node->spinOnce(50ms);
  }
  int compared = 0;
  for (const auto& [stamp, ranges] : runs[0]) {
    const auto it = runs[1].find(stamp);
    if (it == runs[1].end()) continue;
    ++compared;
    EXPECT_EQ(ranges, it->second) << "scan at " << stamp << " ns";
  }
  EXPECT_GE(compared, 3);
}

TEST(SimulatorNode, BadStartUpConfigurationExitsWithCode2) {
  amr::test::useOwnDomain();
  const std::vector<std::vector<std::string>> bad = {
      {"--param", "scenario_file:=/nonexistent/scenario.yaml"},
      {"--rate", "0"},
      {"--param", "use_sim_time:=true"},
      {"--param", "lidar.rate_hz:=-1.0"},
      {"--param", "no_such_key:=1"},
      {"--param", "robot_description_file:=/nonexistent.urdf"},
  };
  for (const auto& args : bad) {
    const auto r = amr::test::runCommand(simulator(), args, 20s);
    EXPECT_EQ(r.code, 2) << args.back() << "\n" << r.output;
  }
}

}  // namespace
