#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "amr/protocols/laser_scan.hpp"
#include "amr/protocols/rplidar.hpp"

using namespace amr::protocols;
using namespace amr::protocols::rplidar;

using Bytes = std::vector<uint8_t>;

TEST(RplidarRequest, ExactBytes) {
  EXPECT_EQ(encodeStop(), (Bytes{0xA5, 0x25}));
  EXPECT_EQ(encodeReset(), (Bytes{0xA5, 0x40}));
  EXPECT_EQ(encodeScan(), (Bytes{0xA5, 0x20}));
  EXPECT_EQ(encodeForceScan(), (Bytes{0xA5, 0x21}));
  EXPECT_EQ(encodeGetInfo(), (Bytes{0xA5, 0x50}));
  EXPECT_EQ(encodeGetHealth(), (Bytes{0xA5, 0x52}));
  EXPECT_EQ(encodeGetSampleRate(), (Bytes{0xA5, 0x59}));
  // Payload command: size byte, payload, XOR of everything before: A5 ^ 82 ^ 05 = 0x22.
  const Bytes express(5, 0);
  EXPECT_EQ(encodeRequest(Command::ExpressScan, express),
            (Bytes{0xA5, 0x82, 0x05, 0, 0, 0, 0, 0, 0x22}));
  const Bytes pwm{0x94, 0x02};  // SET_MOTOR_PWM 660: A5^F0^02^94^02 = 0xC1
  EXPECT_EQ(encodeRequest(0xF0, pwm), (Bytes{0xA5, 0xF0, 0x02, 0x94, 0x02, 0xC1}));
}

TEST(RplidarRequest, ParserResyncsAndChecksChecksum) {
  RequestParser parser;
  Bytes stream{0x00, 0x13};  // line noise
  const Bytes info = encodeGetInfo();
  stream.insert(stream.end(), info.begin(), info.end());
  Bytes bad = encodeRequest(0xF0, Bytes{0x94, 0x02});
  bad.back() ^= 0xFF;
  stream.insert(stream.end(), bad.begin(), bad.end());
  const Bytes scan = encodeScan();
  stream.insert(stream.end(), scan.begin(), scan.end());
  std::vector<Request> got;
  for (uint8_t b : stream) {  // one byte at a time
    auto r = parser.feed(std::span<const uint8_t>(&b, 1));
    got.insert(got.end(), r.begin(), r.end());
  }
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].cmd, 0x50);
  EXPECT_EQ(got[1].cmd, 0x20);
  EXPECT_EQ(parser.badChecksums(), 1U);
  EXPECT_EQ(parser.droppedBytes(), 2U + bad.size());
}

TEST(RplidarDescriptor, ParseLiteral) {
  const Bytes scan{0xA5, 0x5A, 0x05, 0x00, 0x00, 0x40, 0x81};
  const auto d = parseDescriptor(scan);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->length, 5U);
  EXPECT_EQ(d->mode, SendMode::Multiple);
  EXPECT_EQ(d->type, 0x81);
  EXPECT_EQ(*d, kScanDescriptor);
  const auto info = parseDescriptor(Bytes{0xA5, 0x5A, 0x14, 0x00, 0x00, 0x00, 0x04});
  ASSERT_TRUE(info);
  EXPECT_EQ(*info, (ResponseDescriptor{20, SendMode::Single, 0x04}));
  const auto health = parseDescriptor(Bytes{0xA5, 0x5A, 0x03, 0x00, 0x00, 0x00, 0x06});
  EXPECT_EQ(*health, kHealthDescriptor);
  EXPECT_EQ(*parseDescriptor(Bytes{0xA5, 0x5A, 0x04, 0x00, 0x00, 0x00, 0x15}),
            kSampleRateDescriptor);
  // 30-bit length, 2-bit mode.
  const auto big = parseDescriptor(Bytes{0xA5, 0x5A, 0xFF, 0xFF, 0xFF, 0xFF, 0x99});
  ASSERT_TRUE(big);
  EXPECT_EQ(big->length, 0x3FFFFFFFU);
  EXPECT_EQ(big->mode, SendMode::Reserved3);
  EXPECT_FALSE(parseDescriptor(Bytes{0xA5, 0x5A, 0x05, 0x00, 0x00, 0x40}));
  EXPECT_FALSE(parseDescriptor(Bytes{0xA5, 0x5B, 0x05, 0x00, 0x00, 0x40, 0x81}));
  EXPECT_EQ(encodeDescriptor(kScanDescriptor),
            (std::array<uint8_t, 7>{0xA5, 0x5A, 0x05, 0x00, 0x00, 0x40, 0x81}));
  const ResponseDescriptor odd{0x12345678 & 0x3FFFFFFF, SendMode::Reserved2, 0x42};
  EXPECT_EQ(parseDescriptor(encodeDescriptor(odd)), odd);
}

TEST(RplidarPayload, InfoHealthSampleRateLiteral) {
  Bytes info{0x18, 0x1D, 0x01, 0x07};
  for (uint8_t i = 0; i < 16; ++i)
    info.push_back(static_cast<uint8_t>(0xA0 + i));
  const auto d = decodeDeviceInfo(info);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->model, 0x18);
  EXPECT_EQ(d->modelName(), "A1M8");
  EXPECT_EQ(d->firmware_major, 1);
  EXPECT_EQ(d->firmware_minor, 29);
  EXPECT_EQ(d->hardware_version, 7);
  EXPECT_EQ(d->serialHex(), "A0A1A2A3A4A5A6A7A8A9AAABACADAEAF");
  const auto encoded = encodeDeviceInfo(*d);
  EXPECT_EQ(Bytes(encoded.begin(), encoded.end()), info);
  EXPECT_FALSE(decodeDeviceInfo(std::span<const uint8_t>(info.data(), 19)));

  const auto h = decodeDeviceHealth(Bytes{0x02, 0x34, 0x12});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, HealthStatus::Error);
  EXPECT_EQ(h->error_code, 0x1234);
  EXPECT_EQ(decodeDeviceHealth(Bytes{0x00, 0x00, 0x00})->status, HealthStatus::Good);
  EXPECT_EQ(decodeDeviceHealth(Bytes{0x01, 0x00, 0x00})->status, HealthStatus::Warning);
  EXPECT_FALSE(decodeDeviceHealth(Bytes{0x00, 0x00}));
  EXPECT_EQ(encodeDeviceHealth(*h), (std::array<uint8_t, 3>{0x02, 0x34, 0x12}));

  const auto r = decodeSampleRate(Bytes{0xF4, 0x01, 0xFA, 0x00});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->std_sample_duration_us, 500);
  EXPECT_EQ(r->express_sample_duration_us, 250);
  EXPECT_EQ(encodeSampleRate(*r), (std::array<uint8_t, 4>{0xF4, 0x01, 0xFA, 0x00}));
}

TEST(RplidarNode, DecodeLiteralAndChecks) {
  // quality 47, start, 90.0 deg (q6 5760 -> (5760 << 1) | 1 = 0x2D01), 1.5 m (q2 6000 = 0x1770)
  const std::array<uint8_t, 5> bytes{0xBD, 0x01, 0x2D, 0x70, 0x17};
  const auto n = decodeNode(bytes);
  ASSERT_TRUE(n);
  EXPECT_TRUE(n->start);
  EXPECT_EQ(n->quality, 47);
  EXPECT_DOUBLE_EQ(n->angleDeg(), 90.0);
  EXPECT_DOUBLE_EQ(n->distanceM(), 1.5);
  EXPECT_EQ(encodeNode(*n), bytes);
  EXPECT_FALSE(decodeNode(std::array<uint8_t, 5>{0xBC, 0x01, 0x2D, 0x70, 0x17}));  // S = !S = 0
  EXPECT_FALSE(decodeNode(std::array<uint8_t, 5>{0xBF, 0x01, 0x2D, 0x70, 0x17}));  // S = !S = 1
  EXPECT_FALSE(decodeNode(std::array<uint8_t, 5>{0xBD, 0x00, 0x2D, 0x70, 0x17}));  // C = 0
  const auto plain = decodeNode(std::array<uint8_t, 5>{0x02, 0x01, 0x00, 0x00, 0x00});
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->start);
  EXPECT_EQ(plain->distance_q2, 0);
  EXPECT_EQ(angleDegToQ6(-90.0), 270 * 64);
  EXPECT_EQ(angleDegToQ6(359.999), 0);
  EXPECT_EQ(distanceMToQ2(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_EQ(distanceMToQ2(100.0), 65535);
}

TEST(RplidarLaserScan, BinsAndAngleConvention) {
  Revolution rev;
  rev.samples = {{0.0, 1.0, 10}, {90.0, 2.0, 20}, {180.0, 3.0, 30}, {270.0, 0.0, 0}};
  rev.first_sample_time = std::chrono::milliseconds(0);
  rev.last_sample_time = std::chrono::milliseconds(150);
  rev.complete = true;
  ScanConversionParams p;
  p.bins = 4;
  const LaserScanData s = toLaserScan(rev, p);
  ASSERT_EQ(s.ranges_m.size(), 4U);
  // Sweep order from device 0: bins at ROS 0, -pi/2, -pi, -3pi/2 (device 0, 90, 180, 270).
  EXPECT_DOUBLE_EQ(s.angle_min_rad, 0.0);
  EXPECT_DOUBLE_EQ(s.angle_increment_rad, -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(s.angle_max_rad, -1.5 * std::numbers::pi);
  EXPECT_FLOAT_EQ(s.ranges_m[0], 1.0F);
  EXPECT_FLOAT_EQ(s.ranges_m[1], 2.0F);
  EXPECT_FLOAT_EQ(s.ranges_m[2], 3.0F);
  EXPECT_EQ(s.ranges_m[3], std::numeric_limits<float>::infinity());  // no return
  EXPECT_FLOAT_EQ(s.intensities[1], 20.0F);
  EXPECT_DOUBLE_EQ(s.scan_time_s, 0.2);
  EXPECT_DOUBLE_EQ(s.time_increment_s, 0.05);  // bin k swept at stamp + k * 50 ms

  p.flip = true;  // upside down: device clockwise is ROS counter-clockwise
  const LaserScanData f = toLaserScan(rev, p);
  EXPECT_DOUBLE_EQ(f.angle_min_rad, 0.0);
  EXPECT_DOUBLE_EQ(f.angle_increment_rad, std::numbers::pi / 2);
  EXPECT_FLOAT_EQ(f.ranges_m[0], 1.0F);
  EXPECT_FLOAT_EQ(f.ranges_m[1], 2.0F);  // device 90 = ROS +pi/2 when flipped
  EXPECT_FLOAT_EQ(f.ranges_m[2], 3.0F);
  EXPECT_TRUE(std::isinf(f.ranges_m[3]));

  // yaw offset moves bin 0 with device 0; bin order and contents stay the sweep's.
  p.flip = false;
  p.yaw_offset_rad = std::numbers::pi;
  const LaserScanData y = toLaserScan(rev, p);
  EXPECT_NEAR(y.angle_min_rad, -std::numbers::pi, 1e-12);
  EXPECT_FLOAT_EQ(y.ranges_m[0], 1.0F);
  EXPECT_FLOAT_EQ(y.ranges_m[2], 3.0F);

  EXPECT_NEAR(deviceToRosAngle(90.0, false, 0.0), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(deviceToRosAngle(350.0, false, 0.0), 10.0 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(deviceToRosAngle(0.0, false, std::numbers::pi), -std::numbers::pi, 1e-12);
}

TEST(RplidarLaserScan, MeasurementOrderAndRep117RangeLimits) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr double kDeg = std::numbers::pi / 180;
  Revolution rev;
  rev.samples = {{10.0, 0.1, 5}, {20.0, 13.0, 5}, {30.0, 5.0, 5}, {40.0, 0.0, 0}};
  rev.first_sample_time = std::chrono::milliseconds(100);
  rev.last_sample_time = std::chrono::milliseconds(106);
  const LaserScanData s = toLaserScan(rev);
  ASSERT_EQ(s.ranges_m.size(), 4U);
  // Measurement order: device 10, 20, 30, 40 -> ROS -10, -20, -30, -40 degrees.
  EXPECT_NEAR(s.angle_min_rad, -10.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.angle_increment_rad, -10.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.angle_max_rad, -40.0 * kDeg, 1e-12);
  EXPECT_EQ(s.stamp_ns, rev.first_sample_time.count());
  EXPECT_TRUE(s.frame_id.empty());  // the node names the frame
  EXPECT_NEAR(s.time_increment_s, 0.002, 1e-12);
  EXPECT_EQ(s.ranges_m[0], -kInf);  // REP-117: real return closer than 0.15 m
  EXPECT_EQ(s.ranges_m[1], kInf);   // beyond 12 m
  EXPECT_FLOAT_EQ(s.ranges_m[2], 5.0F);
  EXPECT_EQ(s.ranges_m[3], kInf);  // no return
  EXPECT_FLOAT_EQ(s.intensities[0], 5.0F);

  // The sweep crosses device 0 (ROS -pi wrap): angles keep going, no jump.
  rev.samples = {{350.0, 1.0, 5}, {355.0, 1.0, 5}, {0.0, 1.0, 5}, {5.0, 1.0, 5}};
  const LaserScanData w = toLaserScan(rev);
  EXPECT_NEAR(w.angle_min_rad, 10.0 * kDeg, 1e-12);
  EXPECT_NEAR(w.angle_increment_rad, -5.0 * kDeg, 1e-12);
  EXPECT_NEAR(w.angle_max_rad, -5.0 * kDeg, 1e-12);
  ScanConversionParams flipped;
  flipped.flip = true;
  const LaserScanData f = toLaserScan(rev, flipped);
  EXPECT_NEAR(f.angle_min_rad, -10.0 * kDeg, 1e-12);
  EXPECT_NEAR(f.angle_increment_rad, 5.0 * kDeg, 1e-12);

  // Binned mode follows REP-117 too; a too-close return is the nearest in its bin.
  ScanConversionParams binned;
  binned.bins = 36;
  rev.samples = {{0.0, 0.1, 5}, {0.5, 2.0, 5}, {10.0, 0.0, 0}};
  const LaserScanData b = toLaserScan(rev, binned);
  EXPECT_EQ(b.ranges_m[0], -kInf);
  EXPECT_EQ(b.ranges_m[1], kInf);
  EXPECT_TRUE(toLaserScan(Revolution{}).ranges_m.empty());
  ScanConversionParams bad;
  bad.range_max_m = 0.0;
  EXPECT_FALSE(bad.validate().empty());
}
