#include "amr/harness/harness.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "amr/maps/map_io.hpp"
#include "amr/simulation/robot_config.hpp"
#include "amr/simulation/scenario.hpp"

namespace amr::harness {

namespace {

std::filesystem::path robotFile(const HarnessConfig& c) {
  return c.robot_description_file.empty()
             ? std::filesystem::path(AMR_HARNESS_SOURCE_DIR) / "config/robot/scout_mini.urdf"
             : c.robot_description_file;
}

HarnessConfig validated(HarnessConfig c) {
  if (const auto errors = c.validate(); !errors.empty()) {
    std::string text = "invalid harness config:";
    for (const auto& e : errors)
      text += " " + e + ";";
    throw std::invalid_argument(text);
  }
  return c;
}

simulation::World makeWorld(const HarnessConfig& c, const robot_model::RobotModel& model) {
  simulation::ScenarioSpec scenario = simulation::loadScenario(c.scenario_file);
  if (c.seed) scenario.seed = *c.seed;
  maps::OccupancyGrid map = maps::loadMap(scenario.map_yaml);
  return simulation::World(c.world, simulation::robotConfigFromModel(model), std::move(map),
                           scenario);
}

}  // namespace

std::vector<std::string> HarnessConfig::validate() const {
  std::vector<std::string> errors = world.validate();
  if (scenario_file.empty()) errors.emplace_back("scenario_file must not be empty");
  if (!(step_s > 0.0 && step_s <= 0.1)) errors.emplace_back("step_s must be in (0, 0.1] s");
  for (const auto& e : tf_buffer.validate())
    errors.push_back("tf_buffer: " + e);
  return errors;
}

void StepOutput::clear() {
  scans.clear();
  depth.clear();
  imu.clear();
  odometry.clear();
  events.clear();
}

geometry::Transform3 planarTransform(const geometry::Pose2& pose) {
  geometry::Transform3 t;
  t.translation = Eigen::Vector3d(pose.x, pose.y, 0.0);
  t.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

Harness::Harness(HarnessConfig config)
    : config_(validated(std::move(config))),
      model_(robot_model::loadUrdfFile(robotFile(config_))),
      world_(makeWorld(config_, model_)),
      tf_(config_.tf_buffer),
      last_true_pose_(world_.truth().pose) {
  for (const auto& joint : model_.fixedJoints()) {
    tf::StampedTransform t;
    t.parent_frame = joint.parent;
    t.child_frame = joint.child;
    t.transform = geometry::Transform3::fromIsometry(joint.origin.toIsometry());
    (void)tf_.setTransform(t, true);
  }
  if (config_.wheel_odom_tf) {
    // The odometry starts at identity, as the base's does.
    (void)tf_.setTransform({std::string(kOdomFrame), std::string(kBaseFrame), tf::TimePoint(0),
                            geometry::Transform3::identity()},
                           false);
  }
  metrics_["collisions"] = 0.0;
  metrics_["goals_reached"] = 0.0;
  metrics_["path_length_m"] = 0.0;
}

Harness::~Harness() = default;

void Harness::addStage(std::shared_ptr<Stage> stage) {
  if (!stage) throw std::invalid_argument("Harness::addStage: null stage");
  stages_.push_back(std::move(stage));
}

void Harness::setCommandSource(CommandSource source) {
  command_ = std::move(source);
}

double Harness::timeS() const {
  return static_cast<double>(world_.timeNs()) * 1e-9;
}

void Harness::step() {
  if (command_) world_.setCommand(command_(timeS(), *this));
  world_.step(config_.step_s);
  ++steps_;
  out_.clear();
  out_.time_ns = world_.timeNs();
  out_.scans = world_.takeScans();
  out_.depth = world_.takeDepthImages();
  out_.imu = world_.takeImu();
  out_.odometry = world_.takeOdometry();
  out_.events = world_.takeEvents();
  if (config_.wheel_odom_tf) {
    for (const auto& o : out_.odometry) {
      (void)tf_.setTransform({std::string(kOdomFrame), std::string(kBaseFrame),
                              tf::TimePoint(o.stamp_ns), planarTransform(o.pose)},
                             false);
    }
  }
  for (const auto& e : out_.events) {
    if (e.kind == simulation::EventKind::kCollision) metrics_["collisions"] += 1.0;
    if (e.kind == simulation::EventKind::kGoalReached) metrics_["goals_reached"] += 1.0;
  }
  const geometry::Pose2 pose = world_.truth().pose;
  metrics_["path_length_m"] += std::hypot(pose.x - last_true_pose_.x, pose.y - last_true_pose_.y);
  last_true_pose_ = pose;
  for (auto& stage : stages_)
    stage->onStep(out_, *this);
}

void Harness::runFor(double duration_s) {
  const std::int64_t end_ns = world_.timeNs() + std::llround(duration_s * 1e9);
  while (world_.timeNs() < end_ns)
    step();
}

}  // namespace amr::harness
