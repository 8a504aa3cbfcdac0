// In-process checks of the DDS layer and the executor (two nodes in one process).
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>

#include "amr/dds/discovery.hpp"
#include "amr/dds/error.hpp"
#include "amr/runtime/node.hpp"
#include "peer_data.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;

amr::NodeOptions opts(const std::string& name, const std::string& ns = "/") {
  amr::NodeOptions o;
  o.name = name;
  o.node_namespace = ns;
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  return o;
}

// Spins both nodes until `done` or the timeout.
bool spinUntil(amr::Node& a, amr::Node& b, const std::function<bool()>& done,
               std::chrono::milliseconds timeout = 10s) {
  return amr::test::spinUntil({&a, &b}, done, timeout, {}, 5ms);
}

TEST(PubSub, LaserScanRoundTripInProcess) {
  amr::Node pub_node(opts(amr::test::unique("pub")));
  amr::Node sub_node(opts(amr::test::unique("sub")));
  const std::string topic = amr::test::unique("scan_inproc");
  std::string mismatch = "nothing received";
  auto sub = sub_node.createSubscription<amr::msg::LaserScan>(
      topic, amr::dds::qos::state(),
      [&](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) {
        mismatch = amr::test::ScanData::check(s);
      });
  auto pub = pub_node.createPublisher<amr::msg::LaserScan>(topic, amr::dds::qos::state());
  ASSERT_TRUE(pub->waitForMatched(1, 10s));
  amr::test::ScanData data;
  auto m = data.message(1);
  ASSERT_TRUE(pub->publish(m));
  EXPECT_TRUE(spinUntil(pub_node, sub_node, [&] { return sub->samplesReceived() > 0; }));
  EXPECT_EQ(mismatch, "");
  EXPECT_EQ(sub->publisherCount(), 1u);
}

TEST(PubSub, NamespacePrefixesRelativeTopics) {
  amr::Node pub_node(opts(amr::test::unique("lidar"), "/robot1"));
  amr::Node sub_node(opts(amr::test::unique("observer")));
  const std::string rel = amr::test::unique("scan_ns");
  EXPECT_EQ(pub_node.resolveTopic(rel), "/robot1/" + rel);
  int received = 0;
  auto sub = sub_node.createSubscription<amr::msg::Twist>(
      "/robot1/" + rel, amr::dds::qos::state(),
      [&](const amr::msg::Twist& t, const amr::dds::SampleInfo&) {
        received += t.linear.x == 2.0;
      });
  auto pub = pub_node.createPublisher<amr::msg::Twist>(rel, amr::dds::qos::state());
  ASSERT_TRUE(pub->waitForMatched(1, 10s));
  amr::msg::Twist t{};
  t.linear.x = 2.0;
  pub->publish(t);
  EXPECT_TRUE(spinUntil(pub_node, sub_node, [&] { return received == 1; }));
  // On the wire the topic is rt/robot1/<rel>.
  amr::dds::GraphObserver graph(sub_node.participant());
  bool seen = false;
  for (const auto& ep : graph.publications()) {
    seen = seen || (ep.topic_name == "rt/robot1/" + rel &&
                    ep.type_name == "geometry_msgs::msg::dds_::Twist_");
  }
  EXPECT_TRUE(seen);
}

TEST(PubSub, TimersAndShutdown) {
  amr::Node node(opts(amr::test::unique("timer")));
  int ticks = 0;
  node.createTimer(20ms, [&] {
    if (++ticks == 5) node.requestShutdown();
  });
  const auto start = std::chrono::steady_clock::now();
  node.spin();
  EXPECT_EQ(ticks, 5);
  EXPECT_GE(std::chrono::steady_clock::now() - start, 90ms);
  EXPECT_FALSE(node.ok());
}

TEST(PubSub, ThrowingCallbackIsContained) {
  amr::Node a(opts(amr::test::unique("a")));
  amr::Node b(opts(amr::test::unique("b")));
  const std::string topic = amr::test::unique("throwing");
  auto sub = b.createSubscription<amr::msg::Twist>(
      topic, amr::dds::qos::state(),
      [](const amr::msg::Twist&, const amr::dds::SampleInfo&) { throw std::runtime_error("x"); });
  auto pub = a.createPublisher<amr::msg::Twist>(topic, amr::dds::qos::state());
  ASSERT_TRUE(pub->waitForMatched(1, 10s));
  amr::msg::Twist t{};
  pub->publish(t);
  pub->publish(t);
  EXPECT_TRUE(spinUntil(a, b, [&] { return sub->callbackErrors() == 2; }));
  EXPECT_TRUE(b.ok());
}

TEST(Middleware, TypedErrorsAndSafeClose) {
  amr::dds::ParticipantOptions po;
  po.domain_id = 500;
  EXPECT_THROW(amr::dds::Participant p(po), amr::dds::BadParameterError);
  po.domain_id = amr::test::useOwnDomain();
  po.config =
      "<CycloneDDS><Domain><General><NoSuchSetting>1</NoSuchSetting></General></Domain>"
      "</CycloneDDS>";
  // A configuration Cyclone rejects is a typed error, not a crash.
  po.domain_id = (po.domain_id + 1) % 230 + 1;
  EXPECT_THROW(amr::dds::Participant p(po), amr::dds::Error);

  amr::dds::ParticipantOptions ok;
  ok.domain_id = amr::test::useOwnDomain();
  ok.config = std::string(amr::defaultDdsConfig());
  amr::dds::Participant p(ok);
  amr::dds::Publisher<amr::msg::Twist> pub(p, "rt/close_twice", amr::dds::qos::state());
  // Deleting the participant first leaves the writer's handle dangling: closing is still safe.
  p.close();
  p.close();
  amr::msg::Twist t{};
  EXPECT_FALSE(pub.publish(t));  // a status, not an exception
  EXPECT_EQ(pub.writeErrors(), 1u);
}

TEST(Middleware, TwistAndHeaderGoOnTheWireAsRos2Cdr) {
  // XCDR1 little endian: encapsulation 00 01 00 00, then the fields in ROS 2 order. This is the
  // layout rmw_cyclonedds uses for geometry_msgs/msg/Twist and std_msgs/msg/Header.
  amr::Node a(opts(amr::test::unique("wire_pub")));
  amr::Node b(opts(amr::test::unique("wire_sub")));
  const std::string topic = amr::test::unique("wire");
  std::vector<uint8_t> twist_bytes;
  amr::dds::SerializedSubscription raw(
      b.participant(), amr::dds::TypeSupport<amr::msg::Twist>::descriptor(),
      amr::toDdsTopicName("/" + topic), amr::dds::qos::state(),
      [&](std::span<const uint8_t> cdr, const amr::dds::SampleInfo&) {
        twist_bytes.assign(cdr.begin(), cdr.end());
      });
  auto pub = a.createPublisher<amr::msg::Twist>(topic, amr::dds::qos::state());
  ASSERT_TRUE(pub->waitForMatched(1, 10s));
  amr::msg::Twist t{};
  t.linear.x = 1.0;
  t.linear.y = 2.0;
  t.angular.z = -0.5;
  pub->publish(t);
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (twist_bytes.empty() && std::chrono::steady_clock::now() < end)
    raw.process();
  ASSERT_EQ(twist_bytes.size(), 4u + 6 * 8);
  EXPECT_EQ(twist_bytes[0], 0x00);
  EXPECT_EQ(twist_bytes[1], 0x01);  // CDR_LE
  double v[6];
  std::memcpy(v, twist_bytes.data() + 4, sizeof(v));
  EXPECT_EQ(v[0], 1.0);
  EXPECT_EQ(v[1], 2.0);
  EXPECT_EQ(v[2], 0.0);
  EXPECT_EQ(v[5], -0.5);

  // Header: int32 sec, uint32 nanosec, string (uint32 length incl. NUL, bytes, NUL).
  std::vector<uint8_t> header_bytes;
  const std::string htopic = amr::test::unique("wire_header");
  amr::dds::SerializedSubscription raw_h(
      b.participant(), amr::dds::TypeSupport<amr::msg::Header>::descriptor(),
      amr::toDdsTopicName("/" + htopic), amr::dds::qos::state(),
      [&](std::span<const uint8_t> cdr, const amr::dds::SampleInfo&) {
        header_bytes.assign(cdr.begin(), cdr.end());
      });
  auto hpub = a.createPublisher<amr::msg::Header>(htopic, amr::dds::qos::state());
  ASSERT_TRUE(hpub->waitForMatched(1, 10s));
  amr::msg::Header h{};
  h.stamp.sec = 0x01020304;
  h.stamp.nanosec = 5;
  std::string frame = "map";
  amr::dds::borrow(h.frame_id, frame);
  hpub->publish(h);
  const auto end_h = std::chrono::steady_clock::now() + 10s;
  while (header_bytes.empty() && std::chrono::steady_clock::now() < end_h)
    raw_h.process();
  const std::vector<uint8_t> expected = {0x00, 0x01, 0x00, 0x00, 0x04, 0x03, 0x02,
                                         0x01, 0x05, 0x00, 0x00, 0x00, 0x04, 0x00,
                                         0x00, 0x00, 'm',  'a',  'p',  0x00};
  EXPECT_EQ(header_bytes, expected);
}

}  // namespace
