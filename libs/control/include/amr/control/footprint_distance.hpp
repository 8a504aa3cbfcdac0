#pragma once

// Distance from the robot's footprint polygon to a point, in the body frame (base_footprint).
// The edges are prepared once, so the per-point query allocates nothing and is linear in the
// edges (4 for the Scout mini's rectangle).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace amr::control {

struct FootprintHit {
  double distance_m = 0.0;  // 0 when the point is inside or on the polygon
  Eigen::Vector2d closest_m = Eigen::Vector2d::Zero();  // nearest point of the boundary
  bool inside = false;
};

class FootprintDistance {
 public:
  /// The polygon (>= 3 finite vertices, any winding) in the body frame; throws
  /// std::invalid_argument otherwise (configuration error).
  explicit FootprintDistance(const std::vector<Eigen::Vector2d>& polygon);

  FootprintHit query(const Eigen::Vector2d& point_body) const;
  /// Farthest vertex from the origin: no point beyond circumscribed + d is within d.
  double circumscribedRadius() const { return circumscribed_m_; }
  const std::vector<Eigen::Vector2d>& polygon() const { return vertices_; }

 private:
  struct Edge {
    Eigen::Vector2d start;
    Eigen::Vector2d direction;  // end - start
    double inverse_length2 = 0.0;
  };
  std::vector<Eigen::Vector2d> vertices_;
  std::vector<Edge> edges_;
  double circumscribed_m_ = 0.0;
};

/// Readable problems of a footprint polygon (fewer than 3 vertices, non-finite, zero area).
std::vector<std::string> validatePolygon(const std::vector<Eigen::Vector2d>& polygon);

/// The Scout mini's footprint from its URDF (robot_model::footprintPolygon of every link):
/// 0.742 m x 0.570 m about base_footprint.
std::vector<Eigen::Vector2d> defaultFootprint();

}  // namespace amr::control
