#include "amr/simulation/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"
#include "amr/geometry/angles.hpp"

namespace amr::simulation {

std::string_view toString(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kSphere:
      return "sphere";
  }
  return "?";
}

std::string_view toString(MotionKind kind) {
  switch (kind) {
    case MotionKind::kStatic:
      return "static";
    case MotionKind::kKeyframes:
      return "keyframes";
    case MotionKind::kWaypoints:
      return "waypoints";
    case MotionKind::kConstantVelocity:
      return "constant_velocity";
  }
  return "?";
}

double ShapeSpec::zMax() const {
  return kind == ShapeKind::kSphere ? z_min_m + 2.0 * radius_m : z_min_m + height_m;
}

double ShapeSpec::boundingRadius() const {
  if (kind == ShapeKind::kBox) return 0.5 * std::hypot(size_x_m, size_y_m);
  return radius_m;
}

namespace {

namespace fs = std::filesystem;

constexpr double kMaxSizeM = 50.0;
constexpr double kMaxCoordinateM = 1e4;

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a mapping";
  return "null";
}

std::string formatNumber(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Reads one scenario document; every failure names the file and the key path.
class Reader {
 public:
  explicit Reader(fs::path path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw ScenarioError(path_.string() + ": " + key + ": " + why);
  }

  // Rejects keys outside `allowed` so typos do not pass silently.
  void checkKeys(const YAML::Node& node, const std::string& where,
                 std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) fail(where.empty() ? "<root>" : where, "must be a mapping");
    for (const auto& item : node) {
      const std::string key = item.first.Scalar();
      const bool known =
          std::any_of(allowed.begin(), allowed.end(), [&key](const char* k) { return key == k; });
      if (!known) fail(join(where, key), "unknown key");
    }
  }

  static std::string join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  YAML::Node required(const YAML::Node& parent, const std::string& where,
                      const std::string& key) const {
    YAML::Node node = parent[key];
    if (!node.IsDefined()) fail(join(where, key), "is missing (required)");
    if (node.IsNull()) fail(join(where, key), "has no value");
    return node;
  }

  double number(const YAML::Node& node, const std::string& key) const {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
      fail(key, "must be a number, got " + describe(node));
    }
    if (!std::isfinite(v)) fail(key, "must be finite, got " + describe(node));
    return v;
  }

  double number(const YAML::Node& node, const std::string& key, double lo, double hi) const {
    const double v = number(node, key);
    if (v < lo || v > hi) {
      fail(key, "out of range [" + formatNumber(lo) + ", " + formatNumber(hi) + "], got " +
                    formatNumber(v));
    }
    return v;
  }

  double positive(const YAML::Node& node, const std::string& key, double hi) const {
    const double v = number(node, key);
    if (v <= 0.0 || v > hi) {
      fail(key, "must be > 0 and <= " + formatNumber(hi) + ", got " + formatNumber(v));
    }
    return v;
  }

  double optionalNumber(const YAML::Node& parent, const std::string& where, const std::string& key,
                        double fallback, double lo, double hi) const {
    const YAML::Node node = parent[key];
    if (!node.IsDefined()) return fallback;
    return number(node, join(where, key), lo, hi);
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "must be a string, got " + describe(node));
    return node.Scalar();
  }

  bool flag(const YAML::Node& node, const std::string& key) const {
    bool b = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, b)) {
      fail(key, "must be true or false, got " + describe(node));
    }
    return b;
  }

  bool optionalFlag(const YAML::Node& parent, const std::string& where, const std::string& key,
                    bool fallback) const {
    const YAML::Node node = parent[key];
    if (!node.IsDefined()) return fallback;
    return flag(node, join(where, key));
  }

  geometry::Pose2 pose(const YAML::Node& node, const std::string& where) const {
    checkKeys(node, where, {"x", "y", "yaw"});
    geometry::Pose2 p;
    p.x = number(required(node, where, "x"), join(where, "x"), -kMaxCoordinateM, kMaxCoordinateM);
    p.y = number(required(node, where, "y"), join(where, "y"), -kMaxCoordinateM, kMaxCoordinateM);
    p.yaw = geometry::normalizeAngle(
        optionalNumber(node, where, "yaw", 0.0, -4.0 * geometry::kPi, 4.0 * geometry::kPi));
    return p;
  }

  Eigen::Vector2d vector2(const YAML::Node& node, const std::string& key, double limit) const {
    if (!node.IsSequence() || node.size() != 2) {
      fail(key, "must be a sequence [x, y], got " + describe(node));
    }
    return {number(node[0], key + "[0]", -limit, limit),
            number(node[1], key + "[1]", -limit, limit)};
  }

  ShapeSpec shape(const YAML::Node& node, const std::string& where) const {
    if (!node.IsMap()) fail(where, "must be a mapping");
    const std::string type_key = join(where, "type");
    const std::string type = text(required(node, where, "type"), type_key);
    ShapeSpec s;
    if (type == "box") {
      s.kind = ShapeKind::kBox;
      checkKeys(node, where, {"type", "size_x_m", "size_y_m", "height_m", "z_min_m"});
      s.size_x_m = positive(required(node, where, "size_x_m"), join(where, "size_x_m"), kMaxSizeM);
      s.size_y_m = positive(required(node, where, "size_y_m"), join(where, "size_y_m"), kMaxSizeM);
      s.height_m = positive(required(node, where, "height_m"), join(where, "height_m"), kMaxSizeM);
      s.radius_m = 0.0;
    } else if (type == "cylinder") {
      s.kind = ShapeKind::kCylinder;
      checkKeys(node, where, {"type", "radius_m", "height_m", "z_min_m"});
      s.radius_m = positive(required(node, where, "radius_m"), join(where, "radius_m"), kMaxSizeM);
      s.height_m = positive(required(node, where, "height_m"), join(where, "height_m"), kMaxSizeM);
      s.size_x_m = s.size_y_m = 2.0 * s.radius_m;
    } else if (type == "sphere") {
      s.kind = ShapeKind::kSphere;
      checkKeys(node, where, {"type", "radius_m", "z_min_m"});
      s.radius_m = positive(required(node, where, "radius_m"), join(where, "radius_m"), kMaxSizeM);
      s.height_m = 2.0 * s.radius_m;
      s.size_x_m = s.size_y_m = 2.0 * s.radius_m;
    } else {
      fail(type_key, "must be box, cylinder or sphere, got '" + type + "'");
    }
    s.z_min_m = optionalNumber(node, where, "z_min_m", 0.0, 0.0, kMaxSizeM);
    return s;
  }

  MotionSpec motion(const YAML::Node& node, const std::string& where) const {
    if (!node.IsMap()) fail(where, "must be a mapping");
    const std::string type_key = join(where, "type");
    const std::string type = text(required(node, where, "type"), type_key);
    MotionSpec m;
    if (type == "static") {
      checkKeys(node, where, {"type"});
      m.kind = MotionKind::kStatic;
    } else if (type == "keyframes") {
      checkKeys(node, where, {"type", "keyframes", "loop", "start_time_s"});
      m.kind = MotionKind::kKeyframes;
      const std::string kf_key = join(where, "keyframes");
      const YAML::Node list = required(node, where, "keyframes");
      if (!list.IsSequence() || list.size() < 2) {
        fail(kf_key, "must be a sequence of at least 2 keyframes");
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string k = kf_key + "[" + std::to_string(i) + "]";
        const YAML::Node kf = list[i];
        checkKeys(kf, k, {"t_s", "x", "y", "yaw"});
        Keyframe frame;
        frame.t_s = number(required(kf, k, "t_s"), join(k, "t_s"), 0.0, 1e6);
        frame.pose.x =
            number(required(kf, k, "x"), join(k, "x"), -kMaxCoordinateM, kMaxCoordinateM);
        frame.pose.y =
            number(required(kf, k, "y"), join(k, "y"), -kMaxCoordinateM, kMaxCoordinateM);
        frame.pose.yaw = geometry::normalizeAngle(
            optionalNumber(kf, k, "yaw", 0.0, -4.0 * geometry::kPi, 4.0 * geometry::kPi));
        if (!m.keyframes.empty() && frame.t_s <= m.keyframes.back().t_s) {
          fail(join(k, "t_s"), "keyframe times must be strictly increasing");
        }
        m.keyframes.push_back(frame);
      }
      m.loop = optionalFlag(node, where, "loop", true);
    } else if (type == "waypoints") {
      checkKeys(node, where, {"type", "waypoints", "speed_mps", "ping_pong", "start_time_s"});
      m.kind = MotionKind::kWaypoints;
      const std::string wp_key = join(where, "waypoints");
      const YAML::Node list = required(node, where, "waypoints");
      if (!list.IsSequence() || list.size() < 2) {
        fail(wp_key, "must be a sequence of at least 2 points [x, y]");
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        m.waypoints.push_back(
            vector2(list[i], wp_key + "[" + std::to_string(i) + "]", kMaxCoordinateM));
      }
      double length = 0.0;
      for (std::size_t i = 1; i < m.waypoints.size(); ++i) {
        length += (m.waypoints[i] - m.waypoints[i - 1]).norm();
      }
      if (length < 1e-3) fail(wp_key, "the path has zero length");
      m.speed_mps = positive(required(node, where, "speed_mps"), join(where, "speed_mps"), 10.0);
      m.ping_pong = optionalFlag(node, where, "ping_pong", false);
      m.loop = !m.ping_pong;
    } else if (type == "constant_velocity") {
      checkKeys(node, where, {"type", "velocity_mps", "start_time_s", "repeat_period_s"});
      m.kind = MotionKind::kConstantVelocity;
      m.velocity_mps =
          vector2(required(node, where, "velocity_mps"), join(where, "velocity_mps"), 10.0);
      if (m.velocity_mps.norm() < 1e-6) fail(join(where, "velocity_mps"), "must not be zero");
      m.repeat_period_s = optionalNumber(node, where, "repeat_period_s", 0.0, 0.0, 1e6);
      if (node["repeat_period_s"].IsDefined() && m.repeat_period_s <= 0.0) {
        fail(join(where, "repeat_period_s"), "must be > 0 when given");
      }
    } else {
      fail(type_key,
           "must be static, keyframes, waypoints or constant_velocity, got '" + type + "'");
    }
    m.start_time_s = optionalNumber(node, where, "start_time_s", 0.0, 0.0, 1e6);
    return m;
  }

  ObstacleSpec obstacle(const YAML::Node& node, const std::string& where) const {
    checkKeys(node, where, {"name", "shape", "pose", "motion"});
    ObstacleSpec o;
    o.name = text(required(node, where, "name"), join(where, "name"));
    if (o.name.empty()) fail(join(where, "name"), "must not be empty");
    o.shape = shape(required(node, where, "shape"), join(where, "shape"));
    o.pose = pose(required(node, where, "pose"), join(where, "pose"));
    const YAML::Node motion_node = node["motion"];
    if (motion_node.IsDefined()) o.motion = motion(motion_node, join(where, "motion"));
    return o;
  }

  ScenarioSpec scenario(const YAML::Node& root) const {
    checkKeys(root, "",
              {"name", "description", "map", "seed", "time_limit_s", "start", "goals",
               "goal_tolerance_m", "obstacles"});
    ScenarioSpec s;
    s.name = text(required(root, "", "name"), "name");
    if (root["description"].IsDefined()) s.description = text(root["description"], "description");
    const std::string map_text = text(required(root, "", "map"), "map");
    fs::path map_path(map_text);
    if (map_path.is_relative()) map_path = path_.parent_path() / map_path;
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(map_path, ec);
    if (!ec) map_path = canonical;
    if (!fs::is_regular_file(map_path, ec)) {
      fail("map", "file '" + map_path.string() + "' does not exist");
    }
    s.map_yaml = map_path;
    if (root["seed"].IsDefined()) {
      const YAML::Node seed = root["seed"];
      std::uint64_t v = 0;
      if (!seed.IsScalar() || seed.Scalar().empty() || seed.Scalar()[0] == '-' ||
          !YAML::convert<std::uint64_t>::decode(seed, v)) {
        fail("seed", "must be a non-negative integer, got " + describe(seed));
      }
      s.seed = v;
    }
    s.time_limit_s = optionalNumber(root, "", "time_limit_s", s.time_limit_s, 1e-3, 1e6);
    s.start = pose(required(root, "", "start"), "start");
    const YAML::Node goals = required(root, "", "goals");
    if (!goals.IsSequence() || goals.size() == 0) {
      fail("goals", "must be a non-empty sequence of poses");
    }
    for (std::size_t i = 0; i < goals.size(); ++i) {
      s.goals.push_back(pose(goals[i], "goals[" + std::to_string(i) + "]"));
    }
    s.goal_tolerance_m =
        optionalNumber(root, "", "goal_tolerance_m", s.goal_tolerance_m, 0.01, 5.0);
    if (root["goal_tolerance_m"].IsDefined() && s.goal_tolerance_m <= 0.0) {
      fail("goal_tolerance_m", "must be > 0");
    }
    const YAML::Node obstacles = root["obstacles"];
    if (obstacles.IsDefined() && !obstacles.IsNull()) {
      if (!obstacles.IsSequence()) fail("obstacles", "must be a sequence");
      std::set<std::string> names;
      for (std::size_t i = 0; i < obstacles.size(); ++i) {
        const std::string where = "obstacles[" + std::to_string(i) + "]";
        ObstacleSpec o = obstacle(obstacles[i], where);
        if (!names.insert(o.name).second) {
          fail(where + ".name", "duplicate obstacle name '" + o.name + "'");
        }
        s.obstacles.push_back(std::move(o));
      }
    }
    return s;
  }

 private:
  fs::path path_;
};

// Length of the polyline; `closed` adds the edge from the last point back to the first.
double polylineLength(const std::vector<Eigen::Vector2d>& points, bool closed) {
  double length = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i)
    length += (points[i] - points[i - 1]).norm();
  if (closed && points.size() > 1) length += (points.front() - points.back()).norm();
  return length;
}

// Position along a polyline at arc length s (0 <= s <= total), with the segment direction.
// Works on the stored points (no copy: this runs for every obstacle at every step).
void pointOnPolyline(const std::vector<Eigen::Vector2d>& points, bool closed, double s,
                     Eigen::Vector2d* point, Eigen::Vector2d* direction) {
  const std::size_t segments = closed ? points.size() : points.size() - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d& from = points[i];
    const Eigen::Vector2d& to = points[(i + 1) % points.size()];
    const Eigen::Vector2d seg = to - from;
    const double len = seg.norm();
    if (len <= 0.0) continue;
    if (s <= len || i + 1 == segments) {
      const double r = std::clamp(s / len, 0.0, 1.0);
      *point = from + r * seg;
      *direction = seg / len;
      return;
    }
    s -= len;
  }
  *point = points.back();
  *direction = Eigen::Vector2d::UnitX();
}

}  // namespace

ObstacleState evaluateMotion(const ObstacleSpec& obstacle, double t_s) {
  const MotionSpec& m = obstacle.motion;
  ObstacleState state;
  state.pose = obstacle.pose;
  const double t = t_s - m.start_time_s;
  switch (m.kind) {
    case MotionKind::kStatic:
      return state;
    case MotionKind::kKeyframes: {
      const auto& kf = m.keyframes;
      if (kf.empty()) return state;
      if (kf.size() == 1) {
        state.pose = kf.front().pose;
        return state;
      }
      const double t0 = kf.front().t_s;
      const double t1 = kf.back().t_s;
      double tk = std::max(t, 0.0);
      if (m.loop) {
        // Gazebo PoseAnimation semantics: the time wraps with the animation length.
        const double period = t1;
        if (period > 0.0) tk = std::fmod(tk, period);
      }
      if (tk <= t0) {
        state.pose = kf.front().pose;
        return state;
      }
      if (tk >= t1) {
        state.pose = kf.back().pose;
        return state;
      }
      const auto next = std::upper_bound(kf.begin(), kf.end(), tk,
                                         [](double v, const Keyframe& k) { return v < k.t_s; });
      const Keyframe& b = *next;
      const Keyframe& a = *(next - 1);
      const double span = b.t_s - a.t_s;
      state.pose = geometry::interpolate(a.pose, b.pose, (tk - a.t_s) / span);
      state.velocity_mps = (b.pose.translation() - a.pose.translation()) / span;
      return state;
    }
    case MotionKind::kWaypoints: {
      const auto& path = m.waypoints;
      if (path.size() < 2 || m.speed_mps <= 0.0) return state;
      const bool closed = !m.ping_pong;
      const double length = polylineLength(path, closed);
      if (length <= 0.0) return state;
      const double dist = std::max(t, 0.0) * m.speed_mps;
      Eigen::Vector2d point;
      Eigen::Vector2d direction;
      if (m.ping_pong) {
        const double phase = std::fmod(dist, 2.0 * length);
        if (phase <= length) {
          pointOnPolyline(path, false, phase, &point, &direction);
        } else {
          pointOnPolyline(path, false, 2.0 * length - phase, &point, &direction);
          direction = -direction;
        }
      } else {
        pointOnPolyline(path, true, std::fmod(dist, length), &point, &direction);
      }
      state.pose = {point.x(), point.y(), std::atan2(direction.y(), direction.x())};
      if (t >= 0.0) state.velocity_mps = direction * m.speed_mps;
      return state;
    }
    case MotionKind::kConstantVelocity: {
      if (t < 0.0) return state;
      const double tc = m.repeat_period_s > 0.0 ? std::fmod(t, m.repeat_period_s) : t;
      state.pose.x += m.velocity_mps.x() * tc;
      state.pose.y += m.velocity_mps.y() * tc;
      state.velocity_mps = m.velocity_mps;
      return state;
    }
  }
  return state;
}

ScenarioSpec parseScenario(std::string_view yaml_text, const std::filesystem::path& yaml_path) {
  const Reader reader(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(yaml_path.string() + ": <yaml>: syntax error at line " +
                        std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) reader.fail("<root>", "must be a mapping");
  try {
    return reader.scenario(root);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(yaml_path.string() + ": <yaml>: " + e.msg);
  }
}

ScenarioSpec loadScenario(const std::filesystem::path& yaml) {
  auto text = files::readTextFile(yaml, files::kMaxScenarioFileBytes);
  if (!text) throw ScenarioError(yaml.string() + ": <file>: scenario file " + text.error().reason);
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::absolute(yaml, ec);
  if (ec) absolute = yaml;
  return parseScenario(text.value(), absolute);
}

}  // namespace amr::simulation
