#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "amr/files/limits.hpp"
#include "amr/robot_model/robot_model.hpp"

namespace rm = amr::robot_model;

namespace {

const std::string kShipped = std::string(AMR_SOURCE_DIR) + "/config/robot/scout_mini.urdf";
const std::string kData = std::string(AMR_SOURCE_DIR) + "/tests/data/robot_model/";
constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-9;

// Blocked sectors documented in docs/robot.md, degrees in each lidar's own frame.
constexpr double kBlockedFromDeg = -177.32;
constexpr double kBlockedToDeg = -93.90;

const rm::RobotModel& shipped() {
  static const rm::RobotModel model = rm::loadUrdfFile(kShipped);
  return model;
}

// Composes base_link <- frame from the fixed joint list alone, independently of
// RobotModel::fixedTransform. nullopt if the walk meets a non-fixed joint or the root.
std::optional<Eigen::Isometry3d> composeFromBase(const rm::RobotModel& model,
                                                 const std::string& frame) {
  std::map<std::string, const rm::FixedJoint*> by_child;
  for (const auto& j : model.fixedJoints()) {
    by_child[j.child] = &j;
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  std::string link = frame;
  while (link != "base_link") {
    auto it = by_child.find(link);
    if (it == by_child.end()) {
      return std::nullopt;
    }
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    origin.translate(it->second->origin.translation);
    origin.rotate(it->second->origin.rotation);
    t = origin * t;
    link = it->second->parent;
  }
  return t;
}

Eigen::Isometry3d baseTo(const std::string& frame) {
  auto t = composeFromBase(shipped(), frame);
  EXPECT_TRUE(t.has_value()) << frame << " is not reachable from base_link by fixed joints";
  return t.value_or(Eigen::Isometry3d::Identity());
}

void expectVec(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tol,
               const std::string& what) {
  EXPECT_TRUE(actual.isApprox(expected, tol) || (actual - expected).norm() < tol)
      << what << ": got " << actual.transpose() << ", expected " << expected.transpose();
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const rm::RobotModelError& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "<no exception>";
}

}  // namespace

TEST(RobotModel, ShippedUrdfLoads) {
  const auto& model = shipped();
  EXPECT_EQ(model.name(), "scout_mini");
  EXPECT_EQ(model.rootLink(), "base_footprint");
  EXPECT_EQ(model.source(), kShipped);
  for (const char* link :
       {"base_footprint", "base_link", "front_left_wheel", "front_right_wheel", "rear_left_wheel",
        "rear_right_wheel", "lidar_front", "lidar_rear", "camera_front_link", "camera_rear_link",
        "camera_front_depth_optical_frame", "camera_rear_depth_optical_frame",
        "camera_front_imu_frame"}) {
    EXPECT_TRUE(model.hasLink(link)) << link;
  }
  EXPECT_EQ(model.linkNames().size(), 13u);
  EXPECT_EQ(model.fixedJoints().size(), 8u);
}

TEST(RobotModel, WheelJointsAreTheOnlyMovingJoints) {
  const auto& moving = shipped().movingJoints();
  ASSERT_EQ(moving.size(), 4u);
  for (const auto& j : moving) {
    EXPECT_EQ(j.type, rm::JointType::kContinuous) << j.name;
    EXPECT_EQ(j.parent, "base_link") << j.name;
    EXPECT_EQ(j.child + "_joint", j.name);
    expectVec(j.axis, Eigen::Vector3d::UnitY(), kTol, j.name + " axis");
    EXPECT_TRUE(std::isinf(j.lower) && std::isinf(j.upper));
  }
  const auto* fl = shipped().findMovingJoint("front_left_wheel_joint");
  ASSERT_NE(fl, nullptr);
  expectVec(fl->origin.translation, {0.2315, 0.245, 0.0}, kTol, "front_left origin");
}

TEST(RobotModel, EverySensorFrameReachableFromBaseLinkByFixedJoints) {
  for (const char* frame : {"lidar_front", "lidar_rear", "camera_front_link", "camera_rear_link",
                            "camera_front_depth_optical_frame", "camera_rear_depth_optical_frame",
                            "camera_front_imu_frame"}) {
    auto mine = composeFromBase(shipped(), frame);
    ASSERT_TRUE(mine.has_value()) << frame;
    auto lib = shipped().fixedTransform("base_link", frame);
    ASSERT_TRUE(lib.has_value()) << frame;
    EXPECT_TRUE(mine->isApprox(*lib, 1e-12)) << frame;
  }
  // A wheel hangs on a moving joint: not a static transform.
  EXPECT_FALSE(shipped().fixedTransform("base_link", "front_left_wheel").has_value());
  EXPECT_FALSE(composeFromBase(shipped(), "front_left_wheel").has_value());
  // Not below the ancestor.
  EXPECT_FALSE(shipped().fixedTransform("lidar_front", "base_link").has_value());
}

TEST(RobotModel, BaseLinkAtWheelAxleHeight) {
  auto t = shipped().fixedTransform("base_footprint", "base_link");
  ASSERT_TRUE(t.has_value());
  expectVec(t->translation(), {0.0, 0.0, 0.080}, kTol, "base_footprint->base_link");
  EXPECT_TRUE(t->linear().isIdentity(kTol));
}

TEST(RobotModel, LidarPosesMatchUrdf) {
  const Eigen::Isometry3d front = baseTo("lidar_front");
  const Eigen::Isometry3d rear = baseTo("lidar_rear");
  expectVec(front.translation(), {0.336, 0.235, 0.120}, kTol, "lidar_front");
  expectVec(rear.translation(), {-0.336, -0.235, 0.120}, kTol, "lidar_rear");
  EXPECT_TRUE(front.linear().isIdentity(kTol));
  // Rear lidar yawed by pi: its x axis points backwards, z stays up.
  expectVec(rear.linear() * Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), 1e-9, "rear x");
  expectVec(rear.linear() * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), 1e-9, "rear z");
}

TEST(RobotModel, LidarsAtOppositeCornersSameScanHeight) {
  const Eigen::Vector3d f = baseTo("lidar_front").translation();
  const Eigen::Vector3d r = baseTo("lidar_rear").translation();
  EXPECT_GT(f.x(), 0.0);  // front-left
  EXPECT_GT(f.y(), 0.0);
  EXPECT_LT(r.x(), 0.0);  // rear-right
  EXPECT_LT(r.y(), 0.0);
  EXPECT_NEAR(f.z(), r.z(), kTol);
  // Scan plane 0.200 m above the floor.
  auto floor_to_front = shipped().fixedTransform("base_footprint", "lidar_front");
  ASSERT_TRUE(floor_to_front.has_value());
  EXPECT_NEAR(floor_to_front->translation().z(), 0.200, kTol);
}

// The blocked sectors in docs/robot.md are the angular extent of the chassis collision
// box, seen from each scan centre and expressed in that lidar's frame.
TEST(RobotModel, DocumentedLidarBlockedSectorsMatchChassisBox) {
  const auto& shapes = shipped().collisions("base_link");
  ASSERT_EQ(shapes.size(), 1u);
  const auto* box = std::get_if<rm::Box>(&shapes[0].geometry);
  ASSERT_NE(box, nullptr);
  const Eigen::Vector3d c = shapes[0].origin.translation;
  const Eigen::Vector3d half = box->size / 2.0;
  for (const char* lidar : {"lidar_front", "lidar_rear"}) {
    const Eigen::Isometry3d base_lidar = baseTo(lidar);
    // The scan plane cuts the box, so the box occludes (not passes under/over) rays.
    const double scan_z = base_lidar.translation().z();
    EXPECT_GT(scan_z, c.z() - half.z()) << lidar;
    EXPECT_LT(scan_z, c.z() + half.z()) << lidar;
    double lo = 1e9;
    double hi = -1e9;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d corner(c.x() + sx * half.x(), c.y() + sy * half.y(), scan_z);
        const Eigen::Vector3d p = base_lidar.inverse() * corner;
        const double deg = std::atan2(p.y(), p.x()) * 180.0 / kPi;
        lo = std::min(lo, deg);
        hi = std::max(hi, deg);
      }
    }
    EXPECT_NEAR(lo, kBlockedFromDeg, 0.01) << lidar;
    EXPECT_NEAR(hi, kBlockedToDeg, 0.01) << lidar;
  }
}

TEST(RobotModel, FrontCameraOpticalFrameLooksForward) {
  const Eigen::Matrix3d r = baseTo("camera_front_depth_optical_frame").linear();
  expectVec(r * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), 1e-9, "optical z");
  expectVec(r * Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(), 1e-9, "optical x");
  expectVec(r * Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ(), 1e-9, "optical y");
  expectVec(baseTo("camera_front_depth_optical_frame").translation(), {0.292, 0.0175, 0.200}, kTol,
            "front optical origin");
}

TEST(RobotModel, RearCameraYawedByPiLooksBackward) {
  const Eigen::Isometry3d link = baseTo("camera_rear_link");
  expectVec(link.translation(), {-0.292, -0.0175, 0.200}, kTol, "camera_rear_link");
  expectVec(link.linear() * Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), 1e-9, "rear x");
  const Eigen::Matrix3d r = baseTo("camera_rear_depth_optical_frame").linear();
  expectVec(r * Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX(), 1e-9, "rear optical z");
  expectVec(r * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 1e-9, "rear optical x");
  expectVec(r * Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ(), 1e-9, "rear optical y");
}

TEST(RobotModel, ImuFrameInsideFrontCamera) {
  EXPECT_EQ(shipped().parentLink("camera_front_imu_frame"), "camera_front_link");
  auto t = shipped().fixedTransform("camera_front_link", "camera_front_imu_frame");
  ASSERT_TRUE(t.has_value());
  EXPECT_LT(t->translation().norm(), 0.03);
  EXPECT_TRUE(t->linear().isIdentity(kTol));  // REP-103 axes like the camera body
}

TEST(RobotModel, JointTransformRotatesAboutAxisAfterOrigin) {
  const Eigen::Isometry3d t = shipped().jointTransform("front_left_wheel_joint", kPi / 2.0);
  expectVec(t.translation(), {0.2315, 0.245, 0.0}, kTol, "translation");
  // +90 deg about +y maps x to -z.
  expectVec(t.linear() * Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitZ(), 1e-9, "x");
  // Fixed joints ignore the position.
  const Eigen::Isometry3d l = shipped().jointTransform("lidar_rear_joint", 3.0);
  expectVec(l.translation(), {-0.336, -0.235, 0.120}, kTol, "fixed");
}

TEST(RobotModel, PrismaticAndRevoluteJointTransforms) {
  const std::string xml = R"(<robot name="arm">
    <link name="base_link"/><link name="slider"/><link name="elbow"/>
    <joint name="lift" type="prismatic">
      <parent link="base_link"/><child link="slider"/>
      <origin xyz="0.1 0 0.2" rpy="0 0 1.5707963267948966"/><axis xyz="0 0 2"/>
      <limit lower="0" upper="0.5" effort="10" velocity="1"/>
    </joint>
    <joint name="bend" type="revolute">
      <parent link="slider"/><child link="elbow"/>
      <origin xyz="0 0 0.1"/><axis xyz="1 0 0"/>
      <limit lower="-1" upper="1" effort="10" velocity="1"/>
    </joint>
  </robot>)";
  const auto model = rm::loadUrdfString(xml, "arm");
  const auto* lift = model.findMovingJoint("lift");
  ASSERT_NE(lift, nullptr);
  EXPECT_EQ(lift->type, rm::JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(lift->upper, 0.5);
  expectVec(lift->axis, Eigen::Vector3d::UnitZ(), kTol, "normalised axis");
  expectVec(model.jointTransform("lift", 0.3).translation(), {0.1, 0.0, 0.5}, 1e-12, "lift");
  const Eigen::Isometry3d bend = model.jointTransform("bend", kPi / 2.0);
  expectVec(bend.linear() * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 1e-9, "bend");
  EXPECT_FALSE(model.fixedTransform("base_link", "elbow").has_value());
}

TEST(RobotModel, JointTransformMisuseThrows) {
  EXPECT_NE(errorOf([] { shipped().jointTransform("no_such_joint", 0.0); }).find("no_such_joint"),
            std::string::npos);
  const std::string xml = R"(<robot name="f">
    <link name="world"/><link name="base_link"/>
    <joint name="float" type="floating"><parent link="world"/><child link="base_link"/></joint>
  </robot>)";
  const auto model = rm::loadUrdfString(xml);
  EXPECT_NE(errorOf([&] { model.jointTransform("float", 0.0); }).find("floating"),
            std::string::npos);
}

// --- bad descriptions ------------------------------------------------------------------

TEST(RobotModelErrors, MissingFile) {
  const std::string path = kData + "does_not_exist.urdf";
  const std::string msg = errorOf([&] { rm::loadUrdfFile(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST(RobotModelErrors, DirectoryInsteadOfFile) {
  const std::string msg = errorOf([&] { rm::loadUrdfFile(kData); });
  EXPECT_NE(msg.find("directory"), std::string::npos) << msg;
}

TEST(RobotModelErrors, DeviceOrFifoInsteadOfFile) {
  EXPECT_EQ(errorOf([&] { rm::loadUrdfFile("/dev/zero"); }),
            "/dev/zero: URDF file is a character device, not a regular file");
  const std::string fifo = std::filesystem::temp_directory_path() /
                           ("amr_urdf_fifo_" + std::to_string(::getpid()) + ".urdf");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string msg = errorOf([&] { rm::loadUrdfFile(fifo); });  // must not block
  std::filesystem::remove(fifo);
  EXPECT_EQ(msg, fifo + ": URDF file is a FIFO, not a regular file");
}

TEST(RobotModelErrors, FileOverTheSizeLimit) {
  const std::string big = std::filesystem::temp_directory_path() /
                          ("amr_urdf_big_" + std::to_string(::getpid()) + ".urdf");
  {
    // A valid URDF padded with white space to one byte over the limit.
    const std::string xml = R"(<robot name="r"><link name="base_link"/></robot>)";
    std::ofstream out(big, std::ios::binary);
    out << xml << std::string(amr::files::kMaxUrdfFileBytes + 1 - xml.size(), ' ');
  }
  const std::string msg = errorOf([&] { rm::loadUrdfFile(big); });
  std::filesystem::remove(big);
  EXPECT_EQ(msg, big + ": URDF file is 4194305 bytes, more than the limit of 4 MiB");
}

TEST(RobotModelErrors, InvalidXml) {
  const std::string path = kData + "invalid_xml.urdf";
  const std::string msg = errorOf([&] { rm::loadUrdfFile(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("invalid XML"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line"), std::string::npos) << msg;
}

TEST(RobotModelErrors, EmptyAndNonUrdfDocuments) {
  EXPECT_NE(errorOf([] { rm::loadUrdfString("", "empty"); }).find("empty: invalid XML"),
            std::string::npos);
  EXPECT_NE(errorOf([] { rm::loadUrdfString("<sdf/>", "sdf"); }).find("<robot>"),
            std::string::npos);
}

TEST(RobotModelErrors, UnknownParentNamesJointAndLink) {
  const std::string msg = errorOf([] { rm::loadUrdfFile(kData + "unknown_parent.urdf"); });
  EXPECT_NE(msg.find("unknown_parent.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'lidar_front_joint'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("parent link 'chassis_plate'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not defined"), std::string::npos) << msg;
}

TEST(RobotModelErrors, NoBaseLink) {
  const std::string msg = errorOf([] { rm::loadUrdfFile(kData + "no_base_link.urdf"); });
  EXPECT_NE(msg.find("no_base_link.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no link named 'base_link'"), std::string::npos) << msg;
}

TEST(RobotModelErrors, MoreThanOneRoot) {
  const std::string msg = errorOf([] { rm::loadUrdfFile(kData + "two_roots.urdf"); });
  EXPECT_NE(msg.find("more than one root link"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'lidar_front'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'base_footprint'"), std::string::npos) << msg;
}

TEST(RobotModelErrors, UnreachableLinksInALoop) {
  const std::string msg = errorOf([] { rm::loadUrdfFile(kData + "loop.urdf"); });
  EXPECT_NE(msg.find("'mast_a' is not reachable from the root link 'base_link'"), std::string::npos)
      << msg;
}

TEST(RobotModelErrors, NonFiniteOriginNamesJoint) {
  const std::string msg = errorOf([] { rm::loadUrdfFile(kData + "nan_origin.urdf"); });
  EXPECT_NE(msg.find("joint 'camera_front_joint'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("finite"), std::string::npos) << msg;
}

TEST(RobotModelErrors, ChildWithTwoParents) {
  const std::string xml = R"(<robot name="dag">
    <link name="base_link"/><link name="a"/><link name="b"/>
    <joint name="j1" type="fixed"><parent link="base_link"/><child link="b"/></joint>
    <joint name="j2" type="fixed"><parent link="a"/><child link="b"/></joint>
  </robot>)";
  const std::string msg = errorOf([&] { rm::loadUrdfString(xml, "dag"); });
  EXPECT_NE(msg.find("'b' is the child of two joints, 'j1' and 'j2'"), std::string::npos) << msg;
}

TEST(RobotModelErrors, UrdfdomRejectionIsReportedNotPrinted) {
  // Structurally fine, but urdfdom requires <limit> on a revolute joint.
  const std::string xml = R"(<robot name="r">
    <link name="base_link"/><link name="arm"/>
    <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="arm"/>
      <axis xyz="0 0 1"/></joint>
  </robot>)";
  const std::string msg = errorOf([&] { rm::loadUrdfString(xml, "no_limit"); });
  EXPECT_NE(msg.find("no_limit: urdfdom rejected the description"), std::string::npos) << msg;
}

TEST(RobotModelErrors, ZeroSizedCollisionRejected) {
  const std::string xml = R"(<robot name="r">
    <link name="base_link"><collision><geometry><cylinder radius="0" length="0.1"/></geometry>
    </collision></link>
  </robot>)";
  const std::string msg = errorOf([&] { rm::loadUrdfString(xml, "zero"); });
  EXPECT_NE(msg.find("link 'base_link' collision"), std::string::npos) << msg;
}
