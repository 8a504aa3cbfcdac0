#include <gtest/gtest.h>

#include <string>

#include "amr/robot_model/footprint.hpp"

namespace rm = amr::robot_model;

namespace {

const std::string kShipped = std::string(AMR_SOURCE_DIR) + "/config/robot/scout_mini.urdf";

void expectRectangle(const std::vector<Eigen::Vector2d>& p, double min_x, double min_y,
                     double max_x, double max_y) {
  ASSERT_EQ(p.size(), 4U);
  constexpr double kTol = 1e-12;
  EXPECT_NEAR(p[0].x(), min_x, kTol);
  EXPECT_NEAR(p[0].y(), min_y, kTol);
  EXPECT_NEAR(p[1].x(), max_x, kTol);
  EXPECT_NEAR(p[1].y(), min_y, kTol);
  EXPECT_NEAR(p[2].x(), max_x, kTol);
  EXPECT_NEAR(p[2].y(), max_y, kTol);
  EXPECT_NEAR(p[3].x(), min_x, kTol);
  EXPECT_NEAR(p[3].y(), max_y, kTol);
}

}  // namespace

// Shipped model, every shape: lidars stick out furthest along x (0.336 + 0.035 m), the wheels
// along y (0.245 + 0.040 m half width of the tyre).
TEST(Footprint, ShippedModelEveryShape) {
  const auto model = rm::loadUrdfFile(kShipped);
  expectRectangle(rm::footprintPolygon(model), -0.371, -0.285, 0.371, 0.285);
}

// The chassis box alone: 0.612 x 0.410 m centred on base_link, which is above base_footprint.
TEST(Footprint, ShippedModelChassisOnly) {
  const auto model = rm::loadUrdfFile(kShipped);
  rm::FootprintParams params;
  params.links = {"base_link"};
  expectRectangle(rm::footprintPolygon(model, params), -0.306, -0.205, 0.306, 0.205);
}

// An off-centre, yawed box: the rectangle bounds its rotated corners in the root frame.
TEST(Footprint, RotatedOffsetBox) {
  const std::string xml = R"(<robot name="r">
  <link name="base_footprint"/>
  <link name="base_link"><collision><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
    <geometry><box size="0.4 0.2 0.1"/></geometry></collision></link>
  <joint name="j" type="fixed"><parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0.5 0.25 0.3" rpy="0 0 0"/></joint>
</robot>)";
  const auto model = rm::loadUrdfString(xml, "rotated");
  // Yaw 90 deg: the 0.4 m side lies along y; centre at (0.6, 0.25).
  expectRectangle(rm::footprintPolygon(model), 0.5, 0.05, 0.7, 0.45);
}

TEST(Footprint, UnknownLinkOrNoShapesThrow) {
  const auto model = rm::loadUrdfFile(kShipped);
  rm::FootprintParams params;
  params.links = {"no_such_link"};
  EXPECT_THROW(rm::footprintPolygon(model, params), rm::RobotModelError);
  params.links = {"base_footprint"};  // a frame without shapes
  EXPECT_THROW(rm::footprintPolygon(model, params), rm::RobotModelError);
}
