// amr_rplidar and `amr emulate rplidar` as processes joined by a pty link; the test subscribes
// over DDS (own domain). Same checks as tests/rplidar_driver, across processes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <regex>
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

std::string amrCli() {
  return amr::test::binDir() + "/amr";
}
std::string driver() {
  return amr::test::binDir() + "/amr_rplidar";
}

// The emulator's default room: 5 m x 3.6 m, sensor at (0.5, -0.3).
double room(double a) {
  const double px = 0.5, py = -0.3, hx = 2.5, hy = 1.8;
  const double dx = std::cos(a), dy = std::sin(a);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (hx - px) / dx);
  if (dx < -1e-12) t = std::min(t, (-hx - px) / dx);
  if (dy > 1e-12) t = std::min(t, (hy - py) / dy);
  if (dy < -1e-12) t = std::min(t, (-hy - py) / dy);
  return t;
}

struct ScanCopy {
  std::string frame_id;
  int64_t stamp_ns = 0;
  int64_t received_ns = 0;
  float angle_min = 0, angle_increment = 0, scan_time = 0, time_increment = 0;
  float range_min = 0, range_max = 0;
  std::vector<float> ranges;
  std::vector<float> intensities;
};

using DiagCopy = amr::test::DiagnosticCopy;

// A DDS node in the test: collects scans and the driver's last /diagnostics status.
class Listener {
 public:
  explicit Listener(const std::string& topic) {
    amr::NodeOptions o;
    o.name = amr::test::unique("rplidar_listener");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node_ = std::make_unique<amr::Node>(o);
    scan_sub_ = node_->createSubscription<amr::msg::LaserScan>(
        topic, amr::topics::kScanFront.qos.reader,
        [this](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) {
          ScanCopy c;
          c.frame_id = std::string(amr::dds::view(s.header.frame_id));
          c.stamp_ns = amr::toNanoseconds(s.header.stamp);
          c.received_ns = node_->nowNs();
          c.angle_min = s.angle_min;
          c.angle_increment = s.angle_increment;
          c.scan_time = s.scan_time;
          c.time_increment = s.time_increment;
          c.range_min = s.range_min;
          c.range_max = s.range_max;
          const auto r = amr::dds::view(s.ranges);
          const auto q = amr::dds::view(s.intensities);
          c.ranges.assign(r.begin(), r.end());
          c.intensities.assign(q.begin(), q.end());
          scans.push_back(std::move(c));
        });
    diag_sub_ = node_->createSubscription<amr::msg::DiagnosticArray>(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          amr::test::forEachStatus(a, "", [this](const std::string& name, DiagCopy d) {
            if (name.find("rplidar") != std::string::npos) diags.push_back(std::move(d));
          });
        });
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    return amr::test::spinUntil(*node_, done, timeout, {}, std::chrono::milliseconds(20));
  }
  void spinFor(std::chrono::milliseconds d) {
    spinUntil([] { return false; }, d);
  }
  int64_t nowNs() const { return node_->nowNs(); }

  std::vector<ScanCopy> scans;
  std::vector<DiagCopy> diags;

 private:
  std::unique_ptr<amr::Node> node_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::LaserScan>> scan_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub_;
};

std::string linkPath(const std::string& tag) {
  return "/tmp/" + amr::test::unique("amr_rplidar_" + tag);
}

std::unique_ptr<ChildProcess> startEmulator(const std::string& link,
                                            std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"emulate", "rplidar", "--link", link, "--report", "0.2"};
  args.insert(args.end(), extra.begin(), extra.end());
  auto p = std::make_unique<ChildProcess>(amrCli(), args);
  EXPECT_TRUE(p->waitForOutput("ready", 5s)) << p->output();
  return p;
}

std::unique_ptr<ChildProcess> startDriver(const std::string& link,
                                          std::vector<std::string> extra = {}) {
  std::vector<std::string> args{
      "--param", "device:=" + link,  "--param", "retry_initial_s:=0.2",
      "--param", "retry_max_s:=0.5", "--param", "diagnostics_period_s:=0.2"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<ChildProcess>(driver(), args);
}

// Every ray within 1 cm of the room, angles from angle_min + i * increment (CCW from +x).
void expectRoom(const ScanCopy& scan) {
  ASSERT_EQ(scan.ranges.size(), 364U);  // 2000 samples/s at 5.5 Hz
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    EXPECT_NEAR(scan.ranges[i], room(a), 0.01) << "ray " << i << " angle " << a;
  }
}

// Last value of `key=NUMBER` in the emulator's output.
uint64_t lastReported(const std::string& output, const std::string& key) {
  const std::regex re(key + "=([0-9]+)");
  uint64_t v = 0;
  for (auto it = std::sregex_iterator(output.begin(), output.end(), re);
       it != std::sregex_iterator(); ++it) {
    v = std::stoull((*it)[1].str());
  }
  return v;
}

}  // namespace

TEST(RplidarNode, ScansOfTheEmulatedRoomThenStopOnShutdown) {
  const std::string link = linkPath("room");
  Listener listener("scan_front");
  auto emu = startEmulator(link);
  auto drv = startDriver(link);
  ASSERT_TRUE(listener.spinUntil([&] { return listener.scans.size() >= 6; }, 8s)) << drv->output();
  for (const auto& scan : listener.scans) {
    EXPECT_EQ(scan.frame_id, "lidar_front");
    EXPECT_NEAR(scan.angle_increment, -2.0 * std::numbers::pi / 364.0, 1e-4);  // clockwise
    // From the device's sample duration (GET_SAMPLERATE: 500 us) x 364 samples.
    EXPECT_NEAR(scan.scan_time, 364.0 / 2000.0, 1e-6);
    EXPECT_NEAR(scan.time_increment, 1.0 / 2000.0, 1e-8);
    EXPECT_FLOAT_EQ(scan.range_min, 0.15F);
    EXPECT_FLOAT_EQ(scan.range_max, 12.0F);
    EXPECT_EQ(scan.intensities.size(), scan.ranges.size());
    expectRoom(scan);
    // Stamped at the revolution's first sample: a scan is published when the revolution ends,
    // about one scan time after its stamp (plus delivery).
    const double age_s = 1e-9 * static_cast<double>(scan.received_ns - scan.stamp_ns);
    EXPECT_GT(age_s, 0.15);
    EXPECT_LT(age_s, 1.0);
  }
  ASSERT_TRUE(listener.spinUntil(
      [&] { return !listener.diags.empty() && listener.diags.back().level == 0; }, 3s));
  const DiagCopy& d = listener.diags.back();
  EXPECT_EQ(d.message, "scanning");
  EXPECT_EQ(d.values.at("model"), "A1M8");
  EXPECT_EQ(d.values.at("firmware"), "1.29");
  EXPECT_EQ(d.values.at("dropped_bytes"), "0");
  EXPECT_NE(drv->output().find("device A1M8 (model 0x18), firmware 1.29, hardware 7"),
            std::string::npos);

  // SIGTERM: the driver sends STOP before it exits; the emulator stops streaming.
  drv->signal(SIGTERM);
  EXPECT_EQ(drv->wait(5s), 0) << drv->output();
  EXPECT_TRUE(emu->waitForOutput("scanning=0 requests=6", 3s)) << emu->output();
}

TEST(RplidarNode, TenPercentGarbageLosesOnlyAffectedRevolutions) {
  const std::string link = linkPath("garbage");
  Listener listener("scan_front");
  auto emu = startEmulator(link, {"--garbage-percent", "10", "--fault-revolutions", "0.5",
                                  "--truncate-percent", "1", "--seed", "3"});
  auto drv = startDriver(link);
  ASSERT_TRUE(listener.spinUntil([&] { return listener.scans.size() >= 3; }, 8s)) << drv->output();
  listener.spinFor(4s);
  emu->signal(SIGTERM);  // the driver loses the link and keeps its counters
  ASSERT_EQ(emu->wait(5s), 0);
  const std::string out = emu->output();
  const uint64_t revolutions = lastReported(out, "revolutions");
  const uint64_t faulted = lastReported(out, "faulted");
  const uint64_t garbage = lastReported(out, "garbage_bytes");
  const uint64_t node_bytes = lastReported(out, "node_bytes");
  const double fraction = static_cast<double>(garbage) / static_cast<double>(garbage + node_bytes);
  // 10% on average; over ~30 revolutions the share of faulted ones varies.
  std::cout << "garbage share " << fraction << ", revolutions " << revolutions << ", faulted "
            << faulted << "\n";
  EXPECT_GT(fraction, 0.06);
  EXPECT_LT(fraction, 0.15);
  ASSERT_TRUE(listener.spinUntil(
      [&] { return !listener.diags.empty() && listener.diags.back().level == 2; }, 4s));
  const DiagCopy& d = listener.diags.back();
  const uint64_t scans = std::stoull(d.values.at("scans"));
  EXPECT_GT(std::stoull(d.values.at("dropped_bytes")), 0U);
  // All finished revolutions minus the faulted ones; the last one was cut by the exit.
  EXPECT_GE(scans + faulted + 1, revolutions - 1)
      << "scans " << scans << " revolutions " << revolutions << " faulted " << faulted;
  // Sensor QoS is best effort, but on loopback nothing should be lost.
  EXPECT_GE(listener.scans.size() + 2, scans);
  for (const auto& scan : listener.scans)
    expectRoom(scan);
}

TEST(RplidarNode, DisconnectThenReconnectResumesInTheSameProcess) {
  const std::string link = linkPath("unplug");
  Listener listener("scan_front");
  auto emu = startEmulator(link, {"--disconnect-at", "2.5", "--disconnect-for", "1.0"});
  auto drv = startDriver(link);
  ASSERT_TRUE(listener.spinUntil([&] { return listener.scans.size() >= 3; }, 8s)) << drv->output();
  ASSERT_TRUE(emu->waitForOutput("disconnected", 5s));
  // Reported on /diagnostics while the device is away.
  ASSERT_TRUE(listener.spinUntil(
      [&] { return !listener.diags.empty() && listener.diags.back().level == 2; }, 3s))
      << drv->output();
  const std::size_t before = listener.scans.size();
  ASSERT_TRUE(emu->waitForOutput("reconnected", 5s));
  ASSERT_TRUE(listener.spinUntil([&] { return listener.scans.size() >= before + 5; }, 8s))
      << drv->output();
  EXPECT_FALSE(drv->wait(0ms).has_value());  // still the same process
  ASSERT_TRUE(listener.spinUntil(
      [&] { return !listener.diags.empty() && listener.diags.back().level == 0; }, 3s));
  // At least the first and the reconnected one (a loaded machine may need more tries).
  EXPECT_GE(std::stoi(listener.diags.back().values.at("sessions")), 2);
  for (std::size_t k = before; k < listener.scans.size(); ++k)
    expectRoom(listener.scans[k]);
}

TEST(RplidarNode, NoDataForOneSecondIsReportedThenResumes) {
  const std::string link = linkPath("silent");
  Listener listener("scan_front");
  auto emu = startEmulator(link, {"--silent-at", "2.0", "--silent-for", "1.5"});
  auto drv = startDriver(link);
  ASSERT_TRUE(listener.spinUntil([&] { return listener.scans.size() >= 3; }, 8s)) << drv->output();
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        return !listener.diags.empty() && listener.diags.back().message == "no scan data for 1 s";
      },
      5s))
      << drv->output();
  EXPECT_EQ(listener.diags.back().level, 2);
  const std::size_t before = listener.scans.size();
  ASSERT_TRUE(listener.spinUntil([&] { return listener.scans.size() >= before + 5; }, 10s))
      << drv->output();
  EXPECT_FALSE(drv->wait(0ms).has_value());
  for (std::size_t k = before; k < listener.scans.size(); ++k)
    expectRoom(listener.scans[k]);
}

TEST(RplidarNode, HealthErrorResetRetryThenClearFailure) {
  const std::string link = linkPath("health");
  Listener listener("scan_front");
  auto emu = startEmulator(link, {"--health-error", "291", "--health-error-persistent"});
  auto drv = startDriver(link);
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        return !listener.diags.empty() && listener.diags.back().level == 2 &&
               listener.diags.back().values.at("resets") != "0";
      },
      8s))
      << drv->output();
  EXPECT_EQ(listener.diags.back().message,
            "device health error (protection stop), code 0x0123, still after 1 RESET(s)");
  EXPECT_NE(drv->output().find("RESET (1/1)"), std::string::npos) << drv->output();
  EXPECT_TRUE(listener.scans.empty());
  EXPECT_FALSE(drv->wait(0ms).has_value());  // keeps retrying with back-off, no crash
}

TEST(RplidarNode, MissingDeviceIsReportedAndRetried) {
  const std::string link = linkPath("absent");
  Listener listener("scan_rear");
  auto drv = startDriver(link, {"--param", "topic:=scan_rear", "--param", "frame_id:=lidar_rear"});
  ASSERT_TRUE(listener.spinUntil([&] { return !listener.diags.empty(); }, 5s)) << drv->output();
  EXPECT_EQ(listener.diags.back().level, 2);
  EXPECT_NE(listener.diags.back().message.find("No such file"), std::string::npos)
      << listener.diags.back().message;
  // The device appears later: scans follow without a restart.
  auto emu = startEmulator(link);
  ASSERT_TRUE(listener.spinUntil([&] { return listener.scans.size() >= 2; }, 8s)) << drv->output();
  EXPECT_EQ(listener.scans.back().frame_id, "lidar_rear");
}

TEST(RplidarNode, BadParameterExitsWithUsageError) {
  const auto r = amr::test::runCommand(driver(), {"--param", "data_timeout_s:=0"});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("data_timeout_s"), std::string::npos) << r.output;
}

TEST(RplidarNode, ShippedParameterFilesLoad) {
  for (const std::string position : {"front", "rear"}) {
    SCOPED_TRACE(position);
    const std::string file =
        amr::test::sourceDir() + "/config/params/rplidar_" + position + ".yaml";
    ChildProcess drv(driver(), {"--name", "rplidar_" + position, "--params-file", file, "--param",
                                "device:=" + linkPath("none_" + position)});
    EXPECT_TRUE(drv.waitForOutput("-> /scan_" + position + " (frame lidar_" + position + ")", 5s))
        << drv.output();
    drv.signal(SIGTERM);
    EXPECT_EQ(drv.wait(5s), 0) << drv.output();
  }
}
