#include "amr/robot_model/robot_model.hpp"

#include <algorithm>
#include <cmath>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"
#include "xml_check.hpp"

namespace amr::robot_model {
namespace {

constexpr std::string_view kBaseLink = "base_link";

// urdfdom reports parse errors only through console_bridge. Redirecting its output for
// the duration of one parse lets the message end up in our exception instead of on
// stderr. console_bridge keeps the handler process-wide, so loads must not run
// concurrently with other urdfdom users; models are loaded once at start-up.
class CapturedConsole : public console_bridge::OutputHandler {
 public:
  CapturedConsole() { console_bridge::useOutputHandler(this); }
  ~CapturedConsole() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedConsole(const CapturedConsole&) = delete;
  CapturedConsole& operator=(const CapturedConsole&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      text_ += text_.empty() ? text : "; " + text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

[[noreturn]] void fail(std::string_view source, const std::string& what) {
  throw RobotModelError(std::string(source) + ": " + what);
}

bool finite(const urdf::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

Pose toPose(const urdf::Pose& p, std::string_view source, const std::string& owner) {
  double qx = 0;
  double qy = 0;
  double qz = 0;
  double qw = 1;
  p.rotation.getQuaternion(qx, qy, qz, qw);
  if (!finite(p.position) || !std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz) ||
      !std::isfinite(qw)) {
    fail(source, owner + ": origin is not finite");
  }
  Pose pose;
  pose.translation = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  pose.rotation = Eigen::Quaterniond(qw, qx, qy, qz).normalized();
  return pose;
}

JointType toJointType(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::kContinuous;
    case urdf::Joint::PRISMATIC:
      return JointType::kPrismatic;
    case urdf::Joint::FLOATING:
      return JointType::kFloating;
    case urdf::Joint::PLANAR:
      return JointType::kPlanar;
    default:
      return JointType::kFixed;
  }
}

std::optional<Geometry> toGeometry(const urdf::Geometry& g) {
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(g);
      return Box{Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z)};
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cyl = static_cast<const urdf::Cylinder&>(g);
      return Cylinder{cyl.radius, cyl.length};
    }
    case urdf::Geometry::SPHERE:
      return Sphere{static_cast<const urdf::Sphere&>(g).radius};
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(g);
      return Mesh{mesh.filename, Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z)};
    }
  }
  return std::nullopt;
}

bool geometryValid(const Geometry& g) {
  struct Visitor {
    bool operator()(const Box& b) const { return b.size.allFinite() && (b.size.array() > 0).all(); }
    bool operator()(const Cylinder& c) const {
      return std::isfinite(c.radius_m) && std::isfinite(c.length_m) && c.radius_m > 0 &&
             c.length_m > 0;
    }
    bool operator()(const Sphere& s) const { return std::isfinite(s.radius_m) && s.radius_m > 0; }
    bool operator()(const Mesh& m) const { return m.scale.allFinite(); }
  };
  return std::visit(Visitor{}, g);
}

}  // namespace

Eigen::Isometry3d Pose::toIsometry() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation.toRotationMatrix();
  t.translation() = translation;
  return t;
}

std::string_view toString(JointType type) {
  switch (type) {
    case JointType::kFixed:
      return "fixed";
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFloating:
      return "floating";
    case JointType::kPlanar:
      return "planar";
  }
  return "unknown";
}

bool RobotModel::hasLink(std::string_view link) const {
  return std::binary_search(link_names_.begin(), link_names_.end(), link);
}

const FixedJoint* RobotModel::findFixedJoint(std::string_view name) const {
  auto it = std::lower_bound(fixed_joints_.begin(), fixed_joints_.end(), name,
                             [](const FixedJoint& j, std::string_view n) { return j.name < n; });
  return it != fixed_joints_.end() && it->name == name ? &*it : nullptr;
}

const MovingJoint* RobotModel::findMovingJoint(std::string_view name) const {
  auto it = std::lower_bound(moving_joints_.begin(), moving_joints_.end(), name,
                             [](const MovingJoint& j, std::string_view n) { return j.name < n; });
  return it != moving_joints_.end() && it->name == name ? &*it : nullptr;
}

std::optional<std::string> RobotModel::parentLink(std::string_view link) const {
  auto it = parent_of_.find(std::string(link));
  if (it == parent_of_.end()) {
    return std::nullopt;
  }
  return it->second.parent;
}

Eigen::Isometry3d RobotModel::jointTransform(std::string_view joint, double position) const {
  if (const FixedJoint* fixed = findFixedJoint(joint)) {
    return fixed->origin.toIsometry();
  }
  const MovingJoint* moving = findMovingJoint(joint);
  if (moving == nullptr) {
    throw RobotModelError(source_ + ": no joint named '" + std::string(joint) + "'");
  }
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  switch (moving->type) {
    case JointType::kRevolute:
    case JointType::kContinuous:
      motion.linear() = Eigen::AngleAxisd(position, moving->axis).toRotationMatrix();
      break;
    case JointType::kPrismatic:
      motion.translation() = moving->axis * position;
      break;
    default:
      throw RobotModelError(source_ + ": joint '" + moving->name + "' is " +
                            std::string(toString(moving->type)) +
                            "; one position does not define its transform");
  }
  return moving->origin.toIsometry() * motion;
}

std::optional<Eigen::Isometry3d> RobotModel::fixedTransform(std::string_view ancestor,
                                                            std::string_view descendant) const {
  if (!hasLink(ancestor) || !hasLink(descendant)) {
    return std::nullopt;
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  std::string link(descendant);
  while (link != ancestor) {
    auto it = parent_of_.find(link);
    if (it == parent_of_.end()) {
      return std::nullopt;  // reached the root without meeting `ancestor`
    }
    const FixedJoint* joint = findFixedJoint(it->second.joint);
    if (joint == nullptr) {
      return std::nullopt;
    }
    t = joint->origin.toIsometry() * t;
    link = it->second.parent;
  }
  return t;
}

const std::vector<Collision>& RobotModel::collisions(std::string_view link) const {
  static const std::vector<Collision> kNone;
  auto it = collisions_.find(std::string(link));
  return it == collisions_.end() ? kNone : it->second;
}

RobotModel loadUrdfString(std::string_view xml, std::string_view source_name) {
  const std::string text(xml);
  const detail::TreeSummary summary = detail::checkUrdfStructure(text, source_name, kBaseLink);

  urdf::ModelInterfaceSharedPtr parsed;
  std::string console;
  {
    CapturedConsole capture;
    parsed = urdf::parseURDF(text);
    console = capture.text();
  }
  if (!parsed) {
    fail(source_name,
         "urdfdom rejected the description" + (console.empty() ? std::string() : ": " + console));
  }

  RobotModel model;
  model.name_ = parsed->getName();
  model.source_ = std::string(source_name);
  model.root_ = summary.root_link;

  for (const auto& [name, link] : parsed->links_) {
    model.link_names_.push_back(name);
    std::vector<Collision> shapes;
    for (const auto& c : link->collision_array) {
      if (!c || !c->geometry) {
        continue;
      }
      const std::string owner = "link '" + name + "' collision";
      std::optional<Geometry> g = toGeometry(*c->geometry);
      if (!g || !geometryValid(*g)) {
        fail(source_name, owner + ": geometry sizes must be finite and positive");
      }
      shapes.push_back(Collision{toPose(c->origin, source_name, owner), std::move(*g)});
    }
    if (!shapes.empty()) {
      model.collisions_.emplace(name, std::move(shapes));
    }
  }
  std::sort(model.link_names_.begin(), model.link_names_.end());

  for (const auto& [name, joint] : parsed->joints_) {
    const std::string owner = "joint '" + name + "'";
    const Pose origin = toPose(joint->parent_to_joint_origin_transform, source_name, owner);
    model.parent_of_.emplace(joint->child_link_name,
                             RobotModel::ParentEdge{name, joint->parent_link_name});
    const JointType type = toJointType(joint->type);
    if (type == JointType::kFixed) {
      model.fixed_joints_.push_back(
          FixedJoint{name, joint->parent_link_name, joint->child_link_name, origin});
      continue;
    }
    MovingJoint moving;
    moving.name = name;
    moving.type = type;
    moving.parent = joint->parent_link_name;
    moving.child = joint->child_link_name;
    moving.origin = origin;
    const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    // Floating joints have no axis (urdfdom leaves it zero).
    if (type != JointType::kFloating) {
      if (!axis.allFinite() || axis.norm() < 1e-9) {
        fail(source_name, owner + ": axis must be a finite, non-zero vector");
      }
      moving.axis = axis.normalized();
    }
    if (type != JointType::kContinuous && joint->limits) {
      moving.lower = joint->limits->lower;
      moving.upper = joint->limits->upper;
    }
    model.moving_joints_.push_back(std::move(moving));
  }
  std::sort(model.fixed_joints_.begin(), model.fixed_joints_.end(),
            [](const FixedJoint& a, const FixedJoint& b) { return a.name < b.name; });
  std::sort(model.moving_joints_.begin(), model.moving_joints_.end(),
            [](const MovingJoint& a, const MovingJoint& b) { return a.name < b.name; });
  return model;
}

RobotModel loadUrdfFile(const std::filesystem::path& path) {
  auto text = files::readTextFile(path, files::kMaxUrdfFileBytes);
  if (!text) fail(path.string(), "URDF file " + text.error().reason);
  return loadUrdfString(text.value(), path.string());
}

}  // namespace amr::robot_model
