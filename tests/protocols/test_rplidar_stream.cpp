#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>

#include "amr/protocols/laser_scan.hpp"
#include "amr/protocols/rplidar_emulator.hpp"
#include "amr/protocols/scan_stream_parser.hpp"

using namespace amr::protocols;
using namespace amr::protocols::rplidar;

namespace {

// Sensor at (0.7, -0.4) in a 6 m x 6 m square room centred on the origin, with an open door
// (no return) between 1.0 and 1.2 rad.
double squareRoom(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  if (a > 1.0 && a < 1.2) return 0.0;
  const double px = 0.7, py = -0.4, half = 3.0;
  const double dx = std::cos(a), dy = std::sin(a);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (half - px) / dx);
  if (dx < -1e-12) t = std::min(t, (-half - px) / dx);
  if (dy > 1e-12) t = std::min(t, (half - py) / dy);
  if (dy < -1e-12) t = std::min(t, (-half - py) / dy);
  return t;
}

struct Chunk {
  Time t;
  std::vector<uint8_t> bytes;
};

// Starts a scan and records `seconds` of device output in `step` increments (from t = 0).
std::vector<Chunk> record(RplidarEmulator& emu, double seconds,
                          Time step = std::chrono::milliseconds(10)) {
  const auto scan = encodeScan();
  emu.receive(scan);
  emu.setMotor(true);
  std::vector<Chunk> chunks;
  const auto steps = static_cast<int64_t>(fromSeconds(seconds) / step);
  for (int64_t i = 0; i <= steps; ++i) {
    const Time t = step * i;
    chunks.push_back({t, emu.update(t)});
  }
  return chunks;
}

// Ray i's angle, folded into [-pi, pi] (rays run clockwise from angle_min and may pass -pi).
double rayAngle(const LaserScanData& scan, std::size_t i) {
  return std::remainder(scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad,
                        2.0 * std::numbers::pi);
}

std::vector<Revolution> parseAll(ScanStreamParser& parser, const std::vector<Chunk>& chunks,
                                 bool byte_by_byte) {
  std::vector<Revolution> out;
  for (const auto& c : chunks) {
    if (byte_by_byte) {
      for (uint8_t b : c.bytes) {
        auto r = parser.feed(std::span<const uint8_t>(&b, 1), c.t);
        out.insert(out.end(), r.begin(), r.end());
      }
    } else {
      auto r = parser.feed(c.bytes, c.t);
      out.insert(out.end(), r.begin(), r.end());
    }
  }
  return out;
}

// Every sample matches the geometry within 1 cm (no-return where the geometry has none).
void expectMatchesGeometry(const Revolution& rev) {
  for (const Sample& s : rev.samples) {
    const double truth = squareRoom(deviceToRosAngle(s.angle_deg, false, 0.0));
    if (truth <= 0.0) {
      EXPECT_EQ(s.distance_m, 0.0) << "angle " << s.angle_deg;
    } else {
      EXPECT_NEAR(s.distance_m, truth, 0.01) << "angle " << s.angle_deg;
    }
  }
}

std::vector<uint8_t> takeResponse(RplidarEmulator& emu, Time t) {
  return emu.update(t);
}

}  // namespace

TEST(RplidarEmulator, InfoHealthSampleRateResponses) {
  RplidarEmulatorParams p;
  p.info.serial[0] = 0x42;
  p.sample_rate_info = {476, 238};
  RplidarEmulator emu(p, squareRoom);
  emu.update(Time{0});
  emu.receive(encodeGetInfo());
  auto bytes = takeResponse(emu, std::chrono::milliseconds(100));
  ASSERT_EQ(bytes.size(), kDescriptorSize + kDevInfoSize);
  EXPECT_EQ(*parseDescriptor(bytes), kInfoDescriptor);
  const auto info = decodeDeviceInfo(std::span(bytes).subspan(kDescriptorSize));
  ASSERT_TRUE(info);
  EXPECT_EQ(*info, p.info);
  EXPECT_EQ(info->modelName(), "A1M8");

  emu.receive(encodeGetSampleRate());
  bytes = takeResponse(emu, std::chrono::milliseconds(200));
  ASSERT_EQ(bytes.size(), kDescriptorSize + kSampleRateSize);
  EXPECT_EQ(*parseDescriptor(bytes), kSampleRateDescriptor);
  EXPECT_EQ(*decodeSampleRate(std::span(bytes).subspan(kDescriptorSize)), p.sample_rate_info);

  emu.setHealth({HealthStatus::Warning, 0x0007});
  emu.receive(encodeGetHealth());
  bytes = takeResponse(emu, std::chrono::milliseconds(300));
  ASSERT_EQ(bytes.size(), kDescriptorSize + kDevHealthSize);
  EXPECT_EQ(*parseDescriptor(bytes), kHealthDescriptor);
  EXPECT_EQ(*decodeDeviceHealth(std::span(bytes).subspan(kDescriptorSize)),
            (DeviceHealth{HealthStatus::Warning, 0x0007}));

  // Protection stop: no scan starts; RESET clears it.
  emu.setHealth({HealthStatus::Error, 0x0100});
  emu.setMotor(true);
  emu.receive(encodeScan());
  EXPECT_FALSE(emu.scanning());
  EXPECT_TRUE(takeResponse(emu, std::chrono::milliseconds(400)).empty());
  emu.receive(encodeReset());
  emu.receive(encodeGetHealth());
  bytes = takeResponse(emu, std::chrono::milliseconds(500));
  ASSERT_EQ(bytes.size(), kDescriptorSize + kDevHealthSize);
  EXPECT_EQ(decodeDeviceHealth(std::span(bytes).subspan(kDescriptorSize))->status,
            HealthStatus::Good);

  // STOP ends the stream.
  emu.receive(encodeScan());
  EXPECT_TRUE(emu.scanning());
  EXPECT_FALSE(takeResponse(emu, std::chrono::milliseconds(600)).empty());
  emu.receive(encodeStop());
  EXPECT_FALSE(emu.scanning());
  EXPECT_TRUE(takeResponse(emu, std::chrono::milliseconds(700)).empty());
}

TEST(RplidarEmulator, NoNodesWithoutMotorAndBaudPacing) {
  RplidarEmulator emu({}, squareRoom);
  emu.update(Time{0});
  emu.receive(encodeScan());
  // Motor off: only the descriptor.
  auto bytes = emu.update(std::chrono::milliseconds(500));
  EXPECT_EQ(bytes.size(), kDescriptorSize);
  emu.setMotor(true);
  std::size_t total = 0;
  for (int i = 1; i <= 100; ++i) {
    const auto b = emu.update(std::chrono::milliseconds(500 + 10 * i));
    EXPECT_LE(b.size(), 116U + 5U);  // 115200 baud = 11520 B/s = 115.2 B per 10 ms
    total += b.size();
  }
  // ~2000 nodes/s x 5 bytes over 1 s.
  EXPECT_NEAR(static_cast<double>(total), 10000.0, 200.0);
  EXPECT_EQ(emu.samplesPerRevolution(), 364U);  // 2000 / 5.5
}

TEST(RplidarStream, SquareRoomRevolutionsMatchGeometry) {
  RplidarEmulator emu({}, squareRoom);
  const auto chunks = record(emu, 5.0);
  ScanStreamParser parser;
  const auto revs = parseAll(parser, chunks, false);
  EXPECT_EQ(parser.droppedBytes(), 0U);
  EXPECT_EQ(parser.badNodes(), 0U);
  EXPECT_EQ(parser.descriptorsSeen(), 1U);
  ASSERT_GE(revs.size(), 26U);  // 5 s at 5.5 Hz, the last one still open
  for (const auto& rev : revs) {
    EXPECT_TRUE(rev.complete);
    EXPECT_EQ(rev.samples.size(), emu.samplesPerRevolution());
    EXPECT_GT(rev.last_sample_time, rev.first_sample_time);
    expectMatchesGeometry(rev);
  }

  // ROS conversion: counter-clockwise angles; each ray at angle_min + i * increment, the
  // clockwise sweep giving a negative increment.
  const LaserScanData scan = toLaserScan(revs[3]);
  ASSERT_EQ(scan.ranges_m.size(), emu.samplesPerRevolution());
  EXPECT_NEAR(scan.scan_time_s, 1.0 / 5.5, 0.02);
  EXPECT_NEAR(scan.angle_increment_rad, -2.0 * std::numbers::pi / 364.0, 1e-4);
  int checked = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double a = rayAngle(scan, i);
    if (std::abs(a - 1.0) < 0.02 || std::abs(a - 1.2) < 0.02) continue;  // door edges
    const double truth = squareRoom(a);
    if (truth <= 0.0) {
      EXPECT_TRUE(std::isinf(scan.ranges_m[i]));
    } else {
      EXPECT_NEAR(scan.ranges_m[i], truth, 0.01) << "ray " << i << " angle " << a;
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);

  // Fixed bins: every bin within half a degree of its sample.
  ScanConversionParams binned;
  binned.bins = 720;
  const LaserScanData b = toLaserScan(revs[3], binned);
  ASSERT_EQ(b.ranges_m.size(), 720U);
  EXPECT_NEAR(b.angle_min_rad, 0.0, 1e-12);
  EXPECT_NEAR(b.angle_increment_rad, -2.0 * std::numbers::pi / 720.0, 1e-12);
  EXPECT_NEAR(b.time_increment_s, b.scan_time_s / 720.0, 1e-12);
  int bins_checked = 0;
  for (std::size_t k = 0; k < b.ranges_m.size(); ++k) {
    const double a = rayAngle(b, k);
    // 364 samples over 720 bins: bins without a sample stay +inf; skip the door's edges.
    if (!std::isfinite(b.ranges_m[k]) || std::abs(a - 1.0) < 0.03 || std::abs(a - 1.2) < 0.03) {
      continue;
    }
    // Nearest return of samples within half a bin: at most that much geometry change.
    EXPECT_NEAR(b.ranges_m[k], squareRoom(a), 0.06) << "bin " << k << " angle " << a;
    ++bins_checked;
  }
  EXPECT_GT(bins_checked, 300);
}

// Ray i was measured at stamp + i * time_increment and at the sample's own angle: an emulator
// revolution received without line delay (no baud limit, read every sample interval), so each
// node's reception time is the emulator's measurement time of that node.
TEST(RplidarStream, PerRayTimeAndAngleAreTheMeasurements) {
  RplidarEmulatorParams p;
  p.baud_rate = 0;
  p.start_angle_deg = 100.0;  // revolution starts mid-array of a sorted layout
  RplidarEmulator emu(p, squareRoom);
  const double period_s = 1.0 / p.sample_rate_hz;
  const auto chunks = record(emu, 1.0, fromSeconds(period_s));
  ScanStreamParser parser;
  const auto revs = parseAll(parser, chunks, false);
  ASSERT_GE(revs.size(), 4U);
  const std::size_t n = emu.samplesPerRevolution();
  const double step_deg = 360.0 / static_cast<double>(n);
  for (std::size_t r = 1; r < 3; ++r) {
    SCOPED_TRACE("revolution " + std::to_string(r));
    const Revolution& rev = revs[r];
    ASSERT_EQ(rev.samples.size(), n);
    const LaserScanData scan = toLaserScan(rev);
    ASSERT_EQ(scan.ranges_m.size(), n);
    EXPECT_EQ(scan.stamp_ns, rev.first_sample_time.count());
    EXPECT_NEAR(scan.time_increment_s, period_s, 1e-3 * period_s);
    double max_time_error_s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      // Which node the ray is, from its angle alone; its true time from the emulator's clock
      // (node index x sample period, clock started at t = 0).
      const double ros = rayAngle(scan, i);
      const double device_deg = std::fmod(-ros * 180.0 / std::numbers::pi + 720.0, 360.0);
      const auto j = static_cast<std::size_t>(std::lround(
                         std::fmod(device_deg - p.start_angle_deg + 720.0, 360.0) / step_deg)) %
                     n;
      // The parser stamps a node when the next one arrives (its in-sync check), here exactly
      // one sample interval later; the driver session backs that off from the stamp.
      const double true_s = static_cast<double>(r * n + j + 1) * period_s;
      const double ray_s =
          toSeconds(Time(scan.stamp_ns)) + static_cast<double>(i) * scan.time_increment_s;
      EXPECT_NEAR(ray_s, true_s, 0.5 * period_s) << "ray " << i;
      max_time_error_s = std::max(max_time_error_s, std::abs(ray_s - true_s));
      // The ray's angle is the sample's converted angle (within the q6 quantisation).
      const double sample_ros = deviceToRosAngle(rev.samples[i].angle_deg, false, 0.0);
      EXPECT_NEAR(std::remainder(ros - sample_ros, 2.0 * std::numbers::pi), 0.0, 1e-3)
          << "ray " << i;
      if (rev.samples[i].distance_m > 0.0) {
        EXPECT_FLOAT_EQ(scan.ranges_m[i], static_cast<float>(rev.samples[i].distance_m));
      }
    }
    std::cout << "per-ray time error vs emulator measurement time (+1 node): max "
              << max_time_error_s * 1e6 << " us (sample interval " << period_s * 1e6 << " us)\n";
  }
}

namespace {

struct GarbageRun {
  std::vector<Chunk> chunks;
  RplidarEmulatorStats stats;
  std::size_t samples_per_rev{0};
};

GarbageRun garbageRun(uint32_t seed) {
  RplidarEmulatorParams p;
  p.baud_rate = 0;  // garbage would otherwise exceed the line rate
  RplidarEmulator emu(p, squareRoom);
  RplidarFaults faults;
  faults.revolution_fault_probability = 0.4;
  faults.garbage_probability = 0.5;
  faults.max_garbage_burst = 6;
  faults.truncate_probability = 0.02;
  emu.setFaults(faults, seed);
  GarbageRun run;
  run.chunks = record(emu, 20.0);
  run.stats = emu.stats();
  run.samples_per_rev = emu.samplesPerRevolution();
  return run;
}

// True if the device angle is one the emulator generates (its quantised sample grid).
bool onEmulatorGrid(double angle_deg, std::size_t samples_per_rev) {
  const double step = 360.0 / static_cast<double>(samples_per_rev);
  const auto j = static_cast<std::size_t>(std::lround(angle_deg / step)) % samples_per_rev;
  return angleDegToQ6(step * static_cast<double>(j)) == angleDegToQ6(angle_deg);
}

}  // namespace

// Over many seeds: every revolution into which no fault was injected comes out complete with
// all its samples, and complete revolutions carry the true geometry. Regression: a truncated
// last node followed by the next start node formed a window that decoded and passed the angle
// test, so the start node was eaten and the intact next revolution was lost (~1 in 40 seeds).
TEST(RplidarStream, GarbageRecovery) {
  std::size_t undetectable = 0;
  std::size_t total_complete = 0;
  for (uint32_t seed = 12345; seed < 12345 + 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const GarbageRun run = garbageRun(seed);
    const auto& st = run.stats;
    const double garbage_fraction = static_cast<double>(st.garbage_bytes) /
                                    static_cast<double>(st.garbage_bytes + st.node_bytes);
    EXPECT_GT(garbage_fraction, 0.08);
    EXPECT_LT(garbage_fraction, 0.2);
    ASSERT_GT(st.revolutions_faulted, 10U);
    ASSERT_LT(st.revolutions_faulted, st.revolutions_started - 20);

    ScanStreamParser parser;
    const auto revs = parseAll(parser, run.chunks, false);
    EXPECT_GT(parser.droppedBytes(), 0U);
    EXPECT_GT(parser.badNodes(), 0U);
    std::size_t full = 0;
    for (const auto& rev : revs) {
      EXPECT_LE(rev.samples.size(), 2048U);
      if (!rev.complete) continue;
      ++total_complete;
      // A garbage burst of exactly one node's length that decodes, continues the angle and is
      // followed by a node continuing it is indistinguishable from a sample (standard nodes
      // carry no checksum): it shows up off the emulator's angle grid and is counted below.
      std::size_t on_grid = 0;
      Revolution real;
      for (const Sample& s : rev.samples) {
        if (onEmulatorGrid(s.angle_deg, run.samples_per_rev)) {
          real.samples.push_back(s);
          ++on_grid;
        }
      }
      if (on_grid != rev.samples.size()) ++undetectable;
      expectMatchesGeometry(real);
      if (rev.samples.size() == run.samples_per_rev) ++full;
    }
    // The last revolution is still open in the parser.
    const std::size_t finished = st.revolutions_started - 1;
    const std::size_t lost = finished - std::min(full, finished);
    EXPECT_LE(lost, st.revolutions_faulted)
        << "finished " << finished << " full " << full << " faulted " << st.revolutions_faulted;
  }
  std::cout << "complete revolutions " << total_complete << ", with an undetectable garbage node "
            << undetectable << "\n";
  EXPECT_LE(undetectable * 100, total_complete);  // rare: ~1 in 3000 complete revolutions
}

TEST(RplidarStream, GarbageRecoveryIndependentOfChunking) {
  const GarbageRun run = garbageRun(12345);
  ScanStreamParser parser;
  const auto revs = parseAll(parser, run.chunks, false);
  ScanStreamParser bytewise;
  const auto revs2 = parseAll(bytewise, run.chunks, true);
  EXPECT_EQ(revs2, revs);
  EXPECT_EQ(bytewise.droppedBytes(), parser.droppedBytes());
  EXPECT_EQ(bytewise.badNodes(), parser.badNodes());
}

// A truncated node right before a start node must not eat the start node.
TEST(RplidarStream, TruncatedNodeBeforeStartNodeKeepsNextRevolution) {
  for (std::size_t kept = 1; kept < kNodeSize; ++kept) {
    SCOPED_TRACE("kept bytes " + std::to_string(kept));
    std::vector<uint8_t> bytes;
    const auto append = [&](const MeasurementNode& n, std::size_t count) {
      const auto b = encodeNode(n);
      bytes.insert(bytes.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(count));
    };
    constexpr int kPerRev = 360;
    for (int rev = 0; rev < 3; ++rev) {
      for (int j = 0; j < kPerRev; ++j) {
        const MeasurementNode n{j == 0, 47, angleDegToQ6(j), static_cast<uint16_t>(8000 + j)};
        append(n, rev == 1 && j == kPerRev - 1 ? kept : kNodeSize);
      }
    }
    append({true, 47, 0, 8000}, kNodeSize);
    append({false, 47, angleDegToQ6(1), 8001}, kNodeSize);
    ScanStreamParser parser;
    const auto revs = parser.feed(bytes, Time{0});
    ASSERT_EQ(revs.size(), 3U);
    EXPECT_TRUE(revs[0].complete);
    EXPECT_FALSE(revs[1].complete);  // the truncated one
    EXPECT_TRUE(revs[2].complete);
    EXPECT_EQ(revs[2].samples.size(), static_cast<std::size_t>(kPerRev));
    EXPECT_GT(parser.droppedBytes(), 0U);
  }
}

TEST(RplidarStream, ByteByByteIdenticalOnCleanStream) {
  RplidarEmulator emu({}, squareRoom);
  const auto chunks = record(emu, 2.0);
  ScanStreamParser a;
  ScanStreamParser b;
  const auto ra = parseAll(a, chunks, false);
  const auto rb = parseAll(b, chunks, true);
  ASSERT_FALSE(ra.empty());
  EXPECT_EQ(ra, rb);
}

TEST(RplidarStream, BoundedOnEndlessValidLookingNodes) {
  // Nodes that never carry a start flag: the open revolution is capped.
  ScanStreamParserParams params;
  params.max_angle_step_deg = 0.0;  // no plausibility, so every node is accepted
  ScanStreamParser parser(params);
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 5000; ++i) {
    const auto n = encodeNode({false, 10, static_cast<uint16_t>((i * 64) % (360 * 64)), 4000});
    bytes.insert(bytes.end(), n.begin(), n.end());
  }
  EXPECT_TRUE(parser.feed(bytes, Time{0}).empty());
  EXPECT_EQ(parser.current().samples.size(), 2048U);
  // In sync, a node is taken once the next one shows it is not a truncated one: the last node
  // waits for its successor.
  EXPECT_EQ(parser.overflowSamples(), 5000U - 2048U - 1U);
  std::vector<uint8_t> start;
  for (const MeasurementNode& n :
       {MeasurementNode{true, 10, 0, 4000}, MeasurementNode{false, 10, 64, 4000}}) {
    const auto b = encodeNode(n);
    start.insert(start.end(), b.begin(), b.end());
  }
  const auto revs = parser.feed(start, Time{1});
  EXPECT_EQ(parser.overflowSamples(), 5000U - 2048U);
  ASSERT_EQ(revs.size(), 1U);
  EXPECT_FALSE(revs[0].complete);
}
