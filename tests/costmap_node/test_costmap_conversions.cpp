// The costmap node's conversions (nodes/costmap/conversions.hpp): an OccupancyGridUpdate goes on
// the wire as ROS 2's map_msgs/msg/OccupancyGridUpdate (type name, XCDR1 bytes field by field);
// clouds: x, y, z found by name at any offset, NaN points left out and counted, malformed
// layouts refused; maps: frame, geometry, yaw from the quaternion.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "amr/dds/type_support.hpp"
#include "amr/runtime/names.hpp"
#include "amr/runtime/node.hpp"
#include "conversions.hpp"
#include "costmap_probe.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
namespace cn = amr::costmap_node;

TEST(CostmapConversions, UpdateTypeNameIsRos2s) {
  EXPECT_EQ(amr::dds::TypeSupport<amr::msg::OccupancyGridUpdate>::kRosName,
            "map_msgs/msg/OccupancyGridUpdate");
  EXPECT_STREQ(amr::dds::TypeSupport<amr::msg::OccupancyGridUpdate>::descriptor()->m_typename,
               "map_msgs::msg::dds_::OccupancyGridUpdate_");
}

TEST(CostmapConversions, UpdateBytesAreRos2Cdr) {
  // A 3 x 2 box at cell (5, 7) of a costmap: costs translated as Nav2 does (0, 1, 252, 253, 254,
  // 255 -> 0, 1, 98, 99, 100, -1).
  amr::costmap::Costmap costmap({0.05, 0.0, 0.0, 10, 10}, 0);
  const std::uint8_t costs[6] = {0, 1, 252, 253, 254, 255};
  for (int i = 0; i < 6; ++i)
    costmap.setCost(5 + i % 3, 7 + i / 3, costs[i]);
  amr::costmap::OccupancyGridUpdate update;
  amr::costmap::toOccupancyGridUpdate(costmap, amr::costmap::CellBox::of(5, 7, 7, 8), update);
  amr::msg::OccupancyGridUpdate m{};
  const std::string frame = "map";
  const std::int64_t stamp_ns = 3'123'456'789LL;
  cn::toMsg(update, stamp_ns, frame, m);

  amr::NodeOptions o;
  o.name = amr::test::unique("update_bytes");
  o.domain_id = amr::test::useOwnDomain();
  o.log_level = "warn";
  amr::Node node(o);
  const std::string topic = "/" + amr::test::unique("update_bytes");
  std::vector<std::uint8_t> bytes;
  amr::dds::SerializedSubscription raw(
      node.participant(), amr::dds::TypeSupport<amr::msg::OccupancyGridUpdate>::descriptor(),
      amr::toDdsTopicName(topic), amr::dds::qos::latched(),
      [&](std::span<const std::uint8_t> cdr, const amr::dds::SampleInfo&) {
        bytes.assign(cdr.begin(), cdr.end());
      });
  auto pub = node.createPublisher<amr::msg::OccupancyGridUpdate>(topic, amr::dds::qos::latched());
  ASSERT_TRUE(pub->waitForMatched(1, 10s));
  ASSERT_TRUE(pub->publish(m));
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (bytes.empty() && std::chrono::steady_clock::now() < end)
    raw.process();

  // XCDR1 little endian: encapsulation (options: the 2 bytes of padding that end the sample on
  // a multiple of 4, as Cyclone writes it); header (int32 sec, uint32 nanosec, string with its
  // length including the NUL); int32 x, int32 y, uint32 width, uint32 height (4-aligned);
  // sequence<int8> (uint32 length, then the values).
  const auto sec = static_cast<std::uint32_t>(stamp_ns / 1'000'000'000);
  const auto nsec = static_cast<std::uint32_t>(stamp_ns % 1'000'000'000);
  std::vector<std::uint8_t> expected = {0x00, 0x01, 0x00, 0x02};
  const auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      expected.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  u32(sec);
  u32(nsec);
  u32(4);
  expected.insert(expected.end(), {'m', 'a', 'p', 0x00});
  u32(5);  // x
  u32(7);  // y
  u32(3);  // width
  u32(2);  // height
  u32(6);
  for (const std::int8_t v : {0, 1, 98, 99, 100, -1})
    expected.push_back(static_cast<std::uint8_t>(v));
  expected.insert(expected.end(), {0x00, 0x00});  // the padding
  EXPECT_EQ(bytes, expected);
}

TEST(CostmapConversions, CloudFieldsByNameNanPointsCounted) {
  // Points of 16 bytes: z, pad, x, y (any order, any offsets), one NaN and one inf point.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<std::array<float, 4>> points = {{0.5F, 0.0F, 1.0F, 2.0F},
                                                    {0.1F, 0.0F, nan, 2.0F},
                                                    {0.2F, 0.0F, 3.0F, 4.0F},
                                                    {inf, 0.0F, 1.0F, 1.0F}};
  std::vector<std::uint8_t> bytes(points.size() * 16);
  std::memcpy(bytes.data(), points.data(), bytes.size());
  std::string names[3] = {"z", "x", "y"};
  std::string frame = "base_footprint";
  amr::msg::PointField fields[3]{};
  const std::uint32_t offsets[3] = {0, 8, 12};
  for (int i = 0; i < 3; ++i) {
    amr::dds::borrow(fields[i].name, names[i]);
    fields[i].offset = offsets[i];
    fields[i].datatype = amr::msg::PointFieldConstants::FLOAT32;
    fields[i].count = 1;
  }
  amr::msg::PointCloud2 m{};
  m.header.stamp.sec = 12;
  m.header.stamp.nanosec = 5;
  amr::dds::borrow(m.header.frame_id, frame);
  m.height = 1;
  m.width = 4;
  amr::dds::borrow(m.fields, fields, 3);
  m.point_step = 16;
  m.row_step = 64;
  amr::dds::borrow(m.data, bytes);

  cn::Cloud cloud;
  ASSERT_EQ(cn::fromMsg(m, cloud), cn::CloudStatus::kOk);
  EXPECT_EQ(cloud.frame_id, "base_footprint");
  EXPECT_EQ(cloud.stamp_ns, 12'000'000'005LL);
  ASSERT_EQ(cloud.points.size(), 2U);
  EXPECT_EQ(cloud.non_finite, 2U);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(1.0F, 2.0F, 0.5F));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(3.0F, 4.0F, 0.2F));

  // Refused: fewer bytes than the rows claim, a z that is float64, no z, big endian, z past the
  // point.
  m.row_step = 80;
  EXPECT_EQ(cn::fromMsg(m, cloud), cn::CloudStatus::kBadSize);
  m.row_step = 64;
  m.point_step = 0;
  EXPECT_EQ(cn::fromMsg(m, cloud), cn::CloudStatus::kNoXyz);  // offsets past a 0-byte point
  m.point_step = 16;
  fields[0].datatype = amr::msg::PointFieldConstants::FLOAT64;
  EXPECT_EQ(cn::fromMsg(m, cloud), cn::CloudStatus::kNoXyz);
  fields[0].datatype = amr::msg::PointFieldConstants::FLOAT32;
  amr::dds::borrow(m.fields, fields + 1, 2);
  EXPECT_EQ(cn::fromMsg(m, cloud), cn::CloudStatus::kNoXyz);
  amr::dds::borrow(m.fields, fields, 3);
  m.is_bigendian = true;
  EXPECT_EQ(cn::fromMsg(m, cloud), cn::CloudStatus::kBigEndian);
  m.is_bigendian = false;
  fields[2].offset = 14;
  EXPECT_EQ(cn::fromMsg(m, cloud), cn::CloudStatus::kNoXyz);
  EXPECT_TRUE(cloud.points.empty());
}

TEST(CostmapConversions, MapGeometryAndYaw) {
  std::vector<std::int8_t> data = {0, 100, -1, 0, 0, 0};
  std::string frame = "map";
  amr::msg::OccupancyGrid m{};
  amr::dds::borrow(m.header.frame_id, frame);
  m.info.resolution = 0.1F;
  m.info.width = 3;
  m.info.height = 2;
  m.info.origin.position.x = -1.5;
  m.info.origin.position.y = 2.0;
  m.info.origin.orientation.w = 1.0;
  amr::dds::borrow(m.data, data);
  cn::MapInput in;
  cn::fromMsg(m, in);
  EXPECT_EQ(in.frame_id, "map");
  EXPECT_FLOAT_EQ(static_cast<float>(in.grid.resolution_m), 0.1F);
  EXPECT_EQ(in.grid.width, 3U);
  EXPECT_EQ(in.grid.height, 2U);
  EXPECT_EQ(in.grid.origin.x, -1.5);
  EXPECT_EQ(in.grid.origin.y, 2.0);
  EXPECT_EQ(in.grid.origin.yaw, 0.0);  // exactly: the static layer refuses any other yaw
  EXPECT_EQ(in.grid.data, data);
  EXPECT_TRUE(in.grid.validate().empty());
  // A quarter turn, and a zero quaternion (NaN yaw: the grid is invalid).
  m.info.origin.orientation.z = std::sqrt(0.5);
  m.info.origin.orientation.w = std::sqrt(0.5);
  cn::fromMsg(m, in);
  EXPECT_NEAR(in.grid.origin.yaw, M_PI / 2.0, 1e-12);
  // Not normalised (a publisher's float rounding, or a hand-written message): the same heading.
  m.info.origin.orientation.z = 2.0;
  m.info.origin.orientation.w = 2.0;
  cn::fromMsg(m, in);
  EXPECT_NEAR(in.grid.origin.yaw, M_PI / 2.0, 1e-12);
  m.info.origin.orientation.z = 0.0;
  m.info.origin.orientation.w = 0.0;
  cn::fromMsg(m, in);
  EXPECT_TRUE(std::isnan(in.grid.origin.yaw));
  EXPECT_FALSE(in.grid.validate().empty());
}

}  // namespace
