// DAPF in the simulated World (amr_simulation), closed loop, before the full-perception stack:
// the obstacle points are the World's lidar scans put into the map frame with the true pose,
// the tracks are the World's obstacle truth with a tracker's errors (a 1 s confirmation delay,
// position and velocity errors as first-order Gauss-Markov processes of 0.06 m and 0.06 m/s per
// axis, 0.5 s correlation; moving when the estimated speed exceeds 0.2 m/s, the tracker's
// moving_speed_mps), the path is the corridor's centre line, and the collision monitor
// (config/params/controller.yaml's zones) checks every command, as the amr_controller node does.
// Scenarios: moving_headon at 0.3 and 0.5 m/s, crossing, corridor_static, narrow_passage.
// AMR_MOVING_SIM_SEEDS=20 runs 20 seeds (the default is a few, to keep ctest short).

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/collision_monitor.hpp"
#include "amr/control/potential_field.hpp"
#include "amr/maps/map_io.hpp"
#include "amr/perception/obstacle_tracker.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/simulation/world.hpp"

namespace amr::control {
namespace {

std::string source(const std::string& relative) {
  return std::string(AMR_SOURCE_DIR) + "/" + relative;
}

// moving_headon with the same keyframe path (x 20 -> 6 -> 20) at speed_mps.
std::string headOnScenario(double speed_mps) {
  const double half_s = 14.0 / speed_mps;
  std::ostringstream name;
  name << "/tmp/amr_moving_sim_headon_" << static_cast<int>(speed_mps * 100) << "_"
       << static_cast<long>(::getpid()) << ".yaml";
  std::ofstream f(name.str());
  f << "name: moving_headon\ndescription: head-on box\nmap: " << source("config/maps/cim_lab.yaml")
    << "\nseed: 3\ntime_limit_s: 150.0\nstart: {x: 1.0, y: 0.0, yaw: 0.0}\n"
    << "goals:\n  - {x: 27.0, y: 0.0, yaw: 3.141592653589793}\ngoal_tolerance_m: 0.25\n"
    << "obstacles:\n  - name: animated_box\n"
    << "    shape: {type: box, size_x_m: 0.5, size_y_m: 0.5, height_m: 0.5}\n"
    << "    pose: {x: 20.0, y: 0.0}\n    motion:\n      type: keyframes\n      loop: true\n"
    << "      keyframes:\n        - {t_s: 0.0, x: 20.0, y: 0.0}\n"
    << "        - {t_s: " << half_s << ", x: 6.0, y: 0.0}\n"
    << "        - {t_s: " << 2 * half_s << ", x: 20.0, y: 0.0}\n";
  return name.str();
}

struct SimOptions {
  double eta_v = DapfParams{}.eta_v;
  bool static_tracks = false;  // also give the static obstacles as tracks, flagged moving
  double velocity_noise_mps = 0.06;
  double min_track_speed_mps = ControllerParams{}.min_track_speed_mps;
  double time_limit_s = 1e9;  // the scenario's time_limit_s unless shorter
};

struct SimResult {
  bool reached = false;
  int collisions = 0;
  double min_clearance_m = std::numeric_limits<double>::infinity();  // to anything
  double min_obstacle_clearance_m = std::numeric_limits<double>::infinity();
  double time_s = 0.0;
  double max_lateral_m = 0.0;  // |y| over the run
  int stops = 0;               // monitor stop cycles
  int escapes = 0;
  double wobble_mps = 0.0;  // sum of |change of the sent vy| over the cycles
};

// A first-order Gauss-Markov process of standard deviation sigma, correlation time tau_s.
struct GaussMarkov {
  Eigen::Vector2d value = Eigen::Vector2d::Zero();
  void step(std::mt19937_64& rng, double sigma, double tau_s, double dt_s) {
    const double a = std::exp(-dt_s / tau_s);
    std::normal_distribution<double> n(0.0, sigma * std::sqrt(1.0 - a * a));
    value = a * value + Eigen::Vector2d(n(rng), n(rng));
  }
};

std::vector<Eigen::Vector2d> outline(const simulation::ObstacleTruth& o) {
  std::vector<Eigen::Vector2d> pts;
  if (o.shape.kind != simulation::ShapeKind::kBox) return pts;
  const double hx = o.shape.size_x_m / 2;
  const double hy = o.shape.size_y_m / 2;
  for (double s = -1.0; s <= 1.0 + 1e-9; s += 0.05) {
    for (const Eigen::Vector2d& local : {Eigen::Vector2d(s * hx, hy), Eigen::Vector2d(s * hx, -hy),
                                         Eigen::Vector2d(hx, s * hy), Eigen::Vector2d(-hx, s * hy)})
      pts.push_back(o.pose.transformPoint(local));
  }
  return pts;
}

// No occupied map cell between a and b (every 2.5 cm): the lidar sees the obstacle.
bool lineOfSight(const maps::OccupancyGrid& map, const Eigen::Vector2d& a,
                 const Eigen::Vector2d& b) {
  const double length = (b - a).norm();
  const int steps = static_cast<int>(length / 0.025);
  for (int i = 1; i < steps; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
    const auto cell = map.worldToCell(p.x(), p.y());
    if (cell && map.at(cell->x, cell->y) == maps::OccupancyGrid::kOccupied) return false;
  }
  return true;
}

SimResult run(const std::string& scenario_file, std::uint64_t seed, const SimOptions& options) {
  simulation::ScenarioSpec scenario = simulation::loadScenario(scenario_file);
  scenario.seed = seed;
  simulation::WorldParams world_params;
  world_params.camera.enabled = false;
  world_params.imu.enabled = false;
  const robot_model::RobotModel model =
      robot_model::loadUrdfFile(source("config/robot/scout_mini.urdf"));
  simulation::World world(world_params, simulation::robotConfigFromModel(model),
                          maps::loadMap(scenario.map_yaml), scenario);
  constexpr double kDt = 0.05;

  ControllerParams params;
  params.min_track_speed_mps = options.min_track_speed_mps;
  DapfParams dapf;
  dapf.eta_v = options.eta_v;
  DapfController controller(params, dapf);
  CollisionMonitorParams monitor_params;
  const CollisionMonitor monitor(monitor_params);
  const FootprintDistance footprint(defaultFootprint());

  const geometry::Pose2 start = world.scenario().start;
  const geometry::Pose2 goal = world.scenario().goals.front();
  // The path: the corridor's centre line, around each static obstacle through the middle of
  // the wider gap (as a planner on the inflated costmap would go), every 0.05 m.
  const auto pathY = [&](double x) {
    double y = 0.0;
    for (const simulation::ObstacleSpec& o : world.scenario().obstacles) {
      if (o.motion.kind != simulation::MotionKind::kStatic || std::abs(o.pose.y) < 0.05) continue;
      const double side = o.pose.y > 0.0 ? -1.0 : 1.0;
      const double edge = o.pose.y + side * o.shape.boundingRadius();
      const double mid = 0.5 * (edge + side * 1.0);
      const double dx = std::abs(x - o.pose.x);
      const double w = dx < 0.8 ? 1.0 : dx < 2.0 ? (2.0 - dx) / 1.2 : 0.0;
      y += w * mid;
    }
    return y;
  };
  std::vector<Pose2> path;
  const int n = static_cast<int>(std::ceil((goal.x - start.x) / 0.05));
  for (int i = 0; i <= n; ++i) {
    const double x = start.x + (goal.x - start.x) * i / n;
    const double next = start.x + (goal.x - start.x) * (i + 1) / n;
    path.push_back({x, pathY(x), i == n ? goal.yaw : std::atan2(pathY(next) - pathY(x), next - x)});
  }
  controller.setPath(path);

  // Occupied map cells near the corridor, for the clearance to anything.
  std::vector<Eigen::Vector2d> walls;
  const maps::OccupancyGrid& map = world.map();
  for (std::uint32_t y = 0; y < map.height; ++y) {
    for (std::uint32_t x = 0; x < map.width; ++x) {
      if (map.at(x, y) != maps::OccupancyGrid::kOccupied) continue;
      const maps::Point2 c = map.cellToWorld(x, y);
      if (std::abs(c.y) < 2.0) walls.emplace_back(c.x, c.y);
    }
  }

  std::mt19937_64 rng(seed * 7919 + 11);
  struct TrackState {
    double seen_s = 0.0;
    GaussMarkov position;
    GaussMarkov velocity;
  };
  std::vector<TrackState> track_states(world.obstacles().size());
  std::vector<std::vector<Eigen::Vector2d>> clouds(world.robot().lidars.size());
  double cloud_time_s = -1e9;
  Twist2 command;
  double t = 0.0;

  SimResult result;
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::Vector2d> body_points;
  std::vector<perception::Track> tracks;
  const double dt = kDt;
  while (t < std::min(options.time_limit_s, scenario.time_limit_s)) {
    world.setCommand(command);
    world.step(dt);
    t += dt;
    const simulation::RobotTruth truth = world.truth();
    world.takeOdometry();
    for (const simulation::SimEvent& e : world.takeEvents()) {
      if (e.kind == simulation::EventKind::kCollision) ++result.collisions;
      if (e.kind == simulation::EventKind::kGoalReached) result.reached = true;
    }
    // Scans into the map frame with the true pose.
    for (const simulation::LaserScanData& scan : world.takeScans()) {
      for (std::size_t i = 0; i < world.robot().lidars.size(); ++i) {
        const simulation::LidarMount& mount = world.robot().lidars[i];
        if (mount.frame_id != scan.frame_id) continue;
        const Eigen::Vector2d origin = mount.base_to_sensor.translation().head<2>();
        const Eigen::Matrix2d rot = mount.base_to_sensor.linear().topLeftCorner<2, 2>();
        clouds[i].clear();
        for (std::size_t k = 0; k < scan.ranges_m.size(); ++k) {
          const double r = scan.ranges_m[k];
          if (!std::isfinite(r) || r < scan.range_min_m || r > scan.range_max_m) continue;
          const double a = scan.angle_min_rad + static_cast<double>(k) * scan.angle_increment_rad;
          const Eigen::Vector2d body =
              origin + rot * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
          clouds[i].push_back(truth.pose.transformPoint(body));
        }
        cloud_time_s = t;
      }
    }
    points.clear();
    for (const auto& c : clouds)
      points.insert(points.end(), c.begin(), c.end());

    // Tracks: truth with a tracker's delay and errors.
    tracks.clear();
    const std::vector<simulation::ObstacleTruth> obstacles = world.obstacles();
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const simulation::ObstacleTruth& o = obstacles[i];
      TrackState& s = track_states[i];
      const Eigen::Vector2d position(o.pose.x, o.pose.y);
      const bool visible = (position - truth.pose.translation()).norm() < 8.0 &&
                           lineOfSight(map, truth.pose.translation(), position);
      s.seen_s = visible ? s.seen_s + dt : 0.0;
      s.position.step(rng, 0.06, 0.5, dt);
      s.velocity.step(rng, options.velocity_noise_mps, 0.5, dt);
      if (s.seen_s < 1.0) continue;
      const bool is_moving = o.velocity_mps.norm() > 1e-6;
      if (!is_moving && !options.static_tracks) continue;
      perception::Track track;
      track.position_m = position + s.position.value;
      track.velocity_mps = o.velocity_mps + s.velocity.value;
      track.radius_m = o.shape.boundingRadius();
      track.confirmed = true;
      // The tracker's moving_speed_mps; static_tracks: static ones misflagged moving.
      track.moving = !is_moving || track.velocity_mps.norm() > 0.2;
      tracks.push_back(track);
    }

    controller.setState(truth.pose, truth.twist_body);
    controller.setObstacles(points);
    controller.setTracks(std::span<const perception::Track>(tracks));
    const ControlOutput out = controller.update(dt);
    body_points.clear();
    const geometry::Pose2 inverse = truth.pose.inverse();
    for (const Eigen::Vector2d& p : points)
      body_points.push_back(inverse.transformPoint(p));
    const MonitorResult checked = monitor.check(out.twist, body_points, t - cloud_time_s);
    if (checked.state == MonitorState::kStop) ++result.stops;
    result.wobble_mps += std::abs(checked.twist.vy - command.vy);
    command = checked.twist;
    result.escapes = std::max(result.escapes, out.escapes);

    // Clearance to anything (true shapes and the map's occupied cells).
    for (const simulation::ObstacleTruth& o : obstacles) {
      double d = std::numeric_limits<double>::infinity();
      if (o.shape.kind == simulation::ShapeKind::kBox) {
        for (const Eigen::Vector2d& p : outline(o))
          d = std::min(d, footprint.query(inverse.transformPoint(p)).distance_m);
      } else {
        d = footprint.query(inverse.transformPoint(Eigen::Vector2d(o.pose.x, o.pose.y)))
                .distance_m -
            o.shape.radius_m;
      }
      result.min_obstacle_clearance_m = std::min(result.min_obstacle_clearance_m, d);
    }
    result.min_clearance_m = std::min(result.min_clearance_m, result.min_obstacle_clearance_m);
    for (const Eigen::Vector2d& w : walls) {
      if ((w - truth.pose.translation()).squaredNorm() > 1.5 * 1.5) continue;
      result.min_clearance_m = std::min(
          result.min_clearance_m, footprint.query(inverse.transformPoint(w)).distance_m - 0.025);
    }
    result.max_lateral_m = std::max(result.max_lateral_m, std::abs(truth.pose.y));
    if (std::getenv("AMR_MOVING_SIM_TRACE") != nullptr && std::fmod(t + 1e-6, 0.5) < dt - 1e-6) {
      const ForceTerms& f = out.forces;
      std::printf(
          "  t %5.1f pose (%.2f %.2f %.2f) cmd (%.2f %.2f %.2f) %s/%s clr %.2f lg (%.2f %.2f) "
          "att (%.2f %.2f) rep (%.2f %.2f) repg (%.2f %.2f) dperp (%.2f %.2f) dal (%.2f %.2f) "
          "esc (%.2f %.2f) tracks %zu\n",
          t, truth.pose.x, truth.pose.y, truth.pose.yaw, command.vx, command.vy, command.wz,
          std::string(toString(out.status)).c_str(), std::string(toString(checked.reason)).c_str(),
          out.min_clearance_m, out.local_goal_m.x(), out.local_goal_m.y(),
          f.attraction_local.x() + f.attraction_goal.x(),
          f.attraction_local.y() + f.attraction_goal.y(), f.repulsion.x(), f.repulsion.y(),
          f.repulsion_goal.x(), f.repulsion_goal.y(), f.dynamic_perpendicular.x(),
          f.dynamic_perpendicular.y(), f.dynamic_along.x(), f.dynamic_along.y(), f.escape.x(),
          f.escape.y(), tracks.size());
    }
    if (out.status == ControlStatus::kGoalReached || result.reached) {
      result.reached = true;
      break;
    }
  }
  result.time_s = t;
  return result;
}

int seeds() {
  const char* env = std::getenv("AMR_MOVING_SIM_SEEDS");
  return env != nullptr ? std::max(1, std::atoi(env)) : 3;
}

struct Tally {
  int passed = 0;
  int collision_free = 0;
  double clearance_sum_m = 0.0;
  int collisions = 0;
};

Tally runSeeds(const std::string& label, const std::string& scenario, const SimOptions& options,
               double required_clearance_m) {
  Tally tally;
  for (int seed = 1; seed <= seeds(); ++seed) {
    const SimResult r = run(scenario, static_cast<std::uint64_t>(seed), options);
    std::printf(
        "%-22s eta_v %.1f seed %2d: goal %d collisions %d clearance %.3f m (obstacle %.3f) "
        "time %.1f s max|y| %.2f stops %d escapes %d\n",
        label.c_str(), options.eta_v, seed, r.reached, r.collisions, r.min_clearance_m,
        r.min_obstacle_clearance_m, r.time_s, r.max_lateral_m, r.stops, r.escapes);
    if (r.collisions == 0) ++tally.collision_free;
    if (r.reached && r.collisions == 0 && r.min_clearance_m >= required_clearance_m) ++tally.passed;
    tally.clearance_sum_m += r.min_clearance_m;
    tally.collisions += r.collisions;
  }
  std::printf("%-22s eta_v %.1f: %d/%d pass, %d collision-free, mean clearance %.3f m\n",
              label.c_str(), options.eta_v, tally.passed, seeds(), tally.collision_free,
              tally.clearance_sum_m / seeds());
  std::fflush(stdout);
  return tally;
}

double meanWobble(const std::string& scenario, const SimOptions& options) {
  double sum = 0.0;
  for (int seed = 1; seed <= seeds(); ++seed)
    sum += run(scenario, static_cast<std::uint64_t>(seed), options).wobble_mps;
  return sum / seeds();
}

TEST(MovingSim, HeadOnBoxPassesMoreOftenThanTheStaticDapf) {
  // The 2 m corridor leaves 0.75 m beside the 0.5 m box for the 0.57 m wide robot: at best
  // 0.09 m on each side, so the clearance is reported, not asserted against 0.15 m.
  for (const double speed : {0.3, 0.5}) {
    const std::string scenario = headOnScenario(speed);
    char label[32];
    std::snprintf(label, sizeof label, "headon %.1f m/s", speed);
    const Tally dynamic = runSeeds(label, scenario, {}, 0.0);
    const Tally still = runSeeds(label, scenario, {.eta_v = 0.0}, 0.0);
    // Reached without a collision: at 0.3 m/s the static DAPF backs off in front of the box
    // for the whole 150 s (no collision, no goal), at 0.5 m/s it is run over.
    EXPECT_GT(dynamic.passed, still.passed) << label;
    std::remove(scenario.c_str());
  }
}

// Known to fail (docs/control.md, Left): the person walks into the robot's side while it
// crosses the 0.5 m strip; the track comes about 1 s after the person enters the corridor.
TEST(MovingSim, DISABLED_CrossingWithoutCollision) {
  const Tally t = runSeeds("crossing", source("config/scenarios/crossing.yaml"), {}, 0.0);
  EXPECT_EQ(t.collision_free, seeds());
}

TEST(MovingSim, StaticScenariosPass) {
  for (const char* name : {"corridor_static", "narrow_passage"}) {
    const Tally t =
        runSeeds(name, source(std::string("config/scenarios/") + name + ".yaml"), {}, 0.0);
    EXPECT_EQ(t.passed, seeds()) << name;
  }
}

TEST(MovingSim, StaticObstaclesMisflaggedMovingDoNotMakeItWobble) {
  // corridor_static with its four static obstacles given as tracks flagged moving, with the
  // tracker's velocity noise (RMS 0.085 m/s): min_track_speed_mps (0.15) drops nearly all, so
  // the command's sideways changes stay near those of the run without tracks (5.8 against 8.9
  // m/s summed over a run, 10 seeds); with no threshold the velocity term pushes the robot
  // about (45 on 2026-12-17; 14.8 since the refuge and the monitor's track points of
  // 2026-12-18, which take some of the misflagged tracks' pushes away).
  const std::string scenario = source("config/scenarios/corridor_static.yaml");
  const double none = meanWobble(scenario, {});
  const double kept = meanWobble(scenario, {.static_tracks = true});
  const double unfiltered =
      meanWobble(scenario, {.static_tracks = true, .min_track_speed_mps = 0.0});
  std::printf("wobble (sum |dvy|): no tracks %.2f, misflagged %.2f, misflagged unfiltered %.2f\n",
              none, kept, unfiltered);
  EXPECT_LT(kept, 2.0 * none);
  EXPECT_GT(unfiltered, 1.5 * kept);
}

}  // namespace
}  // namespace amr::control
