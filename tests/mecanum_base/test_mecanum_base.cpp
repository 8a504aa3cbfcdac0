// amr_mecanum_base against `amr emulate scout` across processes: the emulator listens on a Unix
// SOCK_SEQPACKET socket, the node connects with can_interface unix:PATH, and this test talks
// DDS (/cmd_vel in, /base_state, /odom, /diagnostics out) in its own domain. The node's candump
// trace shows the bytes that really went over the socket.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/io/can_transport.hpp"
#include "amr/io/candump.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using Clock = std::chrono::steady_clock;
using C = amr::msg::BaseStateConstants;

std::string baseExe() {
  return amr::test::binDir() + "/amr_mecanum_base";
}
std::string amrCli() {
  return amr::test::binDir() + "/amr";
}

struct StateSample {
  uint8_t command_state = 255;
  bool estop = false;
  bool can_link_up = false;
  bool remote_control = false;
  bool feedback_timeout = false;
  uint32_t error_bits = 0;
  double commanded_x = 0.0;
  double commanded_y = 0.0;
  double commanded_wz = 0.0;
  std::string text;
  Clock::time_point at;
};

struct OdomSample {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  double vx = 0.0;
  double cov_xx = 0.0;
  bool seen = false;
};

// The test's own DDS node with what it reads from the base.
struct Observer {
  explicit Observer(const std::string& name) {
    amr::NodeOptions o;
    o.name = amr::test::unique(name);
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<amr::Node>(o);
    state_sub = node->createSubscription(
        amr::topics::kBaseState, [this](const amr::msg::BaseState& s, const amr::dds::SampleInfo&) {
          StateSample x;
          x.command_state = s.command_state;
          x.estop = s.estop;
          x.can_link_up = s.can_link_up;
          x.remote_control = s.remote_control;
          x.feedback_timeout = s.feedback_timeout;
          x.error_bits = s.error_bits;
          x.commanded_x = s.commanded_linear_x;
          x.commanded_y = s.commanded_linear_y;
          x.commanded_wz = s.commanded_angular_z;
          x.text = std::string(amr::dds::view(s.status_text));
          x.at = Clock::now();
          states.push_back(x);
        });
    odom_sub = node->createSubscription(
        amr::topics::kOdom, [this](const amr::msg::Odometry& m, const amr::dds::SampleInfo&) {
          odom.x = m.pose.pose.position.x;
          odom.y = m.pose.pose.position.y;
          odom.yaw = 2.0 * std::atan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w);
          odom.vx = m.twist.twist.linear.x;
          odom.cov_xx = m.pose.covariance[0];
          odom.seen = true;
        });
    diag_sub = node->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          // "<node name>: CAN <interface>" (the node's name is unique per test)
          amr::test::forEachStatus(a, "",
                                   [this](const std::string& status, amr::test::DiagnosticCopy s) {
                                     if (status.find(": CAN ") != std::string::npos)
                                       can_diag = std::move(s.values);
                                   });
        });
    tf_sub = node->createSubscription(
        amr::topics::kTf, [this](const amr::msg::TFMessage& m, const amr::dds::SampleInfo&) {
          for (const auto& t : amr::dds::view(m.transforms)) {
            if (std::string(amr::dds::view(t.header.frame_id)) == "odom" &&
                std::string(amr::dds::view(t.child_frame_id)) == "base_footprint")
              ++odom_tf_count;
          }
        });
    joint_sub = node->createSubscription(
        amr::topics::kJointStates,
        [this](const amr::msg::JointState& m, const amr::dds::SampleInfo&) {
          joint_names.clear();
          for (const auto* n : amr::dds::view(m.name))
            joint_names.emplace_back(amr::dds::view(n));
          joint_velocities.assign(amr::dds::view(m.velocity).begin(),
                                  amr::dds::view(m.velocity).end());
        });
    cmd_pub = node->createPublisher(amr::topics::kCmdVel);
    clear_pub = node->createPublisher(amr::topics::kBaseClearErrors);
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil(*node, done, timeout, each);
  }

  // Publishes `twist` at about 50 Hz while spinning.
  bool driveUntil(const amr::msg::Twist& twist, const std::function<bool()>& done,
                  std::chrono::milliseconds timeout) {
    auto next = Clock::now();
    return spinUntil(done, timeout, [&] {
      if (Clock::now() < next) return;
      next += 20ms;
      cmd_pub->publish(twist);
    });
  }

  StateSample latest() const { return states.empty() ? StateSample{} : states.back(); }
  uint64_t diag(const std::string& key) const {
    const auto it = can_diag.find(key);
    return it == can_diag.end() ? 0 : std::stoull(it->second);
  }

  std::unique_ptr<amr::Node> node;
  std::vector<StateSample> states;
  OdomSample odom;
  std::map<std::string, std::string> can_diag;
  uint64_t odom_tf_count = 0;
  std::vector<std::string> joint_names;
  std::vector<double> joint_velocities;
  std::shared_ptr<amr::dds::Subscription<amr::msg::BaseState>> state_sub;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Odometry>> odom_sub;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub;
  std::shared_ptr<amr::dds::Subscription<amr::msg::TFMessage>> tf_sub;
  std::shared_ptr<amr::dds::Subscription<amr::msg::JointState>> joint_sub;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Twist>> cmd_pub;
  std::shared_ptr<amr::dds::Publisher<amr::msg::BaseClearErrors>> clear_pub;
};

amr::msg::Twist twist(double vx, double vy, double wz) {
  amr::msg::Twist t{};
  t.linear.x = vx;
  t.linear.y = vy;
  t.angular.z = wz;
  return t;
}

// Emulator + base node on a fresh socket, with a candump trace of the node.
struct Rig {
  explicit Rig(const std::string& tag, const std::vector<std::string>& emulator_args = {},
               const std::vector<std::string>& base_params = {}) {
    socket = "/tmp/" + amr::test::unique("amr_scout_" + tag) + ".sock";
    trace = "/tmp/" + amr::test::unique("amr_scout_" + tag) + ".log";
    ::unlink(trace.c_str());
    std::vector<std::string> e{"emulate", "scout", "--socket", socket, "--report", "0.2"};
    e.insert(e.end(), emulator_args.begin(), emulator_args.end());
    emulator = std::make_unique<ChildProcess>(amrCli(), e);
    EXPECT_TRUE(emulator->waitForOutput("listening on", 10s)) << emulator->output();
    std::vector<std::string> b{"--name",  amr::test::unique("mecanum_base"),
                               "--param", "can_interface:=unix:" + socket,
                               "--param", "candump_file:=" + trace};
    for (const auto& p : base_params) {
      b.emplace_back("--param");
      b.push_back(p);
    }
    base = std::make_unique<ChildProcess>(baseExe(), b);
  }
  ~Rig() {
    base.reset();
    emulator.reset();
    ::unlink(trace.c_str());
    ::unlink(socket.c_str());
  }

  std::vector<amr::io::CandumpRecord> framesWithId(canid_t id) const {
    std::ifstream in(trace);
    std::vector<amr::io::CandumpRecord> out;
    for (auto& r : amr::io::readCandumpLog(in).records)
      if (r.frame.can_id == id) out.push_back(r);
    return out;
  }
  std::vector<amr::io::CandumpRecord> motionFrames() const { return framesWithId(0x111); }

  std::string socket;
  std::string trace;
  std::unique_ptr<ChildProcess> emulator;
  std::unique_ptr<ChildProcess> base;
};

bool isZero(const can_frame& f) {
  return std::all_of(std::begin(f.data), std::end(f.data), [](uint8_t b) { return b == 0; });
}

int64_t wallUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct TruePose {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// The last pose the emulator printed.
std::optional<TruePose> lastTruePose(const std::string& output) {
  static const std::regex re(R"(pose x=(-?[0-9.]+) y=(-?[0-9.]+) yaw=(-?[0-9.]+))");
  std::optional<TruePose> last;
  for (auto it = std::sregex_iterator(output.begin(), output.end(), re);
       it != std::sregex_iterator(); ++it)
    last = TruePose{std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3])};
  return last;
}

TEST(MecanumBaseProcess, CmdVelGivesExactMotionBytesAndOdometryFollowsTheEmulator) {
  Observer obs("mb_bytes");
  Rig rig("bytes");
  const auto cmd = twist(0.15, 0.2, 0.3);
  const auto start = Clock::now();
  // Drive for 3 s of active commanding.
  ASSERT_TRUE(obs.driveUntil(
      cmd,
      [&] {
        const StateSample s = obs.latest();
        return s.command_state == C::COMMAND_ACTIVE && Clock::now() - start > 4s;
      },
      20s))
      << rig.base->output() << rig.emulator->output();
  const StateSample s = obs.latest();
  EXPECT_NEAR(s.commanded_x, 0.15, 1e-9);
  EXPECT_NEAR(s.commanded_y, 0.2, 1e-9);
  EXPECT_NEAR(s.commanded_wz, 0.3, 1e-9);
  EXPECT_TRUE(s.can_link_up);
  EXPECT_GT(obs.odom_tf_count, 10U);
  EXPECT_EQ(obs.joint_names,
            (std::vector<std::string>{"front_left_wheel_joint", "front_right_wheel_joint",
                                      "rear_left_wheel_joint", "rear_right_wheel_joint"}));
  ASSERT_EQ(obs.joint_velocities.size(), 4U);
  // FR turns fastest forward and FL backwards for forward + left + counter-clockwise.
  EXPECT_GT(obs.joint_velocities[1], 5.0);
  EXPECT_LT(obs.joint_velocities[0], -1.0);

  // Stop publishing: the node commands zero, the base comes to rest; then odometry and truth
  // describe the same stationary pose.
  ASSERT_TRUE(obs.spinUntil(
      [&] {
        const StateSample x = obs.latest();
        return x.command_state == C::COMMAND_TIMEOUT;
      },
      5s));
  obs.spinUntil([] { return false; }, 1500ms);
  const auto frames = rig.motionFrames();
  ASSERT_GT(frames.size(), 100U);
  const std::array<uint8_t, 8> expected{0x00, 0x96, 0x01, 0x2C, 0x00, 0xC8, 0x00, 0x00};
  std::size_t exact = 0;
  for (const auto& f : frames) {
    EXPECT_EQ(f.frame.can_dlc, 8);
    if (std::equal(expected.begin(), expected.end(), f.frame.data)) ++exact;
  }
  EXPECT_GT(exact, 100U);  // 50 Hz for > 2 s at the commanded speed (after the ramp)
  EXPECT_TRUE(isZero(frames.back().frame));

  const auto truth = lastTruePose(rig.emulator->output());
  ASSERT_TRUE(truth) << rig.emulator->output();
  ASSERT_TRUE(obs.odom.seen);
  const double travelled = std::hypot(truth->x, truth->y);
  ASSERT_GT(travelled, 0.5);
  EXPECT_LE(std::hypot(obs.odom.x - truth->x, obs.odom.y - truth->y), 0.01 * travelled)
      << "odom " << obs.odom.x << ", " << obs.odom.y << " truth " << truth->x << ", " << truth->y;
  EXPECT_NEAR(obs.odom.yaw, truth->yaw, 0.01);
  EXPECT_GT(obs.odom.cov_xx, 0.0);

  rig.base->signal(SIGTERM);
  EXPECT_EQ(rig.base->wait(10s), 0) << rig.base->output();
}

TEST(MecanumBaseProcess, KilledCmdVelPublisherGivesZeroWithinTimeoutPlus60ms) {
  Observer obs("mb_timeout");
  Rig rig("timeout");
  ChildProcess publisher(amrCli(), {"topic", "pub", "/cmd_vel", "geometry_msgs/msg/Twist",
                                    "{linear: {x: 0.2}}", "-r", "50"});
  ASSERT_TRUE(obs.spinUntil(
      [&] {
        const StateSample s = obs.latest();
        return s.command_state == C::COMMAND_ACTIVE && s.commanded_x > 0.19;
      },
      20s))
      << rig.base->output() << publisher.output();
  obs.states.clear();
  const int64_t killed_us = wallUs();
  const auto killed = Clock::now();
  publisher.signal(SIGKILL);
  ASSERT_TRUE(obs.spinUntil(
      [&] {
        const StateSample s = obs.latest();
        return !obs.states.empty() && s.command_state != C::COMMAND_ACTIVE && s.commanded_x == 0.0;
      },
      5s));
  const auto seen_ms = std::chrono::duration<double, std::milli>(obs.latest().at - killed).count();
  obs.spinUntil([] { return false; }, 300ms);
  // The wire: the first zero 0x111 after the kill, by the node's candump stamps.
  std::optional<int64_t> first_zero_us;
  for (const auto& f : rig.motionFrames()) {
    if (f.stamp_us >= killed_us && isZero(f.frame)) {
      first_zero_us = f.stamp_us;
      break;
    }
  }
  ASSERT_TRUE(first_zero_us) << rig.base->output();
  const double wire_ms = static_cast<double>(*first_zero_us - killed_us) / 1000.0;
  std::printf("publisher killed -> zero 0x111 on the wire: %.1f ms, seen on /base_state: %.1f ms\n",
              wire_ms, seen_ms);
  EXPECT_LE(wire_ms, 200.0 + 60.0);  // cmd_timeout_s (0.2) + 60 ms
  const auto state = obs.latest().command_state;
  EXPECT_TRUE(state == C::COMMAND_TIMEOUT || state == C::COMMAND_PUBLISHER_LOST) << +state;
  // Every command after the first zero is zero too.
  for (const auto& f : rig.motionFrames())
    if (f.stamp_us >= *first_zero_us) {
      EXPECT_TRUE(isZero(f.frame));
    }
}

TEST(MecanumBaseProcess, EmulatorEStopAndGarbageAreReportedAndZeroIsSent) {
  Observer obs("mb_estop");
  Rig rig("estop", {"--garbage-at", "1.0", "--garbage-count", "20", "--bus-off-at", "1.5",
                    "--estop-at", "2.5"});
  const auto cmd = twist(0.2, 0.0, 0.0);
  ASSERT_TRUE(obs.driveUntil(
      cmd,
      [&] {
        const StateSample s = obs.latest();
        return s.estop && s.command_state == C::COMMAND_ESTOP;
      },
      20s))
      << rig.base->output() << rig.emulator->output();
  EXPECT_EQ(obs.latest().commanded_x, 0.0);
  EXPECT_NE(obs.latest().text.find("e-stop"), std::string::npos) << obs.latest().text;
  const int64_t estop_seen_us = wallUs();
  // Keep commanding: the node must keep sending zero while the e-stop lasts.
  obs.driveUntil(
      cmd, [] { return false; }, 500ms);
  std::size_t after = 0;
  for (const auto& f : rig.motionFrames()) {
    if (f.stamp_us < estop_seen_us) continue;
    ++after;
    EXPECT_TRUE(isZero(f.frame));
  }
  EXPECT_GE(after, 15U);
  // The 20 malformed frames: unknown ids dropped by the receive filter, short ones by the
  // decoder; all counted, none of them changed the state.
  ASSERT_TRUE(obs.spinUntil(
      [&] {
        return obs.diag("rx_filtered") + obs.diag("rx_unknown_id") + obs.diag("rx_bad_length") >=
               20;
      },
      3s))
      << rig.emulator->output();
  EXPECT_EQ(obs.diag("rx_filtered") + obs.diag("rx_unknown_id") + obs.diag("rx_bad_length"), 20U);
  EXPECT_GE(obs.diag("rx_bad_length"), 1U);
  // The adapter's bus-off error frame is counted (frames after it show the bus recovered).
  EXPECT_EQ(obs.diag("bus_off"), 1U);
  EXPECT_TRUE(rig.emulator->waitForOutput("e-stop on", 1s));
}

TEST(MecanumBaseProcess, ErrorBitsRcOverrideAndSilentBaseAreReported) {
  Observer obs("mb_rc");
  Rig rig("rc", {"--error-at", "0.5", "--error-bits", "16", "--rc-at", "1.5", "--rc-for", "1.0",
                 "--silent-at", "3.5"});
  const auto cmd = twist(0.2, 0.0, 0.0);
  ASSERT_TRUE(obs.driveUntil(
      cmd,
      [&] {
        const StateSample s = obs.latest();
        return s.remote_control && s.command_state == C::COMMAND_REMOTE_CONTROL &&
               s.commanded_x == 0.0;
      },
      20s))
      << rig.base->output() << rig.emulator->output();
  EXPECT_EQ(obs.latest().error_bits, 16U);  // motor 2 communication (0x0010)
  EXPECT_NE(obs.latest().text.find("error bits 0x0010"), std::string::npos) << obs.latest().text;
  // The RC lets go: the node re-enables CAN mode and drives again.
  ASSERT_TRUE(obs.driveUntil(
      cmd,
      [&] {
        const StateSample s = obs.latest();
        return !s.remote_control && s.command_state == C::COMMAND_ACTIVE && s.commanded_x > 0.19;
      },
      5s))
      << rig.base->output() << rig.emulator->output();
  // Then the base falls silent.
  ASSERT_TRUE(obs.driveUntil(
      cmd,
      [&] {
        const StateSample s = obs.latest();
        return s.feedback_timeout && s.command_state == C::COMMAND_NO_FEEDBACK &&
               s.commanded_x == 0.0;
      },
      5s))
      << rig.base->output() << rig.emulator->output();
  EXPECT_NE(obs.latest().text.find("no feedback"), std::string::npos) << obs.latest().text;
}

amr::msg::BaseClearErrors clearRequest(uint8_t target) {
  amr::msg::BaseClearErrors r{};
  r.target = target;
  return r;
}

// NaN or inf in a /cmd_vel never reaches the CAN bus: rejected, counted with its reason, and the
// next valid command drives.
TEST(MecanumBaseProcess, NaNAndInfCmdVelAreRejectedCountedAndNeverSent) {
  Observer obs("mb_nan");
  Rig rig("nan", {}, {"diagnostics_period_s:=0.1"});
  ASSERT_TRUE(obs.spinUntil([&] { return obs.can_diag.count("commands_rejected") > 0; }, 10s))
      << rig.base->output();
  ASSERT_TRUE(obs.cmd_pub->waitForMatched(1, 5s));
  EXPECT_EQ(obs.can_diag["last_command_rejection"], "none");
  // One at a time: the base keeps the last command only.
  obs.cmd_pub->publish(twist(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  ASSERT_TRUE(obs.spinUntil([&] { return obs.diag("commands_rejected") == 1; }, 3s))
      << rig.base->output();
  EXPECT_EQ(obs.can_diag["last_command_rejection"], "linear.x is NaN");
  obs.cmd_pub->publish(twist(0.1, 0.0, -std::numeric_limits<double>::infinity()));
  ASSERT_TRUE(obs.spinUntil([&] { return obs.diag("commands_rejected") == 2; }, 3s))
      << rig.base->output();
  EXPECT_EQ(obs.can_diag["last_command_rejection"], "angular.z is -inf");
  for (const auto& r : rig.motionFrames())
    EXPECT_TRUE(isZero(r.frame)) << "a rejected command reached the bus";
  // A valid command still drives: 0.15 m/s forward is 00 96 on the wire.
  ASSERT_TRUE(obs.driveUntil(
      twist(0.15, 0.0, 0.0),
      [&] {
        for (const auto& r : rig.motionFrames())
          if (r.frame.data[0] == 0x00 && r.frame.data[1] == 0x96) return true;
        return false;
      },
      5s))
      << rig.base->output();
  EXPECT_EQ(obs.diag("commands_rejected"), 2U);
}

TEST(MecanumBaseProcess, ClearErrorsRequestSendsOne0x441PerRequestAndRejectsBadTargets) {
  using CE = amr::msg::BaseClearErrorsConstants;
  Observer obs("mb_clear");
  // Motor 1 and motor 2 communication errors (0x0008 | 0x0010) from the start.
  Rig rig("clear", {"--error-at", "0", "--error-bits", "24"}, {"diagnostics_period_s:=0.1"});
  ASSERT_TRUE(obs.spinUntil([&] { return obs.latest().error_bits == 24U; }, 10s))
      << rig.base->output() << rig.emulator->output();
  ASSERT_TRUE(obs.clear_pub->waitForMatched(1, 5s));
  EXPECT_TRUE(rig.framesWithId(0x441).empty());  // clear_errors_on_start is off

  obs.clear_pub->publish(clearRequest(CE::TARGET_MOTOR_2));
  ASSERT_TRUE(obs.spinUntil([&] { return obs.latest().error_bits == 8U; }, 2s))
      << rig.base->output();

  obs.clear_pub->publish(clearRequest(5));  // 0x441 has no code 5: rejected, nothing sent
  ASSERT_TRUE(obs.spinUntil([&] { return obs.diag("clear_requests_rejected") == 1; }, 2s))
      << rig.base->output();
  EXPECT_EQ(obs.can_diag["clear_last_rejected_target"], "5");
  EXPECT_EQ(obs.latest().error_bits, 8U);
  EXPECT_EQ(rig.base->wait(0ms), std::nullopt);  // still running

  // Back to back (usually within one 10 ms tick): each still gets its own frame.
  obs.clear_pub->publish(clearRequest(CE::TARGET_MOTOR_3));
  obs.clear_pub->publish(clearRequest(CE::TARGET_MOTOR_1));
  ASSERT_TRUE(obs.spinUntil([&] { return obs.latest().error_bits == 0U; }, 2s))
      << rig.base->output();
  EXPECT_EQ(obs.latest().text.find("error bits"), std::string::npos) << obs.latest().text;
  obs.clear_pub->publish(clearRequest(CE::TARGET_ALL));
  ASSERT_TRUE(obs.spinUntil([&] { return obs.diag("error_clears_sent") >= 4; }, 2s))
      << rig.base->output();
  EXPECT_EQ(obs.diag("error_clears_sent"), 4U);
  EXPECT_EQ(obs.diag("clear_requests"), 4U);
  EXPECT_EQ(obs.diag("clear_requests_rejected"), 1U);
  EXPECT_EQ(obs.latest().error_bits, 0U);

  // Exactly the accepted requests went over the wire, in order: 0x441 byte 0 = target.
  const auto clears = rig.framesWithId(0x441);
  const std::vector<uint8_t> expected{0x02, 0x03, 0x01, 0x00};
  ASSERT_EQ(clears.size(), expected.size());
  for (std::size_t i = 0; i < clears.size(); ++i) {
    const can_frame& f = clears[i].frame;
    EXPECT_EQ(f.can_dlc, 8);
    EXPECT_EQ(f.data[0], expected[i]) << i;
    EXPECT_TRUE(std::all_of(f.data + 1, f.data + 8, [](uint8_t b) { return b == 0; })) << i;
  }
}

TEST(MecanumBaseProcess, LinkDownIsReportedRetriedWithoutSpinningAndRecovers) {
  Observer obs("mb_link");
  const std::string socket = "/tmp/" + amr::test::unique("amr_scout_link") + ".sock";
  ::unlink(socket.c_str());
  ChildProcess base(baseExe(),
                    {"--name", amr::test::unique("mecanum_base"), "--param",
                     "can_interface:=unix:" + socket, "--param", "reconnect_max_s:=0.5"});
  ASSERT_TRUE(obs.spinUntil(
      [&] {
        const StateSample s = obs.latest();
        return s.command_state == C::COMMAND_LINK_DOWN && !s.can_link_up;
      },
      20s))
      << base.output();
  // No emulator for 2 s: the node retries with back-off and stays nearly idle.
  auto cpuTicks = [&] {
    std::ifstream stat("/proc/" + std::to_string(base.pid()) + "/stat");
    std::string line;
    std::getline(stat, line);
    std::istringstream fields(line.substr(line.rfind(')') + 2));
    std::string f;
    long ticks = 0;
    for (int i = 3; i <= 15 && fields >> f; ++i)
      if (i == 14 || i == 15) ticks += std::stol(f);
    return ticks;
  };
  const long before = cpuTicks();
  obs.spinUntil([] { return false; }, 2s);
  const double cpu_s = static_cast<double>(cpuTicks() - before) / ::sysconf(_SC_CLK_TCK);
  std::printf("CPU while the link was down: %.2f s in 2 s\n", cpu_s);
  EXPECT_LT(cpu_s, 0.5);  // far from a spinning loop (2 s)
  {
    ChildProcess emulator(amrCli(), {"emulate", "scout", "--socket", socket});
    ASSERT_TRUE(obs.driveUntil(
        twist(0.1, 0.0, 0.0),
        [&] {
          const StateSample s = obs.latest();
          return s.can_link_up && s.command_state == C::COMMAND_ACTIVE;
        },
        10s))
        << base.output();
    emulator.signal(SIGKILL);
    ASSERT_TRUE(obs.driveUntil(
        twist(0.1, 0.0, 0.0),
        [&] {
          const StateSample s = obs.latest();
          return s.command_state != 255 && !s.can_link_up;
        },
        5s))
        << base.output();
  }
  ::unlink(socket.c_str());
  ChildProcess emulator(amrCli(), {"emulate", "scout", "--socket", socket});
  EXPECT_TRUE(obs.driveUntil(
      twist(0.1, 0.0, 0.0),
      [&] {
        const StateSample s = obs.latest();
        return s.can_link_up && s.command_state == C::COMMAND_ACTIVE;
      },
      10s))
      << base.output();
  base.signal(SIGTERM);
  EXPECT_EQ(base.wait(10s), 0) << base.output();
  ::unlink(socket.c_str());
}

// Every signal that ends the base sends the zero command first (SIGHUP: the SSH terminal that
// started it was closed), and the node exits 0.
class MecanumBaseShutdown : public ::testing::TestWithParam<int> {};

TEST_P(MecanumBaseShutdown, SignalSendsZeroThenStopsAndTfCanBeSwitchedOff) {
  const int sig = GetParam();
  Observer obs("mb_shutdown");
  Rig rig("shutdown" + std::to_string(sig), {}, {"publish_tf:=false"});
  ASSERT_TRUE(obs.driveUntil(
      twist(0.2, 0.0, 0.0),
      [&] {
        const StateSample s = obs.latest();
        return s.command_state == C::COMMAND_ACTIVE && s.commanded_x > 0.19;
      },
      20s))
      << rig.base->output();
  ASSERT_TRUE(obs.spinUntil([&] { return obs.odom.seen; }, 2s));
  EXPECT_EQ(obs.odom_tf_count, 0U);  // publish_tf:=false
  rig.base->signal(sig);
  // Keep publishing: after shutdown nothing more may be sent whatever arrives.
  auto done = [&] { return rig.base->wait(0ms).has_value(); };
  obs.driveUntil(twist(0.2, 0.0, 0.0), done, 10s);
  ASSERT_EQ(rig.base->wait(1s), 0) << rig.base->output();
  const auto frames = rig.motionFrames();
  ASSERT_FALSE(frames.empty());
  EXPECT_TRUE(isZero(frames.back().frame));
  EXPECT_FALSE(isZero(frames[frames.size() - 2].frame));  // the zero is the shutdown's own
}

INSTANTIATE_TEST_SUITE_P(Signals, MecanumBaseShutdown,
                         ::testing::Values(SIGTERM, SIGINT, SIGHUP, SIGQUIT),
                         [](const ::testing::TestParamInfo<int>& test_info) {
                           return std::string(sigabbrev_np(test_info.param));
                         });

// The test is the base: frames whose low 11 bits are 0x211 but that are extended or remote are
// not the base's, so the receive filter drops (and counts) them instead of the codec ignoring
// them unseen.
TEST(MecanumBaseProcess, ExtendedAndRemoteFramesAreFilteredAndCounted) {
  Observer obs("mb_eff");
  const std::string socket = "/tmp/" + amr::test::unique("amr_scout_eff") + ".sock";
  auto server = amr::io::CanTransport::listenUnix(socket);
  ASSERT_TRUE(server) << server.error().message();
  ChildProcess base(baseExe(),
                    {"--name", amr::test::unique("mecanum_base"), "--param",
                     "can_interface:=unix:" + socket, "--param", "diagnostics_period_s:=0.1"});
  std::optional<amr::io::CanTransport> link;
  const auto end = Clock::now() + 20s;
  while (!link && Clock::now() < end) {
    auto accepted = server.value().accept(100);
    if (accepted.client) link = std::move(accepted.client);
  }
  ASSERT_TRUE(link) << base.output();
  can_frame f{};
  f.can_dlc = 8;
  f.data[0] = 1;  // e-stop, if it were a system state
  f.data[1] = 1;
  f.can_id = CAN_EFF_FLAG | 0x211;
  ASSERT_EQ(link->write(f), amr::io::IoStatus::Ok);
  f.can_id = CAN_RTR_FLAG | 0x211;
  ASSERT_EQ(link->write(f), amr::io::IoStatus::Ok);
  ASSERT_TRUE(obs.spinUntil([&] { return obs.diag("rx_filtered") >= 2; }, 10s)) << base.output();
  EXPECT_EQ(obs.diag("rx_filtered"), 2U);
  EXPECT_EQ(obs.diag("rx_unknown_id"), 0U);
  EXPECT_FALSE(obs.latest().estop);
  base.signal(SIGTERM);
  EXPECT_EQ(base.wait(10s), 0) << base.output();
}

TEST(MecanumBaseProcess, BadParametersExitWithCode2) {
  amr::test::useOwnDomain();
  for (const std::string p :
       {"cmd_timeout_s:=0.0", "limits.max_vx_mps:=9.0", "odometry_source:=gps", "no_such_key:=1"}) {
    const auto r = amr::test::runCommand(baseExe(), {"--param", p});
    EXPECT_EQ(r.code, 2) << p << ": " << r.output;
  }
}

}  // namespace
