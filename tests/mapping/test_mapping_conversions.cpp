// The mapping node's cloud conversion (nodes/mapping/conversions.hpp): /scan_points bytes in,
// points out. x, y, z found by name at any offset, rows found by row_step (padding skipped),
// non-finite points left out and counted, malformed clouds refused with their reason; the
// lidars' height band keeps x and y of the points within it and counts the rest.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "conversions.hpp"

namespace {

namespace mp = amr::mapping;

// Two rows of two points of 16 bytes (intensity, y, z, x) and 8 bytes of padding after each
// row; one NaN and one -inf point.
class CloudBytes {
 public:
  CloudBytes() {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    // {intensity, y, z, x}
    const std::array<std::array<float, 4>, 4> points = {{{7.0F, 2.0F, 0.2F, 1.0F},
                                                         {7.0F, nan, 0.2F, 5.0F},
                                                         {7.0F, -4.0F, 0.6F, 3.0F},
                                                         {7.0F, 1.5F, -inf, 2.5F}}};
    bytes.assign(2 * kRowStep, 0xAB);  // padding is garbage
    for (std::size_t i = 0; i < points.size(); ++i)
      std::memcpy(bytes.data() + (i / 2) * kRowStep + (i % 2) * 16, points[i].data(), 16);
    const std::uint32_t offsets[4] = {0, 4, 8, 12};
    for (int i = 0; i < 4; ++i) {
      amr::dds::borrow(fields[i].name, names[i]);
      fields[i].offset = offsets[i];
      fields[i].datatype = amr::msg::PointFieldConstants::FLOAT32;
      fields[i].count = 1;
    }
    m.header.stamp.sec = 42;
    m.header.stamp.nanosec = 7;
    amr::dds::borrow(m.header.frame_id, frame);
    m.height = 2;
    m.width = 2;
    amr::dds::borrow(m.fields, fields.data(), fields.size());
    m.point_step = 16;
    m.row_step = kRowStep;
    amr::dds::borrow(m.data, bytes);
  }
  CloudBytes(const CloudBytes&) = delete;
  CloudBytes& operator=(const CloudBytes&) = delete;

  static constexpr std::uint32_t kRowStep = 40;
  std::vector<std::uint8_t> bytes;
  std::string names[4] = {"intensity", "y", "z", "x"};
  std::string frame = "base_footprint";
  std::array<amr::msg::PointField, 4> fields{};
  amr::msg::PointCloud2 m{};
};

TEST(MappingConversions, CloudPointsByFieldNameAndRowStep) {
  CloudBytes c;
  mp::Cloud cloud;
  ASSERT_EQ(mp::fromMsg(c.m, cloud), mp::CloudStatus::kOk);
  EXPECT_EQ(cloud.frame_id, "base_footprint");
  EXPECT_EQ(cloud.stamp_ns, 42'000'000'007LL);
  ASSERT_EQ(cloud.points.size(), 2U);
  EXPECT_EQ(cloud.non_finite, 2U);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(1.0F, 2.0F, 0.2F));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(3.0F, -4.0F, 0.6F));  // the second row

  // The band around the lidars' plane keeps the first (z 0.2), not the second (z 0.6).
  std::vector<Eigen::Vector2d> planar{{9.0, 9.0}};
  EXPECT_EQ(mp::pointsInBand(cloud.points, 0.15, 0.25, planar), 1U);
  ASSERT_EQ(planar.size(), 1U);
  EXPECT_NEAR(planar[0].x(), 1.0, 1e-6);
  EXPECT_NEAR(planar[0].y(), 2.0, 1e-6);
  EXPECT_EQ(mp::pointsInBand(cloud.points, 0.5, 1.0, planar), 1U);
  ASSERT_EQ(planar.size(), 1U);
  EXPECT_NEAR(planar[0].y(), -4.0, 1e-6);
  EXPECT_EQ(mp::pointsInBand(cloud.points, 1.0, 2.0, planar), 2U);
  EXPECT_TRUE(planar.empty());
}

TEST(MappingConversions, MalformedCloudsAreRefusedWithTheirReason) {
  struct Case {
    const char* what;
    void (*spoil)(CloudBytes&);
    mp::CloudStatus expected;
  };
  const Case cases[] = {
      {"big endian", [](CloudBytes& c) { c.m.is_bigendian = true; }, mp::CloudStatus::kBigEndian},
      {"z is float64",
       [](CloudBytes& c) { c.fields[2].datatype = amr::msg::PointFieldConstants::FLOAT64; },
       mp::CloudStatus::kNoXyz},
      {"no z", [](CloudBytes& c) { amr::dds::borrow(c.m.fields, c.fields.data(), 2); },
       mp::CloudStatus::kNoXyz},
      {"x past the point", [](CloudBytes& c) { c.fields[3].offset = 13; }, mp::CloudStatus::kNoXyz},
      {"point_step 0 (offsets past it)", [](CloudBytes& c) { c.m.point_step = 0; },
       mp::CloudStatus::kNoXyz},
      {"row_step below width * point_step", [](CloudBytes& c) { c.m.row_step = 24; },
       mp::CloudStatus::kBadSize},
      {"fewer bytes than the rows", [](CloudBytes& c) { c.m.height = 3; },
       mp::CloudStatus::kBadSize},
      {"truncated data",
       [](CloudBytes& c) { amr::dds::borrow(c.m.data, c.bytes.data(), c.bytes.size() - 1); },
       mp::CloudStatus::kBadSize},
  };
  for (const Case& k : cases) {
    CloudBytes c;
    k.spoil(c);
    mp::Cloud cloud;
    cloud.points.emplace_back(1.0F, 1.0F, 1.0F);  // a refused cloud leaves no stale points
    EXPECT_EQ(mp::fromMsg(c.m, cloud), k.expected) << k.what;
    EXPECT_TRUE(cloud.points.empty()) << k.what;
  }
  EXPECT_EQ(mp::toString(mp::CloudStatus::kBadSize), "bad_size");
  EXPECT_EQ(mp::toString(mp::CloudStatus::kNoXyz), "no_xyz_float32");
}

}  // namespace
