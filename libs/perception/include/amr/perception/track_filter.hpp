#pragma once

// Constant-velocity Kalman filter of one obstacle in the plane: state [x, y, vx, vy] (m, m/s),
// position measurements, white-noise acceleration as the process noise, the real time between
// frames (no fixed dt). The covariance is the filter's own, reported as it is.

#include <Eigen/Core>

namespace amr::perception {

struct TrackFilterParams {
  double acceleration_std_mps2 = 0.5;     // m/s^2: how fast velocities change (people, boxes)
  double measurement_std_m = 0.04;        // m: one blob centre, each axis
  double initial_velocity_std_mps = 1.5;  // m/s: a new track's velocity is 0 +- this
};

class TrackFilter {
 public:
  using Vector4 = Eigen::Vector4d;
  using Matrix4 = Eigen::Matrix4d;

  TrackFilter() = default;
  TrackFilter(const TrackFilterParams& params, const Eigen::Vector2d& position_m);

  /// Moves the state dt_s (>= 0) ahead.
  void predict(double dt_s);
  /// Squared Mahalanobis distance of a measurement to the predicted position. extra_std_m adds
  /// to measurement_std_m (in quadrature) for this measurement.
  double mahalanobis2(const Eigen::Vector2d& z_m, double extra_std_m = 0.0) const;
  void correct(const Eigen::Vector2d& z_m, double extra_std_m = 0.0);

  Eigen::Vector2d position() const { return x_.head<2>(); }
  Eigen::Vector2d velocity() const { return x_.tail<2>(); }
  const Vector4& state() const { return x_; }
  const Matrix4& covariance() const { return p_; }
  Eigen::Matrix2d positionCovariance() const { return p_.topLeftCorner<2, 2>(); }
  Eigen::Matrix2d velocityCovariance() const { return p_.bottomRightCorner<2, 2>(); }

 private:
  TrackFilterParams params_;
  Vector4 x_ = Vector4::Zero();
  Matrix4 p_ = Matrix4::Identity();
};

}  // namespace amr::perception
