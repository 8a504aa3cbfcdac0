// amr_run_report: records a navigation run from the graph (/map, every /plan, sim/ground_truth,
// sim/obstacles, /tracked_obstacles brought into the map frame, sim/events, navigate/status) and,
// when it is stopped (SIGINT, SIGTERM), writes run.png and run.json into output_dir with
// amr_report. With cpu_parent_pid it also measures the CPU of that process's children (the nodes
// of `amr launch`) from /proc between its start and its stop, leaving out cpu_exclude (the
// simulator). For the demo and for measurements; navigation nodes never read sim/*.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/report/draw.hpp"
#include "amr/report/proc_cpu.hpp"
#include "amr/report/run_report.hpp"
#include "amr/robot_model/footprint.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/runtime/config_path.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/conversions.hpp"
#include "amr/tf_ros/transform_listener.hpp"

namespace {

namespace ar = amr::report;
using NavState = amr::msg::NavigationStatusConstants;
using Shape = amr::msg::SimObstacleConstants;
using Event = amr::msg::SimEventConstants;

const char* stateName(std::uint8_t s) {
  switch (s) {
    case NavState::IDLE:
      return "IDLE";
    case NavState::ACCEPTED:
      return "ACCEPTED";
    case NavState::PLANNING:
      return "PLANNING";
    case NavState::FOLLOWING:
      return "FOLLOWING";
    case NavState::RECOVERING:
      return "RECOVERING";
    case NavState::SUCCEEDED:
      return "SUCCEEDED";
    case NavState::FAILED:
      return "FAILED";
    case NavState::CANCELED:
      return "CANCELED";
    case NavState::REJECTED:
      return "REJECTED";
    default:
      return "UNKNOWN";
  }
}

// Conversions, in one place.
ar::ObstacleState fromMsg(const amr::msg::SimObstacle& o) {
  ar::ObstacleState s;
  s.name = std::string(amr::dds::view(o.name));
  s.shape = o.shape == Shape::BOX ? ar::ObstacleShape::kBox : ar::ObstacleShape::kCircle;
  s.x_m = o.pose.position.x;
  s.y_m = o.pose.position.y;
  s.yaw_rad = amr::tf_ros::yawFromQuaternionMsg(o.pose.orientation);
  if (!std::isfinite(s.yaw_rad)) s.yaw_rad = 0.0;
  s.size_x_m = o.size.x;
  s.size_y_m = o.size.y;
  return s;
}

ar::TimedPose fromMsg(const amr::msg::Odometry& m) {
  const double yaw = amr::tf_ros::yawFromQuaternionMsg(m.pose.pose.orientation);
  return {amr::toSeconds(m.header.stamp), m.pose.pose.position.x, m.pose.pose.position.y,
          std::isfinite(yaw) ? yaw : 0.0};
}

amr::maps::OccupancyGrid fromMsg(const amr::msg::OccupancyGrid& m) {
  amr::maps::OccupancyGrid g;
  g.resolution_m = m.info.resolution;
  g.width = m.info.width;
  g.height = m.info.height;
  g.origin = {m.info.origin.position.x, m.info.origin.position.y, 0.0};
  const auto data = amr::dds::view(m.data);
  g.data.assign(data.begin(), data.end());
  return g;
}

class RunReport {
 public:
  struct Params {
    std::string output_dir;
    std::string global_frame = "map";
    std::string robot_description_file = "config/robot/scout_mini.urdf";
    std::int64_t cpu_parent_pid = 0;
    std::vector<std::string> cpu_exclude = {"amr_simulator"};
    std::int32_t pixels_per_cell = 2;

    std::vector<std::string> validate() const {
      std::vector<std::string> errors;
      if (output_dir.empty()) errors.emplace_back("output_dir must be set");
      if (robot_description_file.empty()) errors.emplace_back("robot_description_file is empty");
      return errors;
    }
  };

  static void declareParams(amr::params::Registry& r, Params& p) {
    r.declare("output_dir", p.output_dir,
              {.description = "folder for run.png and run.json (created if missing)"});
    r.declare("global_frame", p.global_frame,
              {.description = "the picture's frame: the map's, the plans' and the truth's"});
    r.declare("robot_description_file", p.robot_description_file,
              {.description = "URDF whose collision shapes give the footprint for the clearance "
                              "(as the simulator's collisions); relative paths are tried against "
                              "the working directory, then the repository"});
    r.declare("cpu_parent_pid", p.cpu_parent_pid,
              {.description = "measure the CPU of this process's children (amr launch's nodes) "
                              "from /proc; 0: no CPU figure",
               .min = 0.0,
               .max = 4194304.0});
    r.declare("cpu_exclude", p.cpu_exclude,
              {.description = "process names (comm) left out of the CPU figure"});
    r.declare("pixels_per_cell", p.pixels_per_cell,
              {.description = "picture pixels per map cell", .min = 1.0, .max = 16.0});
  }

  RunReport(amr::Node& node, const Params& p)
      : node_(node), p_(p), listener_(node, buffer_), started_(std::chrono::steady_clock::now()) {
    try {
      const auto model = amr::robot_model::loadUrdfFile(
          amr::resolveConfigPath(p.robot_description_file, AMR_SOURCE_DIR));
      footprint_ = amr::robot_model::footprintPolygon(model);
    } catch (const amr::robot_model::RobotModelError& e) {
      throw amr::ConfigError(std::string("robot_description_file: ") + e.what());
    }
    std::error_code ec;
    std::filesystem::create_directories(p.output_dir, ec);
    if (!std::filesystem::is_directory(p.output_dir))
      throw amr::ConfigError("output_dir '" + p.output_dir + "' is not a folder we can create");
    cpu_before_ = navigationProcesses();

    namespace T = amr::topics;
    subs_.push_back(node.createSubscription<amr::msg::OccupancyGrid>(
        T::kMap.name, T::kMap.qos.reader,
        [this](const amr::msg::OccupancyGrid& m, const amr::dds::SampleInfo&) {
          run_.map = fromMsg(m);
        }));
    subs_.push_back(node.createSubscription<amr::msg::Path>(
        T::kPlan.name, T::kPlan.qos.reader,
        [this](const amr::msg::Path& m, const amr::dds::SampleInfo&) {
          ar::PlanSnapshot plan{amr::toSeconds(m.header.stamp), {}};
          for (const auto& pose : amr::dds::view(m.poses))
            plan.points.emplace_back(pose.pose.position.x, pose.pose.position.y);
          run_.plans.push_back(std::move(plan));
        }));
    subs_.push_back(node.createSubscription<amr::msg::Odometry>(
        T::kSimGroundTruth.name, T::kSimGroundTruth.qos.reader,
        [this](const amr::msg::Odometry& m, const amr::dds::SampleInfo&) {
          const ar::TimedPose pose = fromMsg(m);
          if (run_.truth.empty() || pose.t_s > run_.truth.back().t_s) run_.truth.push_back(pose);
        }));
    subs_.push_back(node.createSubscription<amr::msg::SimObstacleArray>(
        T::kSimObstacles.name, T::kSimObstacles.qos.reader,
        [this](const amr::msg::SimObstacleArray& m, const amr::dds::SampleInfo&) {
          ar::ObstacleSnapshot snap{amr::toSeconds(m.header.stamp), {}};
          for (const auto& o : amr::dds::view(m.obstacles))
            snap.obstacles.push_back(fromMsg(o));
          run_.obstacles.push_back(std::move(snap));
        }));
    subs_.push_back(node.createSubscription<amr::msg::TrackedObstacleArray>(
        T::kTrackedObstacles.name, T::kTrackedObstacles.qos.reader,
        [this](const amr::msg::TrackedObstacleArray& m, const amr::dds::SampleInfo&) {
          onTracks(m);
        }));
    subs_.push_back(node.createSubscription<amr::msg::SimEvent>(
        T::kSimEvents.name, T::kSimEvents.qos.reader,
        [this](const amr::msg::SimEvent& e, const amr::dds::SampleInfo&) {
          const double t_s = amr::toSeconds(e.header.stamp);
          if (e.kind == Event::COLLISION) {
            run_.collisions.push_back({t_s, std::string(amr::dds::view(e.detail)),
                                       e.robot_pose.position.x, e.robot_pose.position.y});
          } else if (e.kind == Event::GOAL_REACHED && !run_.goal_reached_t_s) {
            run_.goal_reached_t_s = t_s;
          }
        }));
    subs_.push_back(node.createSubscription<amr::msg::NavigationStatus>(
        T::kNavigationStatus.name, T::kNavigationStatus.qos.reader,
        [this](const amr::msg::NavigationStatus& s, const amr::dds::SampleInfo&) {
          if (s.state == NavState::IDLE) return;
          run_.outcome = stateName(s.state);
          run_.reason = std::string(amr::dds::view(s.reason));
          run_.elapsed_s = s.elapsed_s;
          run_.goal = Eigen::Vector2d(s.target.pose.position.x, s.target.pose.position.y);
        }));
  }

  RunReport(const RunReport&) = delete;
  RunReport& operator=(const RunReport&) = delete;

  // Stopped: the files. Nothing may escape a destructor; a failure is logged.
  ~RunReport() {
    try {
      write();
    } catch (const std::exception& e) {
      node_.log().error("cannot write the run report: {}", e.what());
    }
  }

 private:
  void onTracks(const amr::msg::TrackedObstacleArray& m) {
    const std::string frame(amr::dds::view(m.header.frame_id));
    const double t_s = amr::toSeconds(m.header.stamp);
    const auto t = buffer_.lookup(p_.global_frame, frame, amr::tf::kLatestTime);
    if (!t.ok()) return;  // before localization: nothing to draw it on
    const amr::geometry::Transform3& to_map = t.value().transform;
    for (const auto& o : amr::dds::view(m.obstacles)) {
      const Eigen::Vector3d p =
          to_map.apply(Eigen::Vector3d(o.pose.position.x, o.pose.position.y, 0.0));
      run_.tracks.push_back({t_s, o.id, p.x(), p.y(), o.radius, o.moving});
    }
  }

  std::vector<ar::ProcStat> navigationProcesses() const {
    std::vector<ar::ProcStat> out;
    if (p_.cpu_parent_pid <= 0) return out;
    for (auto& s : ar::childProcesses(static_cast<pid_t>(p_.cpu_parent_pid))) {
      bool excluded = false;
      for (const auto& name : p_.cpu_exclude)
        excluded = excluded || s.comm == name;
      if (!excluded) out.push_back(std::move(s));
    }
    return out;
  }

  void write() {
    if (p_.cpu_parent_pid > 0) {
      const auto after = navigationProcesses();
      const double wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
      const double ticks_per_s = static_cast<double>(::sysconf(_SC_CLK_TCK));
      run_.cpu_percent = ar::cpuPercent(cpu_before_, after, wall_s, ticks_per_s);
      for (const auto& s : after)
        node_.log().info("cpu: {} {:.1f} % of one core", s.comm,
                         ar::cpuPercent(cpu_before_, {s}, wall_s, ticks_per_s));
      node_.log().info("cpu: {} navigation processes together {:.1f} % of one core over {:.1f} s",
                       after.size(), *run_.cpu_percent, wall_s);
    }
    const ar::RunSummary summary = ar::summarize(run_, footprint_);
    const std::filesystem::path dir(p_.output_dir);
    const std::string json_path = (dir / "run.json").string();
    std::ofstream(json_path) << ar::toJson(summary);
    ar::DrawParams draw;
    draw.pixels_per_cell = p_.pixels_per_cell;
    const std::string png_path = (dir / "run.png").string();
    std::string error;
    if (!ar::writePng(png_path, ar::drawRun(run_, summary, footprint_, draw), &error))
      node_.log().error("{}", error);
    node_.log().info(
        "run: {} ({} truth samples, {} plans, {} obstacle snapshots, {} track points): {} and {}",
        summary.outcome.empty() ? "no navigator status" : summary.outcome, run_.truth.size(),
        run_.plans.size(), run_.obstacles.size(), run_.tracks.size(), png_path, json_path);
  }

  amr::Node& node_;
  Params p_;
  amr::tf::TransformBuffer buffer_;
  amr::tf_ros::TransformListener listener_;
  std::vector<Eigen::Vector2d> footprint_;
  ar::RunRecord run_;
  std::chrono::steady_clock::time_point started_;
  std::vector<ar::ProcStat> cpu_before_;
  std::vector<std::shared_ptr<amr::dds::SubscriptionBase>> subs_;
};

}  // namespace

int main(int argc, char** argv) {
  return amr::runNode<RunReport>(
      argc, argv, "run_report",
      "records a navigation run (map, plans, truth, tracks, events, status) and writes its "
      "picture and JSON summary when stopped");
}
