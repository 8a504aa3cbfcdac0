#include "amr/report/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace amr::report {

namespace {

using Vec = Eigen::Vector2d;
using Polygon = std::vector<Vec>;

double cross(const Vec& a, const Vec& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double pointSegmentDistance(const Vec& p, const Vec& a, const Vec& b) {
  const Vec ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Inside or on a convex polygon of either winding.
bool insideConvex(const Vec& p, const Polygon& poly) {
  bool pos = false;
  bool neg = false;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const double c = cross(poly[(i + 1) % poly.size()] - poly[i], p - poly[i]);
    pos = pos || c > 0.0;
    neg = neg || c < 0.0;
  }
  return !(pos && neg);
}

bool segmentsIntersect(const Vec& a, const Vec& b, const Vec& c, const Vec& d) {
  const double d1 = cross(b - a, c - a);
  const double d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c);
  const double d4 = cross(d - c, b - c);
  return ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0));
}

double polygonDistance(const Polygon& a, const Polygon& b) {
  if (insideConvex(a.front(), b) || insideConvex(b.front(), a)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec& a0 = a[i];
    const Vec& a1 = a[(i + 1) % a.size()];
    for (std::size_t j = 0; j < b.size(); ++j) {
      const Vec& b0 = b[j];
      const Vec& b1 = b[(j + 1) % b.size()];
      if (segmentsIntersect(a0, a1, b0, b1)) return 0.0;
      best = std::min({best, pointSegmentDistance(a0, b0, b1), pointSegmentDistance(b0, a0, a1)});
    }
  }
  return best;
}

double polygonCircleDistance(const Polygon& poly, const Vec& centre, double radius_m) {
  if (insideConvex(centre, poly)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, pointSegmentDistance(centre, poly[i], poly[(i + 1) % poly.size()]));
  return std::max(0.0, best - radius_m);
}

Polygon placed(const Polygon& body, double x_m, double y_m, double yaw_rad) {
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  Polygon out;
  out.reserve(body.size());
  for (const Vec& p : body)
    out.emplace_back(x_m + c * p.x() - s * p.y(), y_m + s * p.x() + c * p.y());
  return out;
}

double polylineLength(const std::vector<Vec>& points) {
  double length_m = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i)
    length_m += (points[i] - points[i - 1]).norm();
  return length_m;
}

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

double footprintClearance(const std::vector<Eigen::Vector2d>& footprint, const TimedPose& robot,
                          const ObstacleState& obstacle) {
  if (footprint.empty()) return std::numeric_limits<double>::infinity();
  const Polygon body = placed(footprint, robot.x_m, robot.y_m, robot.yaw_rad);
  if (obstacle.shape == ObstacleShape::kCircle)
    return polygonCircleDistance(body, {obstacle.x_m, obstacle.y_m}, 0.5 * obstacle.size_x_m);
  const double hx = 0.5 * obstacle.size_x_m;
  const double hy = 0.5 * obstacle.size_y_m;
  const Polygon box = placed({{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}, obstacle.x_m,
                             obstacle.y_m, obstacle.yaw_rad);
  return polygonDistance(body, box);
}

RunSummary summarize(const RunRecord& run, const std::vector<Eigen::Vector2d>& footprint,
                     double max_pairing_gap_s) {
  RunSummary s;
  s.outcome = run.outcome;
  s.reason = run.reason;
  s.success = run.outcome == "SUCCEEDED";
  s.goal_reached = run.goal_reached_t_s.has_value();
  s.collisions = run.collisions.size();
  s.cpu_percent = run.cpu_percent;
  for (std::size_t i = 1; i < run.truth.size(); ++i) {
    s.path_length_m += std::hypot(run.truth[i].x_m - run.truth[i - 1].x_m,
                                  run.truth[i].y_m - run.truth[i - 1].y_m);
  }
  if (run.elapsed_s) {
    s.time_s = *run.elapsed_s;
  } else if (!run.truth.empty()) {
    s.time_s = run.truth.back().t_s - run.truth.front().t_s;
  }
  // An empty plan (the navigator's at a goal's end) is no plan.
  const std::vector<Vec>* previous = nullptr;
  for (const PlanSnapshot& plan : run.plans) {
    if (plan.points.empty()) continue;
    if (previous == nullptr) s.planned_length_m = polylineLength(plan.points);
    if (previous == nullptr || *previous != plan.points) ++s.plans;
    previous = &plan.points;
  }
  s.replans = s.plans > 0 ? s.plans - 1 : 0;

  // Truth is in time order: walk it along the snapshots.
  std::size_t k = 0;
  for (const ObstacleSnapshot& snap : run.obstacles) {
    if (run.truth.empty()) break;
    while (k + 1 < run.truth.size() &&
           std::abs(run.truth[k + 1].t_s - snap.t_s) <= std::abs(run.truth[k].t_s - snap.t_s))
      ++k;
    const TimedPose& robot = run.truth[k];
    if (std::abs(robot.t_s - snap.t_s) > max_pairing_gap_s) continue;
    for (const ObstacleState& o : snap.obstacles) {
      const double c = footprintClearance(footprint, robot, o);
      if (c < s.closest.clearance_m) s.closest = {c, robot, o};
    }
  }
  return s;
}

std::string toJson(const RunSummary& s) {
  std::ostringstream j;
  j << "{\n";
  j << "  \"success\": " << (s.success ? "true" : "false") << ",\n";
  j << "  \"outcome\": " << quoted(s.outcome) << ",\n";
  j << "  \"reason\": " << quoted(s.reason) << ",\n";
  j << "  \"goal_reached\": " << (s.goal_reached ? "true" : "false") << ",\n";
  j << "  \"time_s\": " << number(s.time_s) << ",\n";
  j << "  \"path_length_m\": " << number(s.path_length_m) << ",\n";
  j << "  \"planned_length_m\": " << number(s.planned_length_m) << ",\n";
  j << "  \"min_clearance_m\": " << number(s.closest.clearance_m) << ",\n";
  if (std::isfinite(s.closest.clearance_m)) {
    j << "  \"closest_approach\": {\"t_s\": " << number(s.closest.robot.t_s) << ", \"robot\": ["
      << number(s.closest.robot.x_m) << ", " << number(s.closest.robot.y_m)
      << "], \"obstacle\": " << quoted(s.closest.obstacle.name) << ", \"obstacle_at\": ["
      << number(s.closest.obstacle.x_m) << ", " << number(s.closest.obstacle.y_m) << "]},\n";
  } else {
    j << "  \"closest_approach\": null,\n";
  }
  j << "  \"collisions\": " << s.collisions << ",\n";
  j << "  \"plans\": " << s.plans << ",\n";
  j << "  \"replans\": " << s.replans << ",\n";
  j << "  \"cpu_percent_one_core\": " << (s.cpu_percent ? number(*s.cpu_percent) : "null") << "\n";
  j << "}\n";
  return j.str();
}

}  // namespace amr::report
