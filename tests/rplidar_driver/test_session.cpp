// The RPLIDAR session against the emulator core, in simulated time (no I/O, no clock).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "amr/protocols/rplidar_emulator.hpp"
#include "amr/rplidar_driver/session.hpp"

using namespace amr::rplidar_driver;
using amr::protocols::RplidarEmulator;
using amr::protocols::RplidarEmulatorParams;
using amr::protocols::RplidarFaults;
using amr::protocols::Time;
namespace rp = amr::protocols::rplidar;

namespace {

constexpr double kPi = std::numbers::pi;

// Sensor at (0.5, -0.3) in a 5 m x 3.6 m rectangular room centred on the origin, with a doorway
// (no return) between 2.0 and 2.2 rad.
double room(double a) {
  if (a > 2.0 && a < 2.2) return 0.0;
  const double px = 0.5, py = -0.3, hx = 2.5, hy = 1.8;
  const double dx = std::cos(a), dy = std::sin(a);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (hx - px) / dx);
  if (dx < -1e-12) t = std::min(t, (-hx - px) / dx);
  if (dy > 1e-12) t = std::min(t, (hy - py) / dy);
  if (dy < -1e-12) t = std::min(t, (-hy - py) / dy);
  return t;
}

// Emulator and session joined by a simulated serial line, stepped every 5 ms.
struct Rig {
  explicit Rig(RplidarEmulatorParams p = {}, SessionParams s = {})
      : emu(p, room), session(s), emu_params(p) {}

  RplidarEmulator emu;
  Session session;
  RplidarEmulatorParams emu_params;
  Time now{0};
  bool link_up = false;
  bool silent = false;  // device output lost (cable broken, device hung)
  std::optional<Time> scan_written_at;
  std::vector<std::string> closes;
  std::vector<rp::LaserScanData> scans;
  std::vector<Event> events;
  std::vector<uint8_t> written;

  void open() {
    link_up = true;
    session.start(now);
    drain();
  }
  void drain() {
    for (Command& c : session.takeCommands()) {
      switch (c.kind) {
        case Command::Kind::Write:
          if (c.bytes == rp::encodeScan()) scan_written_at = now;
          written.insert(written.end(), c.bytes.begin(), c.bytes.end());
          if (link_up) emu.receive(c.bytes);
          break;
        case Command::Kind::FlushInput:
          break;  // nothing is buffered between steps
        case Command::Kind::Motor:
          emu.setMotor(c.motor_on);
          break;
        case Command::Kind::Close:
          closes.push_back(c.reason);
          link_up = false;
          break;
      }
    }
    for (auto& s : session.takeScans())
      scans.push_back(std::move(s));
    for (auto& e : session.takeEvents())
      events.push_back(std::move(e));
  }
  void run(double seconds) {
    const Time end = now + amr::protocols::fromSeconds(seconds);
    while (now < end) {
      now += std::chrono::milliseconds(5);
      const auto bytes = emu.update(now);
      if (link_up && !silent) session.receive(bytes, now);
      session.update(now);
      drain();
    }
  }
  bool logged(const std::string& text) const {
    return std::any_of(events.begin(), events.end(),
                       [&](const Event& e) { return e.text.find(text) != std::string::npos; });
  }
};

// Every ray within 1 cm of the room (no return = +inf), angles from angle_min + i * increment.
void expectRoom(const rp::LaserScanData& scan) {
  std::size_t checked = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    // Rays run clockwise from angle_min and may pass -pi: compare in [-pi, pi].
    const double a = std::remainder(
        scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad, 2.0 * kPi);
    if (std::abs(a - 2.0) < 0.02 || std::abs(a - 2.2) < 0.02) continue;  // doorway edges
    const double truth = room(a);
    if (truth <= 0.0) {
      EXPECT_TRUE(std::isinf(scan.ranges_m[i])) << "ray " << i;
    } else {
      EXPECT_NEAR(scan.ranges_m[i], truth, 0.01) << "ray " << i << " angle " << a;
      ++checked;
    }
  }
  EXPECT_GT(checked, scan.ranges_m.size() * 9 / 10);
}

}  // namespace

TEST(RplidarSession, StartUpSequenceThenScansOfTheRoom) {
  RplidarEmulatorParams p;
  p.info.serial = {0x10, 0x32, 0x54, 0x76};
  p.sample_rate_info = {500, 250};
  Rig rig(p);
  rig.open();
  rig.run(3.0);

  // STOP, GET_HEALTH, GET_INFO, GET_SAMPLERATE, SCAN, in that order.
  std::vector<uint8_t> expected;
  for (const auto& r : {rp::encodeStop(), rp::encodeGetHealth(), rp::encodeGetInfo(),
                        rp::encodeGetSampleRate(), rp::encodeScan()}) {
    expected.insert(expected.end(), r.begin(), r.end());
  }
  EXPECT_EQ(rig.written, expected);
  EXPECT_TRUE(rig.emu.motorSpinning());
  EXPECT_EQ(rig.session.state(), State::Scanning);
  const Status& st = rig.session.status();
  ASSERT_TRUE(st.info);
  EXPECT_EQ(*st.info, p.info);
  ASSERT_TRUE(st.sample_rate);
  EXPECT_EQ(*st.sample_rate, p.sample_rate_info);
  EXPECT_TRUE(rig.logged("device A1M8 (model 0x18), firmware 1.29, hardware 7, serial 10325476"));
  EXPECT_EQ(st.level, Level::Ok);

  // ~2.3 s of scanning at 5.5 Hz (after 0.1 s settle + 0.5 s spin-up).
  ASSERT_GE(rig.scans.size(), 11U);
  ASSERT_TRUE(rig.scan_written_at);
  const double rev_s = static_cast<double>(rig.emu.samplesPerRevolution()) / p.sample_rate_hz;
  double max_stamp_error_s = 0.0;
  for (std::size_t k = 0; k < rig.scans.size(); ++k) {
    const auto& scan = rig.scans[k];
    SCOPED_TRACE("scan " + std::to_string(k));
    ASSERT_EQ(scan.ranges_m.size(), rig.emu.samplesPerRevolution());
    EXPECT_EQ(scan.intensities.size(), scan.ranges_m.size());
    EXPECT_NEAR(scan.angle_increment_rad, -2.0 * kPi / 364.0, 1e-4);  // clockwise sweep
    // samples x the device's sample duration (GET_SAMPLERATE)
    EXPECT_NEAR(scan.scan_time_s, 364 * 500e-6, 1e-9);
    EXPECT_NEAR(scan.time_increment_s, 500e-6, 1e-12);
    EXPECT_EQ(scan.range_min_m, 0.15);
    EXPECT_EQ(scan.range_max_m, 12.0);
    expectRoom(scan);
    // Stamp: when the device measured the revolution's first sample. The emulator starts its
    // sample clock at its first update after the SCAN request, one 5 ms step after it was sent.
    const double truth_s =
        amr::protocols::toSeconds(*rig.scan_written_at) + 0.005 + static_cast<double>(k) * rev_s;
    EXPECT_NEAR(amr::protocols::toSeconds(amr::protocols::Time(scan.stamp_ns)), truth_s, 0.002);
    max_stamp_error_s = std::max(
        max_stamp_error_s,
        std::abs(amr::protocols::toSeconds(amr::protocols::Time(scan.stamp_ns)) - truth_s));
  }
  std::cout << "stamp error vs the emulator's first-sample time: max " << max_stamp_error_s * 1e3
            << " ms over " << rig.scans.size() << " scans (bytes read in 5 ms steps)\n";
  EXPECT_NEAR(st.scan_rate_hz, 5.5, 0.2);
  EXPECT_EQ(st.counters.dropped_bytes, 0U);
  EXPECT_EQ(st.counters.revolutions_dropped, 0U);
}

TEST(RplidarSession, FixedBinsInSweepOrderFromX) {
  SessionParams s;
  s.conversion.bins = 360;
  RplidarEmulatorParams p;
  p.sample_rate_hz = 1980.0;  // 360 samples per revolution: one on every bin centre
  Rig rig(p, s);
  rig.open();
  rig.run(1.5);
  ASSERT_FALSE(rig.scans.empty());
  const auto& scan = rig.scans.back();
  ASSERT_EQ(scan.ranges_m.size(), 360U);
  // Bin 0 at device 0 degrees (+x), then clockwise like the sweep: bin k at -k degrees.
  EXPECT_NEAR(scan.angle_min_rad, 0.0, 1e-9);
  EXPECT_NEAR(scan.angle_increment_rad, -kPi / 180.0, 1e-12);
  EXPECT_NEAR(scan.angle_max_rad, -359.0 * kPi / 180.0, 1e-9);
  EXPECT_NEAR(scan.time_increment_s, scan.scan_time_s / 360.0, 1e-12);
  expectRoom(scan);
  // +x wall is 2.0 m away, +y wall (ROS +90 = -270 degrees) 2.1 m, -y wall 1.5 m.
  EXPECT_NEAR(scan.ranges_m[0], 2.0, 0.01);
  EXPECT_NEAR(scan.ranges_m[270], 2.1, 0.01);
  EXPECT_NEAR(scan.ranges_m[90], 1.5, 0.01);
}

TEST(RplidarSession, TenPercentGarbageLosesOnlyAffectedRevolutions) {
  RplidarEmulatorParams p;
  p.baud_rate = 0;  // the extra bytes would not fit the line otherwise
  Rig rig(p);
  RplidarFaults faults;
  faults.revolution_fault_probability = 0.3;
  faults.garbage_probability = 0.5;
  faults.max_garbage_burst = 6;
  faults.truncate_probability = 0.01;
  rig.emu.setFaults(faults, 7);
  rig.open();
  rig.run(10.0);
  const auto& es = rig.emu.stats();
  const double fraction =
      static_cast<double>(es.garbage_bytes) / static_cast<double>(es.garbage_bytes + es.node_bytes);
  EXPECT_GT(fraction, 0.08);
  EXPECT_LT(fraction, 0.14);
  const Status& st = rig.session.status();
  EXPECT_GT(st.counters.dropped_bytes, 0U);
  EXPECT_GT(st.counters.revolutions_dropped, 0U);
  // Every revolution the emulator finished and did not fault is published.
  const uint64_t finished = es.revolutions_started - 1;
  EXPECT_GE(rig.scans.size() + es.revolutions_faulted, finished)
      << "scans " << rig.scans.size() << " faulted " << es.revolutions_faulted;
  for (const auto& scan : rig.scans) {
    ASSERT_EQ(scan.ranges_m.size(), rig.emu.samplesPerRevolution());
    expectRoom(scan);
  }
  EXPECT_TRUE(rig.closes.empty());
}

TEST(RplidarSession, SilentDeviceClosesAfterDataTimeoutAndReconnectResumes) {
  Rig rig;
  rig.open();
  rig.run(1.5);
  const std::size_t before = rig.scans.size();
  ASSERT_GT(before, 3U);
  rig.silent = true;
  rig.run(1.5);
  ASSERT_EQ(rig.closes.size(), 1U);
  EXPECT_EQ(rig.closes[0], "no scan data for 1 s");
  EXPECT_EQ(rig.session.state(), State::Closed);
  EXPECT_EQ(rig.session.status().level, Level::Error);
  EXPECT_EQ(rig.session.status().counters.link_faults, 1U);

  // The node reopens after its back-off: a new session start on the same object.
  rig.silent = false;
  rig.open();
  rig.run(2.0);
  EXPECT_EQ(rig.session.state(), State::Scanning);
  EXPECT_GT(rig.scans.size(), before + 5);
  EXPECT_EQ(rig.session.status().level, Level::Ok);
  for (std::size_t k = before; k < rig.scans.size(); ++k)
    expectRoom(rig.scans[k]);
}

TEST(RplidarSession, LinkLossReportedThenResumes) {
  Rig rig;
  rig.open();
  rig.run(1.5);
  const std::size_t before = rig.scans.size();
  rig.link_up = false;
  rig.session.linkClosed(rig.now, "read error: Input/output error");
  EXPECT_EQ(rig.session.status().level, Level::Error);
  EXPECT_EQ(rig.session.status().message, "read error: Input/output error");
  rig.run(0.5);
  EXPECT_EQ(rig.scans.size(), before);
  // A replugged device has rebooted: a fresh emulator behind the same session.
  RplidarEmulator fresh({}, room);
  std::swap(rig.emu, fresh);
  rig.open();
  rig.run(1.5);
  EXPECT_GT(rig.scans.size(), before + 3);
  EXPECT_EQ(rig.session.status().counters.sessions, 2U);
}

TEST(RplidarSession, HealthErrorResetsRetriesThenFailsClearly) {
  RplidarEmulatorParams p;
  p.reset_clears_error = false;  // a real fault: RESET does not help
  Rig rig(p);
  rig.emu.setHealth({rp::HealthStatus::Error, 0x0123});
  rig.open();
  rig.run(3.0);
  ASSERT_EQ(rig.closes.size(), 1U);
  EXPECT_EQ(rig.closes[0],
            "device health error (protection stop), code 0x0123, still after 1 RESET(s)");
  EXPECT_EQ(rig.session.status().counters.resets, 1U);
  EXPECT_EQ(rig.session.status().level, Level::Error);
  EXPECT_TRUE(rig.logged("RESET (1/1)"));
  // STOP, GET_HEALTH, RESET, GET_HEALTH; never a scan or the motor.
  std::vector<uint8_t> expected;
  for (const auto& r :
       {rp::encodeStop(), rp::encodeGetHealth(), rp::encodeReset(), rp::encodeGetHealth()}) {
    expected.insert(expected.end(), r.begin(), r.end());
  }
  EXPECT_EQ(rig.written, expected);
  EXPECT_FALSE(rig.emu.motorSpinning());
  EXPECT_TRUE(rig.scans.empty());
}

TEST(RplidarSession, HealthErrorClearedByResetThenScans) {
  Rig rig;  // the emulator's RESET leaves protection stop
  rig.emu.setHealth({rp::HealthStatus::Error, 0x0001});
  rig.open();
  rig.run(3.0);
  EXPECT_TRUE(rig.closes.empty());
  EXPECT_EQ(rig.session.status().counters.resets, 1U);
  EXPECT_EQ(rig.session.state(), State::Scanning);
  EXPECT_GT(rig.scans.size(), 5U);
}

TEST(RplidarSession, OldFirmwareSkipsSampleRateAndStaleBytesAreSkipped) {
  RplidarEmulatorParams p;
  p.info.firmware_minor = 10;  // 1.10 < 1.17
  Rig rig(p);
  rig.open();
  while (rig.session.state() != State::Health)
    rig.run(0.005);
  // GET_HEALTH is out: bytes of an old stream or a boot banner arrive before the reply.
  const std::vector<uint8_t> junk{0x3E, 0x01, 0x02, 0xA5, 0x00, 0x17};
  rig.session.receive(junk, rig.now);
  rig.run(2.0);
  EXPECT_EQ(rig.session.state(), State::Scanning);
  EXPECT_FALSE(rig.session.status().sample_rate);
  EXPECT_TRUE(rig.logged("firmware < 1.17"));
  EXPECT_EQ(rig.session.status().counters.response_bytes_skipped, junk.size());
  ASSERT_GT(rig.scans.size(), 3U);
  EXPECT_NEAR(rig.scans.back().scan_time_s, 364 * 476e-6, 1e-9);  // the SDK's legacy figure
}

TEST(RplidarSession, NoReplyRetriesThenCloses) {
  Rig rig;
  rig.silent = true;
  rig.open();
  rig.run(3.0);
  ASSERT_EQ(rig.closes.size(), 1U);
  EXPECT_EQ(rig.closes[0], "no reply to GET_HEALTH within 0.5 s (3 tries)");
  EXPECT_EQ(rig.session.status().counters.request_timeouts, 3U);  // 1 + 2 retries
}

TEST(RplidarSession, ShutdownStopsAndTurnsTheMotorOff) {
  Rig rig;
  rig.open();
  rig.run(1.5);
  ASSERT_TRUE(rig.emu.scanning());
  rig.session.shutdown();
  rig.drain();
  EXPECT_FALSE(rig.emu.scanning());
  EXPECT_FALSE(rig.emu.motorSpinning());
  EXPECT_EQ(rig.session.state(), State::Closed);
}

TEST(RplidarSession, ParamsValidate) {
  EXPECT_TRUE(SessionParams{}.validate().empty());
  SessionParams s;
  s.data_timeout_s = 0.0;
  s.max_resets = -1;
  s.conversion.range_max_m = 0.1;
  const auto errors = s.validate();
  EXPECT_EQ(errors.size(), 3U);
  EXPECT_THROW(Session{s}, std::invalid_argument);
}
