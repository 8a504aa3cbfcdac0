#pragma once

// The local goal of thesis 4.2.3 and 5.2: where the global path leaves the circle of radius
// local_goal_distance_m around the robot, searched forward from the previous local goal only,
// so it slides along the path and never jumps back.

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/se2.hpp"

namespace amr::control {

struct LocalGoal {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double arc_m = 0.0;         // arc length along the path from its first pose
  std::size_t segment = 0;    // index of the segment holding it (poses segment, segment + 1)
  double path_yaw_rad = 0.0;  // direction of that segment (the goal's yaw at the end)
  bool at_goal = false;       // the final pose is within the circle: local goal = goal
};

class LocalGoalTracker {
 public:
  /// A new path (odom frame): the search starts again at its first pose. Allocates here only.
  void setPath(std::span<const geometry::Pose2> path);
  /// Moves the local goal forward for the robot at `robot_m`; never backwards along the path.
  /// With the previous local goal outside the circle, the search goes on from where the path
  /// ahead (within 2 radii of arc) enters the circle (the robot got ahead of it); if none does
  /// (the robot was pushed off the path) it stays, so the robot is drawn back to it.
  const LocalGoal& update(const Eigen::Vector2d& robot_m, double radius_m);
  /// Moves the whole path by `correction` (odom to odom: a new map -> odom moves the path it
  /// was put into odom with). A rigid motion keeps the arc lengths, so the local goal keeps
  /// its place along the path.
  void transform(const geometry::Pose2& correction);

  const LocalGoal& current() const { return goal_; }
  bool empty() const { return points_.empty(); }
  double length() const { return arc_.empty() ? 0.0 : arc_.back(); }
  const geometry::Pose2& finalPose() const { return final_; }
  std::span<const Eigen::Vector2d> points() const { return points_; }

 private:
  bool enterAhead(const Eigen::Vector2d& robot_m, double radius_m, std::size_t& segment,
                  double& t) const;

  std::vector<Eigen::Vector2d> points_;
  std::vector<double> arc_;  // cumulative arc length at each pose
  geometry::Pose2 final_;
  LocalGoal goal_;
  double t_ = 0.0;  // position within goal_.segment, 0..1
};

}  // namespace amr::control
