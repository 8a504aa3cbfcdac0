#include "amr/simulation/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "amr/geometry/angles.hpp"
#include "amr/kinematics/mecanum.hpp"
#include "noise.hpp"
#include "raycast.hpp"

namespace amr::simulation {

std::string_view toString(EventKind kind) {
  switch (kind) {
    case EventKind::kCollision:
      return "collision";
    case EventKind::kGoalReached:
      return "goal_reached";
    case EventKind::kCommandTimeout:
      return "command_timeout";
  }
  return "?";
}

namespace {

using detail::kInf;
using geometry::Pose2;
using geometry::Twist2;

constexpr double kNsPerS = 1e9;
constexpr float kHitIntensity = 47.0F;           // a typical RPLIDAR quality value
constexpr double kContactReleaseMarginM = 0.02;  // a contact ends once this far from everything
constexpr int kContactBisections = 12;           // locates the contact to ~dt / 4096
constexpr int kNoHit = -2;
constexpr int kHitWall = -1;
constexpr std::size_t kMaxColumnCulledSolids = 64;  // one bit per solid in a column mask
constexpr std::size_t kBeamsPerObstacleUpdate = 8;  // moving obstacles during a scan
constexpr double kLidarObstacleMarginM = 2.0;       // obstacle travel during one scan

std::int64_t secondsToNs(double s) {
  return std::llround(s * kNsPerS);
}

// Sample k of a fixed-rate sensor is due at phase + k / rate (k >= 1), computed from k each
// time in integer nanoseconds, so sample times never drift.
struct SampleClock {
  double period_ns = 0.0;
  std::int64_t phase_ns = 0;
  std::int64_t k = 1;
  bool enabled = false;

  std::int64_t next() const { return phase_ns + std::llround(static_cast<double>(k) * period_ns); }
};

SampleClock makeClock(double rate_hz, double phase_fraction, bool enabled) {
  SampleClock c;
  c.period_ns = kNsPerS / rate_hz;
  c.phase_ns = std::llround(phase_fraction * c.period_ns);
  c.enabled = enabled;
  return c;
}

double yawOf(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.rotation();
  return std::atan2(r(1, 0), r(0, 0));
}

struct LidarModel {
  std::string frame_id;
  Pose2 mount;                   // sensor in base_footprint (planar)
  double plane_z_m = 0.0;        // scan plane above the floor
  std::vector<double> beam_cos;  // beam directions in the base frame
  std::vector<double> beam_sin;
  std::vector<std::uint8_t> blocked;
  float angle_min_rad = 0.0F;
  float angle_max_rad = 0.0F;
  SampleClock clock;
  // The scan being acquired: it started at this time and body pose.
  std::int64_t scan_start_ns = 0;
  Pose2 scan_start_pose;
};

struct CameraModel {
  std::string frame_id;
  Eigen::Vector3d origin_base = Eigen::Vector3d::Zero();  // optical centre in base_footprint
  std::vector<Eigen::Vector3d> pixel_dirs;  // base frame, scaled so the optical z is 1
  // Level camera: the pixels of one column share their horizontal direction, so the walls are
  // found by one 2D cast per column (column_dirs, unit, base frame) and each pixel only scales
  // the distance by 1 / |horizontal part| (pixel_inv_xy).
  bool columns_coherent = false;
  std::vector<Eigen::Vector2d> column_dirs;
  std::vector<double> pixel_inv_xy;
  std::vector<double> column_max_xy;  // largest |horizontal part| in the column
  double max_dir_norm = 1.0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  SampleClock clock;
};

LidarModel makeLidar(const LidarMount& mount, const LidarParams& p, double base_height_m,
                     double phase_fraction) {
  LidarModel m;
  m.frame_id = mount.frame_id;
  const Eigen::Vector3d t = mount.base_to_sensor.translation();
  m.mount = {t.x(), t.y(), geometry::normalizeAngle(yawOf(mount.base_to_sensor))};
  m.plane_z_m = base_height_m + t.z();
  const auto beams = static_cast<std::size_t>(
      std::max<long long>(1, std::llround(geometry::kTwoPi / p.angle_increment_rad)));
  m.beam_cos.resize(beams);
  m.beam_sin.resize(beams);
  m.blocked.assign(beams, 0);
  for (std::size_t i = 0; i < beams; ++i) {
    const double a = -geometry::kPi + static_cast<double>(i) * p.angle_increment_rad;
    m.beam_cos[i] = std::cos(a + m.mount.yaw);
    m.beam_sin[i] = std::sin(a + m.mount.yaw);
    const double wrapped = geometry::normalizeAngle(a);
    for (const auto& [from, to] : mount.blocked_sectors_rad) {
      if ((a >= from && a <= to) || (wrapped >= from && wrapped <= to)) m.blocked[i] = 1;
    }
  }
  m.angle_min_rad = static_cast<float>(-geometry::kPi);
  m.angle_max_rad =
      static_cast<float>(-geometry::kPi + static_cast<double>(beams - 1) * p.angle_increment_rad);
  m.clock = makeClock(p.rate_hz, phase_fraction, p.enabled);
  return m;
}

CameraModel makeCamera(const CameraMount& mount, const CameraParams& p, double base_height_m,
                       double phase_fraction) {
  CameraModel m;
  m.frame_id = mount.frame_id;
  const auto w = static_cast<std::size_t>(p.width_px);
  const auto h = static_cast<std::size_t>(p.height_px);
  m.fx = 0.5 * p.width_px / std::tan(0.5 * p.hfov_rad);
  m.fy = 0.5 * p.height_px / std::tan(0.5 * p.vfov_rad);
  m.cx = 0.5 * (p.width_px - 1);
  m.cy = 0.5 * (p.height_px - 1);
  m.origin_base = mount.base_to_optical.translation() + Eigen::Vector3d(0.0, 0.0, base_height_m);
  const Eigen::Matrix3d r = mount.base_to_optical.rotation();
  m.pixel_dirs.resize(w * h);
  m.pixel_inv_xy.resize(w * h);
  m.column_dirs.resize(w);
  m.column_max_xy.assign(w, 0.0);
  m.columns_coherent = true;
  m.max_dir_norm = 0.0;
  for (std::size_t u = 0; u < w; ++u) {
    for (std::size_t v = 0; v < h; ++v) {
      const Eigen::Vector3d d = r * Eigen::Vector3d((static_cast<double>(u) - m.cx) / m.fx,
                                                    (static_cast<double>(v) - m.cy) / m.fy, 1.0);
      const std::size_t k = v * w + u;
      m.pixel_dirs[k] = d;
      m.max_dir_norm = std::max(m.max_dir_norm, d.norm());
      const double xy = std::hypot(d.x(), d.y());
      if (xy < 1e-6) {
        m.columns_coherent = false;
        continue;
      }
      m.pixel_inv_xy[k] = 1.0 / xy;
      m.column_max_xy[u] = std::max(m.column_max_xy[u], xy);
      const Eigen::Vector2d unit(d.x() / xy, d.y() / xy);
      if (v == 0) {
        m.column_dirs[u] = unit;
      } else {
        const Eigen::Vector2d& c = m.column_dirs[u];
        if (std::abs(c.x() * unit.y() - c.y() * unit.x()) > 1e-9 || c.dot(unit) <= 0.0) {
          m.columns_coherent = false;
        }
      }
    }
  }
  m.clock = makeClock(p.rate_hz, phase_fraction, p.enabled);
  return m;
}

// Scenario specs built in code (tests, benchmarks) skip the file checks: the same rules here.
std::vector<std::string> scenarioErrors(const ScenarioSpec& s) {
  std::vector<std::string> errors;
  if (!s.start.isFinite()) errors.emplace_back("start must be finite");
  if (!(s.goal_tolerance_m > 0.0)) errors.emplace_back("goal_tolerance_m must be > 0");
  for (std::size_t i = 0; i < s.goals.size(); ++i) {
    if (!s.goals[i].isFinite()) errors.push_back("goals[" + std::to_string(i) + "] must be finite");
  }
  for (const ObstacleSpec& o : s.obstacles) {
    const std::string where = "obstacle '" + o.name + "' ";
    const ShapeSpec& sh = o.shape;
    const bool box = sh.kind == ShapeKind::kBox;
    const bool sized = box ? (sh.size_x_m > 0.0 && sh.size_y_m > 0.0 && sh.height_m > 0.0 &&
                              std::isfinite(sh.size_x_m + sh.size_y_m + sh.height_m))
                           : (sh.radius_m > 0.0 && std::isfinite(sh.radius_m) &&
                              (sh.kind == ShapeKind::kSphere ||
                               (sh.height_m > 0.0 && std::isfinite(sh.height_m))));
    if (!sized) errors.push_back(where + "shape sizes must be finite and > 0");
    if (!(sh.z_min_m >= 0.0) || !std::isfinite(sh.z_min_m)) {
      errors.push_back(where + "z_min_m must be finite and >= 0");
    }
    if (!o.pose.isFinite()) errors.push_back(where + "pose must be finite");
    const MotionSpec& m = o.motion;
    if (!std::isfinite(m.start_time_s)) errors.push_back(where + "start_time_s must be finite");
    switch (m.kind) {
      case MotionKind::kStatic:
        break;
      case MotionKind::kKeyframes:
        if (m.keyframes.empty()) errors.push_back(where + "needs keyframes");
        for (std::size_t k = 0; k < m.keyframes.size(); ++k) {
          if (!m.keyframes[k].pose.isFinite() || !std::isfinite(m.keyframes[k].t_s) ||
              (k > 0 && !(m.keyframes[k].t_s > m.keyframes[k - 1].t_s))) {
            errors.push_back(where + "keyframes must be finite with increasing times");
            break;
          }
        }
        break;
      case MotionKind::kWaypoints: {
        bool finite = m.waypoints.size() >= 2;
        for (const auto& w : m.waypoints)
          finite = finite && w.allFinite();
        if (!finite || !(m.speed_mps > 0.0) || !std::isfinite(m.speed_mps)) {
          errors.push_back(where + "needs >= 2 finite waypoints and speed_mps > 0");
        }
        break;
      }
      case MotionKind::kConstantVelocity:
        if (!m.velocity_mps.allFinite() || !std::isfinite(m.repeat_period_s) ||
            m.repeat_period_s < 0.0) {
          errors.push_back(where + "velocity_mps and repeat_period_s must be finite (period >= 0)");
        }
        break;
    }
  }
  return errors;
}

std::string joinErrors(const std::string& what, const std::vector<std::string>& errors) {
  std::string text = what;
  for (const auto& e : errors)
    text += " " + e + ";";
  return text;
}

}  // namespace

struct World::Impl {
  Impl(const WorldParams& p, const RobotConfig& r, maps::OccupancyGrid m, const ScenarioSpec& s)
      : params(p),
        robot(r),
        map(std::move(m)),
        scenario(s),
        grid(map),
        kinematics(r.wheels),
        odometry(p.odometry.covariance),
        noise(s.seed) {}

  // Parameters and world description.
  WorldParams params;
  RobotConfig robot;
  maps::OccupancyGrid map;
  std::vector<std::string> scenario_warnings;
  ScenarioSpec scenario;
  detail::GridMask grid;
  kinematics::MecanumKinematics kinematics;
  kinematics::VelocityLimits limits;
  kinematics::WheelOdometry odometry;
  detail::Noise noise;
  double half_length_m = 0.0;
  double half_width_m = 0.0;
  std::int64_t timeout_ns = 0;
  std::int64_t max_step_ns = 10'000'000;

  // State.
  std::int64_t time_ns = 0;
  Pose2 pose;
  Twist2 twist;
  Twist2 command;
  bool has_command = false;
  bool timed_out = false;
  std::int64_t last_command_ns = 0;
  std::uint64_t rejected = 0;
  bool in_collision = false;
  std::size_t next_goal = 0;
  std::vector<ObstacleTruth> obstacle_truth;
  std::vector<detail::Solid> solids;

  // Sensors.
  std::vector<LidarModel> lidars;
  std::vector<CameraModel> cameras;
  SampleClock imu_clock;
  SampleClock odom_clock;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Twist2 imu_previous_twist;
  std::int64_t imu_previous_ns = 0;
  Eigen::Vector4d wheel_true_rad = Eigen::Vector4d::Zero();
  Eigen::Vector4d wheel_true_at_sample_rad = Eigen::Vector4d::Zero();
  Eigen::Vector4d wheel_encoder_rad = Eigen::Vector4d::Zero();
  Eigen::Vector4d wheel_scale = Eigen::Vector4d::Ones();  // systematic encoder error per wheel
  std::int64_t odom_previous_ns = 0;

  // Scratch (kept to avoid allocating per scan / image).
  std::vector<std::size_t> active_solids;
  std::vector<detail::Solid> scan_solids;
  std::vector<std::uint64_t> column_masks;
  std::vector<double> column_hit_in;
  std::vector<double> column_hit_out;

  // Outputs waiting for take*().
  std::vector<LaserScanData> scans;
  std::vector<DepthImageData> depth_images;
  std::vector<ImuData> imu;
  std::vector<OdometryData> odom;
  std::vector<SimEvent> events;

  void event(EventKind kind, std::string detail) {
    events.push_back({time_ns, kind, std::move(detail), pose});
  }

  void updateObstacles() {
    const double t_s = static_cast<double>(time_ns) / kNsPerS;
    for (std::size_t i = 0; i < scenario.obstacles.size(); ++i) {
      const ObstacleState state = evaluateMotion(scenario.obstacles[i], t_s);
      obstacle_truth[i].pose = state.pose;
      obstacle_truth[i].velocity_mps = state.velocity_mps;
      solids[i] = detail::makeSolid(scenario.obstacles[i].shape, state.pose);
    }
  }

  // Walls: occupied cells (and everything outside the map) against the rectangle of half
  // extents (hl, hw) at `p`, by the separating axis test on the grid axes and the robot axes.
  bool wallCollision(const Pose2& p, double hl, double hw) const {
    const Eigen::Vector2d g = grid.pointToGrid(p.x, p.y);
    const double yaw_g = p.yaw - grid.originYaw();
    const double c = std::cos(yaw_g);
    const double s = std::sin(yaw_g);
    const double ex = hl * std::abs(c) + hw * std::abs(s);
    const double ey = hl * std::abs(s) + hw * std::abs(c);
    const double res = grid.resolution();
    const double half_cell = 0.5 * res;
    const double cell_on_robot_axes = half_cell * (std::abs(c) + std::abs(s));
    const auto ix0 = static_cast<std::int64_t>(std::floor((g.x() - ex) / res));
    const auto ix1 = static_cast<std::int64_t>(std::floor((g.x() + ex) / res));
    const auto iy0 = static_cast<std::int64_t>(std::floor((g.y() - ey) / res));
    const auto iy1 = static_cast<std::int64_t>(std::floor((g.y() + ey) / res));
    for (std::int64_t iy = iy0; iy <= iy1; ++iy) {
      for (std::int64_t ix = ix0; ix <= ix1; ++ix) {
        if (grid.inBounds(ix, iy) && !grid.occupied(ix, iy)) continue;
        const double dx = (static_cast<double>(ix) + 0.5) * res - g.x();
        const double dy = (static_cast<double>(iy) + 0.5) * res - g.y();
        if (std::abs(dx) >= ex + half_cell || std::abs(dy) >= ey + half_cell) continue;
        const double lx = c * dx + s * dy;
        const double ly = -s * dx + c * dy;
        if (std::abs(lx) < hl + cell_on_robot_axes && std::abs(ly) < hw + cell_on_robot_axes) {
          return true;
        }
      }
    }
    return false;
  }

  // kNoHit, kHitWall or the index of the obstacle overlapping the footprint at `p`; `ignore`
  // (kHitWall or an obstacle index) is left out of the test.
  int collision(const Pose2& p, double margin_m, int ignore = kNoHit) const {
    const double hl = half_length_m + margin_m;
    const double hw = half_width_m + margin_m;
    if (ignore != kHitWall && wallCollision(p, hl, hw)) return kHitWall;
    // Obstacles (those reaching above the robot's top are overhangs it drives under).
    const double rc = std::cos(p.yaw);
    const double rs = std::sin(p.yaw);
    for (std::size_t i = 0; i < solids.size(); ++i) {
      if (static_cast<int>(i) == ignore) continue;
      const detail::Solid& o = solids[i];
      if (o.z_min >= robot.height_m) continue;
      const double dx = o.cx - p.x;
      const double dy = o.cy - p.y;
      if (std::hypot(dx, dy) >= std::hypot(hl, hw) + o.bounding_radius) continue;
      bool overlap = false;
      if (o.kind == ShapeKind::kBox) {
        // Separating axis test of two rectangles: axes of the robot and of the box.
        const std::array<Eigen::Vector2d, 4> axes = {
            Eigen::Vector2d(rc, rs), Eigen::Vector2d(-rs, rc),
            Eigen::Vector2d(o.cos_yaw, o.sin_yaw), Eigen::Vector2d(-o.sin_yaw, o.cos_yaw)};
        overlap = true;
        for (const auto& a : axes) {
          const double robot_r =
              hl * std::abs(a.x() * rc + a.y() * rs) + hw * std::abs(-a.x() * rs + a.y() * rc);
          const double box_r = o.half_x * std::abs(a.x() * o.cos_yaw + a.y() * o.sin_yaw) +
                               o.half_y * std::abs(-a.x() * o.sin_yaw + a.y() * o.cos_yaw);
          if (std::abs(a.x() * dx + a.y() * dy) >= robot_r + box_r) {
            overlap = false;
            break;
          }
        }
      } else {
        // Circle (cylinder; a sphere by its largest section) against the rectangle.
        const double lx = rc * dx + rs * dy;
        const double ly = -rs * dx + rc * dy;
        const double qx = lx - std::clamp(lx, -hl, hl);
        const double qy = ly - std::clamp(ly, -hw, hw);
        overlap = qx * qx + qy * qy < o.radius * o.radius;
      }
      if (overlap) return static_cast<int>(i);
    }
    return kNoHit;
  }

  // Distance from a map-frame point to the map's rectangle (0 inside).
  double distanceOutsideMap(double x, double y) const {
    const Eigen::Vector2d g = grid.pointToGrid(x, y);
    const double w = static_cast<double>(map.width) * grid.resolution();
    const double h = static_cast<double>(map.height) * grid.resolution();
    const double dx = std::max({0.0, -g.x(), g.x() - w});
    const double dy = std::max({0.0, -g.y(), g.y() - h});
    return std::hypot(dx, dy);
  }
  bool occupiedAt(double x, double y) const {
    const Eigen::Vector2d g = grid.pointToGrid(x, y);
    return grid.occupied(static_cast<std::int64_t>(std::floor(g.x() / grid.resolution())),
                         static_cast<std::int64_t>(std::floor(g.y() / grid.resolution())));
  }

  // What makes a scenario impossible on this map, with key paths as in the scenario file.
  // Obstacles move: one that comes within its size of the map at any time (sampled every
  // 0.1 s up to the time limit, at most 600 s: 6000 samples) is fine, so a crossing may start
  // outside.
  std::vector<std::string> scenarioProblems(const ScenarioSpec& s) const {
    std::vector<std::string> out;
    const auto where = [](const geometry::Pose2& p) {
      char text[64];
      std::snprintf(text, sizeof text, "(%.2f, %.2f)", p.x, p.y);
      return std::string(text);
    };
    const double w = static_cast<double>(map.width) * grid.resolution();
    const double h = static_cast<double>(map.height) * grid.resolution();
    char extent[96];
    std::snprintf(extent, sizeof extent, "the map is %.2f x %.2f m at %.3f m/cell", w, h,
                  grid.resolution());
    if (distanceOutsideMap(s.start.x, s.start.y) > 0.0) {
      out.push_back("start: " + where(s.start) + " is outside the map (" + extent + ")");
    } else if (const int hit = collision(s.start, 0.0); hit == kHitWall) {
      out.push_back("start: the robot's footprint at " + where(s.start) +
                    " overlaps an occupied map cell or leaves the map");
    } else if (hit != kNoHit) {
      out.push_back("start: the robot's footprint at " + where(s.start) + " overlaps obstacles[" +
                    std::to_string(hit) + "] '" + hitName(hit) + "'");
    }
    for (std::size_t i = 0; i < s.goals.size(); ++i) {
      const std::string key = "goals[" + std::to_string(i) + "]: " + where(s.goals[i]);
      if (distanceOutsideMap(s.goals[i].x, s.goals[i].y) > 0.0) {
        out.push_back(key + " is outside the map (" + extent + ")");
      } else if (occupiedAt(s.goals[i].x, s.goals[i].y)) {
        out.push_back(key + " is in an occupied map cell");
      }
    }
    for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
      const ObstacleSpec& o = s.obstacles[i];
      const double radius = o.shape.boundingRadius();
      bool near_map = false;
      const double horizon_s = std::min(s.time_limit_s, 600.0);
      for (double t = 0.0; t <= horizon_s && !near_map; t += 0.1) {
        const ObstacleState st = evaluateMotion(o, t);
        near_map = distanceOutsideMap(st.pose.x, st.pose.y) < radius;
        if (o.motion.kind == MotionKind::kStatic) break;
      }
      if (!near_map) {
        out.push_back("obstacles[" + std::to_string(i) + "] '" + o.name + "': at " + where(o.pose) +
                      " it never reaches the map (" + extent + ")");
      }
    }
    return out;
  }

  std::string hitName(int hit) const {
    if (hit == kHitWall) return "wall";
    return obstacle_truth[static_cast<std::size_t>(hit)].name;
  }

  // Body, obstacles, contacts and goals from time_ns to `to_ns`.
  void advance(std::int64_t to_ns) {
    const double h = static_cast<double>(to_ns - time_ns) / kNsPerS;
    if (has_command && !timed_out && time_ns - last_command_ns >= timeout_ns) {
      timed_out = true;
      event(EventKind::kCommandTimeout,
            "no command for " + std::to_string(params.body.cmd_timeout_s) + " s");
    }
    Twist2 desired;
    if (has_command && !timed_out)
      desired = kinematics::limitTwist(command, limits, kinematics).twist;
    // Braking (slower on x and y, no reversal) uses the braking limit.
    const auto slows = [](double now, double wanted) {
      return now * wanted >= 0.0 && std::abs(wanted) <= std::abs(now);
    };
    kinematics::VelocityLimits step_limits = limits;
    if (slows(twist.vx, desired.vx) && slows(twist.vy, desired.vy)) {
      step_limits.max_accel_x_mps2 = params.body.max_linear_decel_mps2;
      step_limits.max_accel_y_mps2 = params.body.max_linear_decel_mps2;
    }
    Twist2 next_twist = kinematics::limitAcceleration(twist, desired, step_limits, h).twist;
    time_ns = to_ns;
    updateObstacles();

    double fraction = 1.0;
    // Already overlapping something (an obstacle moved into the robot): the robot may drive out
    // of that overlap, but the move is still stopped by everything else (walls included).
    const int overlap = collision(pose, 0.0);
    int hit = overlap;
    Pose2 moved = pose * geometry::expSE2(next_twist, h);
    if (const int blocked = collision(moved, 0.0, overlap); blocked != kNoHit) {
      if (hit == kNoHit) hit = blocked;
      // Stop at the contact: the largest collision-free part of the step.
      double lo = 0.0;
      double hi = 1.0;
      for (int i = 0; i < kContactBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (collision(pose * geometry::expSE2(next_twist, h * mid), 0.0, overlap) == kNoHit) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      fraction = lo;
      moved = pose * geometry::expSE2(next_twist, h * lo);
    }
    wheel_true_rad += kinematics.inverse(next_twist) * (h * fraction);
    pose = moved;
    twist = fraction < 1.0 ? Twist2{} : next_twist;
    if (hit != kNoHit) {
      if (!in_collision) {
        in_collision = true;
        event(EventKind::kCollision, hitName(hit));
      }
    } else if (in_collision && collision(pose, kContactReleaseMarginM) == kNoHit) {
      in_collision = false;
    }
    if (next_goal < scenario.goals.size()) {
      const Pose2& goal = scenario.goals[next_goal];
      if (std::hypot(goal.x - pose.x, goal.y - pose.y) <= scenario.goal_tolerance_m) {
        event(EventKind::kGoalReached, "goal " + std::to_string(next_goal));
        ++next_goal;
      }
    }
  }

  // Solids whose bounding cylinder can be reached from `origin` within `reach`.
  void selectSolids(double ox, double oy, double reach, double z_lo, double z_hi) {
    active_solids.clear();
    for (std::size_t i = 0; i < solids.size(); ++i) {
      const detail::Solid& s = solids[i];
      if (s.z_max < z_lo || s.z_min > z_hi) continue;
      if (std::hypot(s.cx - ox, s.cy - oy) - s.bounding_radius > reach) continue;
      active_solids.push_back(i);
    }
  }

  // Scan of lidar `index` acquired from start_ns (body at start_pose) to now: beam i is cast
  // from the body pose interpolated at start + i * time_increment (the motion distortion of a
  // spinning lidar) against the obstacles at that time (updated every few beams).
  LaserScanData renderLidar(std::size_t index, const Pose2& start_pose, std::int64_t start_ns) {
    const LidarModel& m = lidars.at(index);
    const LidarParams& p = params.lidar;
    const std::size_t beams = m.beam_cos.size();
    const bool moving = start_ns < time_ns;
    const double scan_time_s =
        moving ? static_cast<double>(time_ns - start_ns) / kNsPerS : 1.0 / p.rate_hz;
    const double beam_dt_s = scan_time_s / static_cast<double>(beams);
    const Pose2& start = moving ? start_pose : pose;
    const double dyaw = geometry::angleDifference(pose.yaw, start.yaw);
    const double step_yaw = dyaw / static_cast<double>(beams);
    const double step_cos = std::cos(step_yaw);
    const double step_sin = std::sin(step_yaw);
    double c = std::cos(start.yaw);
    double s = std::sin(start.yaw);
    const double t_max = p.range_max_m + 5.0 * p.range_noise_std_m;
    const double travel = std::hypot(pose.x - start.x, pose.y - start.y) +
                          2.0 * std::hypot(m.mount.x, m.mount.y) + kLidarObstacleMarginM;
    selectSolids(pose.x, pose.y, t_max + travel, m.plane_z_m, m.plane_z_m);
    scan_solids.clear();
    for (const std::size_t k : active_solids)
      scan_solids.push_back(solids[k]);

    LaserScanData scan;
    scan.frame_id = m.frame_id;
    scan.stamp_ns = moving ? start_ns : time_ns;
    scan.angle_min_rad = m.angle_min_rad;
    scan.angle_max_rad = m.angle_max_rad;
    scan.angle_increment_rad = p.angle_increment_rad;
    scan.scan_time_s = scan_time_s;
    scan.time_increment_s = beam_dt_s;
    scan.range_min_m = p.range_min_m;
    scan.range_max_m = p.range_max_m;
    scan.ranges_m.assign(beams, std::numeric_limits<float>::infinity());
    scan.intensities.assign(beams, 0.0F);
    const auto first_entry = [](double t_in, double /*t_out*/) { return t_in; };
    const double start_s = static_cast<double>(scan.stamp_ns) / kNsPerS;
    for (std::size_t i = 0; i < beams; ++i) {
      if (i > 0) {
        const double c_next = c * step_cos - s * step_sin;
        s = s * step_cos + c * step_sin;
        c = c_next;
      }
      if (moving && i % kBeamsPerObstacleUpdate == 0) {
        const double t_s =
            start_s + (static_cast<double>(i) + 0.5 * kBeamsPerObstacleUpdate) * beam_dt_s;
        for (std::size_t j = 0; j < active_solids.size(); ++j) {
          const ObstacleSpec& spec = scenario.obstacles[active_solids[j]];
          if (spec.motion.kind == MotionKind::kStatic) continue;
          scan_solids[j] = detail::makeSolid(spec.shape, evaluateMotion(spec, t_s).pose);
        }
      }
      if (m.blocked[i] != 0) continue;
      const double f = static_cast<double>(i) / static_cast<double>(beams);
      const double bx = start.x + f * (pose.x - start.x);
      const double by = start.y + f * (pose.y - start.y);
      const double sx = bx + c * m.mount.x - s * m.mount.y;
      const double sy = by + s * m.mount.x + c * m.mount.y;
      const double dx = c * m.beam_cos[i] - s * m.beam_sin[i];
      const double dy = s * m.beam_cos[i] + c * m.beam_sin[i];
      double r =
          grid.cast(grid.pointToGrid(sx, sy), grid.directionToGrid(dx, dy), t_max, first_entry);
      const Eigen::Vector3d origin(sx, sy, m.plane_z_m);
      const Eigen::Vector3d dir(dx, dy, 0.0);
      for (const detail::Solid& solid : scan_solids) {
        r = std::min(r, detail::intersect(solid, origin, dir));
      }
      if (r == kInf) continue;
      if (p.dropout_probability > 0.0 && noise.uniform() < p.dropout_probability) continue;
      r += p.range_noise_std_m * noise.gaussian();
      if (r > p.range_max_m) continue;
      if (r < p.range_min_m) {
        // REP-117: an object detected closer than range_min reads -inf (+inf means nothing).
        scan.ranges_m[i] = -std::numeric_limits<float>::infinity();
        continue;
      }
      scan.ranges_m[i] = static_cast<float>(r);
      scan.intensities[i] = kHitIntensity;
    }
    return scan;
  }

  DepthImageData renderDepth(std::size_t index) {
    const CameraModel& m = cameras.at(index);
    const CameraParams& p = params.camera;
    const double c = std::cos(pose.yaw);
    const double s = std::sin(pose.yaw);
    const Eigen::Vector3d& ob = m.origin_base;
    const Eigen::Vector3d origin(pose.x + c * ob.x() - s * ob.y(), pose.y + s * ob.x() + c * ob.y(),
                                 ob.z());
    const Eigen::Vector2d origin_grid = grid.pointToGrid(origin.x(), origin.y());
    const double wall_h = params.wall_height_m;
    const double reach = p.range_max_m * m.max_dir_norm;
    selectSolids(origin.x(), origin.y(), reach, -kInf, kInf);
    const auto w = static_cast<std::size_t>(p.width_px);
    const auto h = static_cast<std::size_t>(p.height_px);

    DepthImageData image;
    image.frame_id = m.frame_id;
    image.stamp_ns = time_ns;
    image.width = p.width_px;
    image.height = p.height_px;
    image.fx = m.fx;
    image.fy = m.fy;
    image.cx = m.cx;
    image.cy = m.cy;
    image.depth_mm.assign(w * h, 0);

    // Per column: which solids its vertical plane can meet, and the first wall cell.
    const bool cull = active_solids.size() <= kMaxColumnCulledSolids;
    column_masks.assign(w, ~std::uint64_t{0});
    column_hit_in.assign(w, kInf);
    column_hit_out.assign(w, kInf);
    if (m.columns_coherent) {
      double cell_exit = kInf;
      const auto first_cell = [&cell_exit](double t_in, double t_out) {
        cell_exit = t_out;
        return t_in;
      };
      for (std::size_t u = 0; u < w; ++u) {
        const Eigen::Vector2d& cd = m.column_dirs[u];
        const double dx = c * cd.x() - s * cd.y();
        const double dy = s * cd.x() + c * cd.y();
        const double s_max = p.range_max_m * m.column_max_xy[u];
        const double s_in = grid.cast(origin_grid, grid.directionToGrid(dx, dy), s_max, first_cell);
        if (s_in < kInf) {
          column_hit_in[u] = s_in;
          column_hit_out[u] = cell_exit;
        }
        if (cull) {
          std::uint64_t mask = 0;
          for (std::size_t j = 0; j < active_solids.size(); ++j) {
            const detail::Solid& so = solids[active_solids[j]];
            const double qx = so.cx - origin.x();
            const double qy = so.cy - origin.y();
            const double along = qx * dx + qy * dy;
            const double across = std::abs(qx * dy - qy * dx);
            if (across <= so.bounding_radius && along >= -so.bounding_radius)
              mask |= std::uint64_t{1} << j;
          }
          column_masks[u] = mask;
        }
      }
    }

    const auto wall_hit = [wall_h](double oz, double dz) {
      return [oz, dz, wall_h](double t_in, double t_out) {
        if (dz == 0.0) return (oz >= 0.0 && oz <= wall_h) ? t_in : kInf;
        double ta = -oz / dz;
        double tb = (wall_h - oz) / dz;
        if (ta > tb) std::swap(ta, tb);
        const double enter = std::max(t_in, ta);
        return enter <= std::min(t_out, tb) ? enter : kInf;
      };
    };
    const double noise_std = p.noise_std_m_at_1m;
    for (std::size_t v = 0; v < h; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const std::size_t k = v * w + u;
        const Eigen::Vector3d& db = m.pixel_dirs[k];
        const Eigen::Vector3d d(c * db.x() - s * db.y(), s * db.x() + c * db.y(), db.z());
        const double t_floor = (p.sees_floor && d.z() < 0.0) ? -origin.z() / d.z() : kInf;
        const double limit = std::min(p.range_max_m, t_floor);
        const auto hit = wall_hit(origin.z(), d.z());
        double t = kInf;
        bool need_full_cast = !m.columns_coherent;
        if (m.columns_coherent && column_hit_in[u] < kInf) {
          const double t_in = column_hit_in[u] * m.pixel_inv_xy[k];
          if (t_in <= limit) {
            t = hit(t_in, column_hit_out[u] * m.pixel_inv_xy[k]);
            // Over the top of (or under) the first wall: look further along the ray.
            need_full_cast = t == kInf;
          }
        }
        if (need_full_cast) {
          t = grid.cast(origin_grid, grid.directionToGrid(d.x(), d.y()), limit, hit);
        }
        if (t == kInf && t_floor <= p.range_max_m) t = t_floor;
        const std::uint64_t mask = column_masks[u];
        for (std::size_t j = 0; j < active_solids.size(); ++j) {
          if (j < kMaxColumnCulledSolids && ((mask >> j) & 1U) == 0) continue;
          t = std::min(t, detail::intersect(solids[active_solids[j]], origin, d));
        }
        if (t > p.range_max_m + 5.0 * noise_std * p.range_max_m * p.range_max_m) continue;
        const double z = t + noise_std * t * t * noise.gaussian();
        if (z < p.range_min_m || z > p.range_max_m) continue;
        image.depth_mm[k] = static_cast<std::uint16_t>(std::llround(z * 1000.0));
      }
    }
    return image;
  }

  void sampleImu() {
    const ImuParams& p = params.imu;
    const double dt = static_cast<double>(time_ns - imu_previous_ns) / kNsPerS;
    const double inv_dt = dt > 0.0 ? 1.0 / dt : 0.0;
    // Acceleration of the IMU point, body frame: dv/dt + w x v + alpha x r + w x (w x r).
    const double wz = twist.wz;
    const double alpha = (twist.wz - imu_previous_twist.wz) * inv_dt;
    const Eigen::Vector3d r = robot.base_to_imu.translation();
    const double ax = (twist.vx - imu_previous_twist.vx) * inv_dt - wz * twist.vy - alpha * r.y() -
                      wz * wz * r.x();
    const double ay = (twist.vy - imu_previous_twist.vy) * inv_dt + wz * twist.vx + alpha * r.x() -
                      wz * wz * r.y();
    const Eigen::Matrix3d to_imu = robot.base_to_imu.rotation().transpose();
    // Gyro bias: discrete first-order Gauss-Markov over the sample period, bounded.
    const double period = 1.0 / p.rate_hz;
    const double decay = std::exp(-period / p.gyro_bias_time_constant_s);
    for (int i = 0; i < 3; ++i) {
      gyro_bias[i] = std::clamp(decay * gyro_bias[i] + p.gyro_bias_walk_std_radps_sqrt_s *
                                                           std::sqrt(period) * noise.gaussian(),
                                -p.gyro_bias_limit_radps, p.gyro_bias_limit_radps);
    }
    ImuData sample;
    sample.frame_id = robot.imu_frame_id;
    sample.stamp_ns = time_ns;
    sample.angular_velocity_radps = to_imu * Eigen::Vector3d(0.0, 0.0, wz) + gyro_bias;
    sample.linear_acceleration_mps2 = to_imu * Eigen::Vector3d(ax, ay, p.gravity_mps2);
    for (int i = 0; i < 3; ++i) {
      sample.angular_velocity_radps[i] += p.gyro_noise_std_radps * noise.gaussian();
      sample.linear_acceleration_mps2[i] += p.accel_noise_std_mps2 * noise.gaussian();
    }
    sample.gyro_variance = p.gyro_noise_std_radps * p.gyro_noise_std_radps;
    sample.accel_variance = p.accel_noise_std_mps2 * p.accel_noise_std_mps2;
    imu.push_back(std::move(sample));
    imu_previous_twist = twist;
    imu_previous_ns = time_ns;
  }

  void sampleOdometry() {
    const OdometryParams& p = params.odometry;
    const double dt = static_cast<double>(time_ns - odom_previous_ns) / kNsPerS;
    const Eigen::Vector4d true_delta = wheel_true_rad - wheel_true_at_sample_rad;
    Eigen::Vector4d measured = true_delta;
    for (int i = 0; i < 4; ++i)
      measured[i] *= wheel_scale[i] * (1.0 + p.slip_noise_std_fraction * noise.gaussian());
    wheel_encoder_rad += measured;
    wheel_true_at_sample_rad = wheel_true_rad;
    const kinematics::WheelSpeeds speeds = measured / dt;
    const Twist2 body = kinematics.forward(speeds);
    odometry.update(body, dt);

    OdometryData sample;
    sample.stamp_ns = time_ns;
    sample.pose = odometry.pose();
    sample.twist = body;
    const Eigen::Matrix3d& cov = odometry.covariance();
    for (Eigen::Index i = 0; i < 3; ++i) {
      for (Eigen::Index j = 0; j < 3; ++j) {
        sample.pose_covariance_xyyaw[static_cast<std::size_t>(3 * i + j)] = cov(i, j);
      }
    }
    // Twist covariance from the per-wheel slip noise through the pseudo-inverse.
    const Eigen::Vector4d wheel_var = (speeds * p.slip_noise_std_fraction).cwiseAbs2();
    const Eigen::Matrix3d twist_cov = kinematics.pseudoInverse() * wheel_var.asDiagonal() *
                                      kinematics.pseudoInverse().transpose();
    for (Eigen::Index i = 0; i < 3; ++i) {
      for (Eigen::Index j = 0; j < 3; ++j)
        sample.twist_covariance[static_cast<std::size_t>(3 * i + j)] = twist_cov(i, j);
    }
    for (std::size_t i = 0; i < 4; ++i) {
      sample.wheel_position_rad[i] = wheel_encoder_rad[static_cast<Eigen::Index>(i)];
      sample.wheel_velocity_radps[i] = speeds[static_cast<Eigen::Index>(i)];
    }
    odom.push_back(sample);
    odom_previous_ns = time_ns;
  }

  std::int64_t nextBoundary(std::int64_t target) const {
    // The next multiple of the internal step: the same cuts whatever the caller's dt.
    std::int64_t next = std::min(target, (time_ns / max_step_ns + 1) * max_step_ns);
    if (has_command && !timed_out) {
      const std::int64_t deadline = last_command_ns + timeout_ns;
      if (deadline > time_ns) next = std::min(next, deadline);
    }
    for (const auto& l : lidars) {
      if (l.clock.enabled) next = std::min(next, l.clock.next());
    }
    for (const auto& cam : cameras) {
      if (cam.clock.enabled) next = std::min(next, cam.clock.next());
    }
    if (imu_clock.enabled) next = std::min(next, imu_clock.next());
    if (odom_clock.enabled) next = std::min(next, odom_clock.next());
    return next;
  }

  void sampleDue() {
    for (std::size_t i = 0; i < lidars.size(); ++i) {
      if (lidars[i].clock.enabled && lidars[i].clock.next() == time_ns) {
        LidarModel& l = lidars[i];
        scans.push_back(renderLidar(i, l.scan_start_pose, l.scan_start_ns));
        l.scan_start_pose = pose;
        l.scan_start_ns = time_ns;
        ++l.clock.k;
      }
    }
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      if (cameras[i].clock.enabled && cameras[i].clock.next() == time_ns) {
        depth_images.push_back(renderDepth(i));
        ++cameras[i].clock.k;
      }
    }
    if (imu_clock.enabled && imu_clock.next() == time_ns) {
      sampleImu();
      ++imu_clock.k;
    }
    if (odom_clock.enabled && odom_clock.next() == time_ns) {
      sampleOdometry();
      ++odom_clock.k;
    }
  }
};

World::World(const WorldParams& params, const RobotConfig& robot, maps::OccupancyGrid map,
             const ScenarioSpec& scenario) {
  if (const auto errors = params.validate(); !errors.empty()) {
    throw std::invalid_argument(joinErrors("invalid simulation parameters:", errors));
  }
  if (const auto errors = map.validate(); !errors.empty()) {
    throw std::invalid_argument(joinErrors("invalid simulation map:", errors));
  }
  if (!(robot.footprint_length_m > 0.0) || !(robot.footprint_width_m > 0.0)) {
    throw std::invalid_argument("invalid robot config: footprint must be > 0");
  }
  if (const auto errors = scenarioErrors(scenario); !errors.empty()) {
    throw std::invalid_argument(joinErrors("invalid scenario '" + scenario.name + "':", errors));
  }
  impl_ = std::make_unique<Impl>(params, robot, std::move(map), scenario);
  Impl& w = *impl_;
  w.limits = params.body.limits;
  w.limits.max_accel_x_mps2 = params.body.max_linear_accel_mps2;
  w.limits.max_accel_y_mps2 = params.body.max_linear_accel_mps2;
  w.limits.max_accel_wz_radps2 = params.body.max_angular_accel_radps2;
  w.timeout_ns = secondsToNs(params.body.cmd_timeout_s);
  w.max_step_ns = std::max<std::int64_t>(1, secondsToNs(params.max_internal_step_s));
  w.half_length_m = 0.5 * robot.footprint_length_m;
  w.half_width_m = 0.5 * robot.footprint_width_m;
  w.pose = scenario.start;
  for (const auto& o : scenario.obstacles) {
    w.obstacle_truth.push_back({o.name, o.shape, o.pose, Eigen::Vector2d::Zero()});
  }
  w.solids.resize(scenario.obstacles.size());
  w.updateObstacles();
  // Sensors of the same kind sample half a period apart, as independent devices would (the
  // second one half a period earlier, so both give rate_hz samples per second from the start).
  for (std::size_t i = 0; i < robot.lidars.size(); ++i) {
    w.lidars.push_back(makeLidar(robot.lidars[i], params.lidar, robot.base_link_height_m,
                                 -0.5 * static_cast<double>(i % 2)));
  }
  for (auto& l : w.lidars)
    l.scan_start_pose = w.pose;  // first scans start at time 0
  for (std::size_t i = 0; i < robot.cameras.size(); ++i) {
    w.cameras.push_back(makeCamera(robot.cameras[i], params.camera, robot.base_link_height_m,
                                   -0.5 * static_cast<double>(i % 2)));
  }
  w.imu_clock = makeClock(params.imu.rate_hz, 0.0, params.imu.enabled);
  w.odom_clock = makeClock(params.odometry.rate_hz, 0.0, params.odometry.enabled);
  w.gyro_bias = Eigen::Vector3d(0.0, 0.0, params.imu.initial_gyro_bias_radps);
  if (params.odometry.wheel_scale_error_std_fraction > 0.0) {
    for (int i = 0; i < 4; ++i)
      w.wheel_scale[i] = 1.0 + params.odometry.wheel_scale_error_std_fraction * w.noise.gaussian();
  }
  if (auto problems = w.scenarioProblems(scenario); !problems.empty()) {
    if (params.strict_scenario) {
      throw ScenarioError(
          joinErrors("scenario '" + scenario.name + "' does not fit its map:", problems) +
          " (strict_scenario: false lets it run)");
    }
    w.scenario_warnings = std::move(problems);
  }
  if (const int hit = w.collision(w.pose, 0.0); hit != kNoHit) {
    w.in_collision = true;
    w.event(EventKind::kCollision, w.hitName(hit));
  }
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::setCommand(const geometry::Twist2& cmd_body) {
  Impl& w = *impl_;
  if (!cmd_body.isFinite()) {
    ++w.rejected;
    return;
  }
  w.command = cmd_body;
  w.has_command = true;
  w.timed_out = false;
  w.last_command_ns = w.time_ns;
}

void World::step(double dt_s) {
  if (!(dt_s > 0.0)) return;  // also NaN
  Impl& w = *impl_;
  const std::int64_t target =
      w.time_ns + std::max<std::int64_t>(1, secondsToNs(std::min(dt_s, 1.0)));
  while (w.time_ns < target) {
    w.advance(w.nextBoundary(target));
    w.sampleDue();
  }
}

std::int64_t World::timeNs() const {
  return impl_->time_ns;
}

std::vector<LaserScanData> World::takeScans() {
  return std::exchange(impl_->scans, {});
}
std::vector<DepthImageData> World::takeDepthImages() {
  return std::exchange(impl_->depth_images, {});
}
std::vector<ImuData> World::takeImu() {
  return std::exchange(impl_->imu, {});
}
std::vector<OdometryData> World::takeOdometry() {
  return std::exchange(impl_->odom, {});
}
std::vector<SimEvent> World::takeEvents() {
  return std::exchange(impl_->events, {});
}

RobotTruth World::truth() const {
  const Impl& w = *impl_;
  return {w.time_ns, w.pose, w.twist, w.in_collision};
}

std::vector<ObstacleTruth> World::obstacles() const {
  return impl_->obstacle_truth;
}
const ScenarioSpec& World::scenario() const {
  return impl_->scenario;
}
const RobotConfig& World::robot() const {
  return impl_->robot;
}
const maps::OccupancyGrid& World::map() const {
  return impl_->map;
}
const WorldParams& World::params() const {
  return impl_->params;
}
std::uint64_t World::rejectedCommands() const {
  return impl_->rejected;
}

const std::vector<std::string>& World::scenarioWarnings() const {
  return impl_->scenario_warnings;
}

LaserScanData World::renderLidar(std::size_t lidar_index) {
  Impl& w = *impl_;
  return w.renderLidar(lidar_index, w.pose, w.time_ns);
}
DepthImageData World::renderDepth(std::size_t camera_index) {
  return impl_->renderDepth(camera_index);
}

void World::setRobotPose(const geometry::Pose2& pose) {
  Impl& w = *impl_;
  w.pose = pose;
  w.twist = {};
  w.imu_previous_twist = {};
  w.in_collision = false;
  for (auto& l : w.lidars) {  // scans in progress restart at the new pose
    l.scan_start_pose = pose;
    l.scan_start_ns = w.time_ns;
  }
}

}  // namespace amr::simulation
