// The obstacle tracker's conversions (nodes/obstacle_tracker/conversions.hpp): tracks become
// amr_msgs/TrackedObstacleArray field for field (covariance row-major), and the array goes on the
// wire as XCDR1 bytes laid out as its IDL says (type name, alignment of every field).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "amr/dds/type_support.hpp"
#include "amr/runtime/names.hpp"
#include "amr/runtime/node.hpp"
#include "conversions.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
namespace on = amr::obstacle_tracker_node;

amr::perception::Track track(std::uint64_t id, double x, double y, double vx, double vy,
                             bool moving) {
  amr::perception::Track t;
  t.id = id;
  t.position_m = {x, y};
  t.velocity_mps = {vx, vy};
  t.radius_m = 0.21;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      t.covariance(r, c) = static_cast<double>(id) + 0.1 * r + 0.01 * c;  // tells rows from columns
  t.confirmed = true;
  t.moving = moving;
  t.age_s = 1.5;
  return t;
}

TEST(ObstacleTrackerConversions, TypeNamesAreTheIdls) {
  EXPECT_EQ(amr::dds::TypeSupport<amr::msg::TrackedObstacleArray>::kRosName,
            "amr_msgs/msg/TrackedObstacleArray");
  EXPECT_STREQ(amr::dds::TypeSupport<amr::msg::TrackedObstacleArray>::descriptor()->m_typename,
               "amr_msgs::msg::dds_::TrackedObstacleArray_");
}

TEST(ObstacleTrackerConversions, TrackFieldsCovarianceRowMajor) {
  const auto t = track(7, 1.25, -0.5, 0.3, 0.4, true);
  amr::msg::TrackedObstacle m{};
  on::toMsg(t, m);
  EXPECT_EQ(m.id, 7U);
  EXPECT_EQ(m.pose.position.x, 1.25);
  EXPECT_EQ(m.pose.position.y, -0.5);
  EXPECT_EQ(m.pose.position.z, 0.0);
  EXPECT_EQ(m.pose.orientation.w, 1.0);
  EXPECT_EQ(m.pose.orientation.z, 0.0);
  EXPECT_EQ(m.velocity.x, 0.3);
  EXPECT_EQ(m.velocity.y, 0.4);
  EXPECT_EQ(m.velocity.z, 0.0);
  EXPECT_EQ(m.radius, 0.21);
  EXPECT_EQ(m.age, 1.5);
  EXPECT_TRUE(m.moving);
  EXPECT_EQ(m.covariance[0], 7.0);          // (x, x)
  EXPECT_EQ(m.covariance[1], 7.0 + 0.01);   // (x, y): row 0, column 1
  EXPECT_EQ(m.covariance[4], 7.0 + 0.1);    // (y, x): row 1, column 0
  EXPECT_EQ(m.covariance[15], 7.0 + 0.33);  // (vy, vy)
  EXPECT_EQ(m.covariance[11], 7.0 + 0.23);  // (vx, vy): row 2, column 3
}

// XCDR1 little endian, offsets from the end of the 4-byte encapsulation header.
struct Cdr {
  std::vector<std::uint8_t> b;
  void align(std::size_t n) {
    while (b.size() % n != 0)
      b.push_back(0);
  }
  void u32(std::uint32_t v) {
    align(4);
    for (int i = 0; i < 4; ++i)
      b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f64(double v) {
    align(8);
    std::uint8_t raw[8];
    std::memcpy(raw, &v, 8);
    b.insert(b.end(), raw, raw + 8);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
  void boolean(bool v) { b.push_back(v ? 1 : 0); }
};

TEST(ObstacleTrackerConversions, ArrayBytesOnTheWire) {
  const std::vector<amr::perception::Track> tracks = {track(3, 2.0, -1.0, 0.0, 0.5, true),
                                                      track(4, -0.5, 1.5, 0.01, -0.02, false)};
  const std::string frame = "odom";
  const std::int64_t stamp_ns = 12'345'678'901LL;
  std::vector<amr::msg::TrackedObstacle> buffer;
  amr::msg::TrackedObstacleArray m{};
  on::toMsg(tracks, stamp_ns, frame, buffer, m);
  ASSERT_EQ(m.obstacles._length, 2U);
  EXPECT_EQ(std::string(m.header.frame_id), "odom");
  EXPECT_EQ(m.header.stamp.sec, 12);
  EXPECT_EQ(m.header.stamp.nanosec, 345'678'901U);

  amr::NodeOptions o;
  o.name = amr::test::unique("tracks_bytes");
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  amr::Node node(o);
  const std::string topic = "/" + amr::test::unique("tracks_bytes");
  std::vector<std::uint8_t> bytes;
  amr::dds::SerializedSubscription raw(
      node.participant(), amr::dds::TypeSupport<amr::msg::TrackedObstacleArray>::descriptor(),
      amr::toDdsTopicName(topic), amr::dds::qos::latched(),
      [&](std::span<const std::uint8_t> cdr, const amr::dds::SampleInfo&) {
        bytes.assign(cdr.begin(), cdr.end());
      });
  auto pub = node.createPublisher<amr::msg::TrackedObstacleArray>(topic, amr::dds::qos::latched());
  ASSERT_TRUE(pub->waitForMatched(1, 10s));
  ASSERT_TRUE(pub->publish(m));
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (bytes.empty() && std::chrono::steady_clock::now() < end)
    raw.process();

  // Header (int32 sec, uint32 nanosec, string), sequence length, then per obstacle: uint32 id,
  // Pose (7 doubles, 8-aligned), Vector3, radius, covariance[16], age, boolean moving.
  Cdr c;
  c.u32(12);
  c.u32(345'678'901U);
  c.str("odom");
  c.u32(2);
  for (const auto& t : tracks) {
    c.u32(static_cast<std::uint32_t>(t.id));
    c.f64(t.position_m.x());
    c.f64(t.position_m.y());
    c.f64(0.0);
    for (const double q : {0.0, 0.0, 0.0, 1.0})
      c.f64(q);
    c.f64(t.velocity_mps.x());
    c.f64(t.velocity_mps.y());
    c.f64(0.0);
    c.f64(t.radius_m);
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k)
        c.f64(t.covariance(r, k));
    c.f64(t.age_s);
    c.boolean(t.moving);
  }
  // The sample ends on a multiple of 4; the encapsulation options say how many bytes pad it.
  const auto pad = static_cast<std::uint8_t>((4 - c.b.size() % 4) % 4);
  std::vector<std::uint8_t> expected = {0x00, 0x01, 0x00, pad};
  expected.insert(expected.end(), c.b.begin(), c.b.end());
  expected.insert(expected.end(), pad, 0x00);
  EXPECT_EQ(bytes.size(), expected.size());
  EXPECT_EQ(bytes, expected);
}

}  // namespace
