#include "amr/control/local_goal.hpp"

#include <algorithm>
#include <cmath>

#include "amr/geometry/angles.hpp"

namespace amr::control {
namespace {

struct CircleCrossing {
  bool hit = false;
  double t_enter = 0.0;  // the smaller root of |a + t (b - a) - centre|^2 = r^2
  double t_exit = 0.0;   // the larger
};

// Segments are never zero-length (setPath drops repeated points), so the quadratic has qa > 0.
CircleCrossing crossCircle(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                           const Eigen::Vector2d& centre, double r2) {
  const Eigen::Vector2d d = b - a;
  const Eigen::Vector2d f = a - centre;
  const double qa = d.squaredNorm();
  const double qb = 2.0 * f.dot(d);
  const double qc = f.squaredNorm() - r2;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return {};
  const double root = std::sqrt(disc);
  return {true, (-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)};
}

}  // namespace

void LocalGoalTracker::setPath(std::span<const geometry::Pose2> path) {
  points_.clear();
  arc_.clear();
  goal_ = {};
  t_ = 0.0;
  if (path.empty()) return;
  points_.reserve(path.size());
  arc_.reserve(path.size());
  for (const geometry::Pose2& pose : path) {
    const Eigen::Vector2d p = pose.translation();
    // Repeated poses would make zero-length segments: skip them (keep the last pose's yaw).
    if (!points_.empty() && (p - points_.back()).squaredNorm() < 1e-18) continue;
    arc_.push_back(points_.empty() ? 0.0 : arc_.back() + (p - points_.back()).norm());
    points_.push_back(p);
  }
  final_ = path.back();
  goal_.position_m = points_.front();
  goal_.path_yaw_rad = final_.yaw;
  goal_.at_goal = points_.size() == 1;
  if (points_.size() > 1) {
    const Eigen::Vector2d d = points_[1] - points_[0];
    goal_.path_yaw_rad = std::atan2(d.y(), d.x());
  }
}

void LocalGoalTracker::transform(const geometry::Pose2& correction) {
  for (Eigen::Vector2d& p : points_)
    p = correction.transformPoint(p);
  final_ = correction * final_;
  goal_.position_m = correction.transformPoint(goal_.position_m);
  goal_.path_yaw_rad = geometry::normalizeAngle(goal_.path_yaw_rad + correction.yaw);
}

bool LocalGoalTracker::enterAhead(const Eigen::Vector2d& robot_m, double radius_m,
                                  std::size_t& segment, double& t) const {
  // The path ahead within 2 radii of arc (the robot got ahead of its local goal): where it
  // first enters the circle.
  const double r2 = radius_m * radius_m;
  const double limit_arc = goal_.arc_m + 2.0 * radius_m;
  std::size_t s = segment;
  double from = t;
  while (s + 1 < points_.size() && arc_[s] <= limit_arc) {
    const CircleCrossing c = crossCircle(points_[s], points_[s + 1], robot_m, r2);
    if (c.hit) {
      const double t_enter = std::max(from, c.t_enter);
      if (t_enter <= c.t_exit && t_enter <= 1.0 && c.t_exit >= from) {
        segment = s;
        t = t_enter;
        return true;
      }
    }
    ++s;
    from = 0.0;
  }
  return false;
}

const LocalGoal& LocalGoalTracker::update(const Eigen::Vector2d& robot_m, double radius_m) {
  if (points_.size() < 2) return goal_;
  const double r2 = radius_m * radius_m;
  std::size_t segment = goal_.segment;
  double t = t_;
  if ((goal_.position_m - robot_m).squaredNorm() > r2 &&
      !enterAhead(robot_m, radius_m, segment, t)) {
    // Outside the circle and no path ahead within reach re-enters it: hold (the robot was
    // pushed off the path and is drawn back to the local goal).
    return goal_;
  }
  while (segment + 1 < points_.size()) {
    // The larger root is where the segment leaves the circle.
    const CircleCrossing c = crossCircle(points_[segment], points_[segment + 1], robot_m, r2);
    if (c.hit && c.t_exit >= t && c.t_exit <= 1.0) {
      t = c.t_exit;
      break;
    }
    ++segment;
    t = 0.0;
  }
  if (segment + 1 >= points_.size()) {
    // The end of the path is inside the circle: the local goal is the final goal.
    segment = points_.size() - 2;
    t = 1.0;
  }
  t_ = t;
  goal_.segment = segment;
  const Eigen::Vector2d a = points_[segment];
  const Eigen::Vector2d d = points_[segment + 1] - a;
  goal_.position_m = a + t * d;
  goal_.arc_m = arc_[segment] + t * (arc_[segment + 1] - arc_[segment]);
  goal_.at_goal = segment + 2 == points_.size() && t >= 1.0;
  goal_.path_yaw_rad = goal_.at_goal ? final_.yaw : std::atan2(d.y(), d.x());
  return goal_;
}

}  // namespace amr::control
