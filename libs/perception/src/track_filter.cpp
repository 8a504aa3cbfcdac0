#include "amr/perception/track_filter.hpp"

#include <Eigen/Cholesky>

namespace amr::perception {

TrackFilter::TrackFilter(const TrackFilterParams& params, const Eigen::Vector2d& position_m)
    : params_(params) {
  x_ << position_m.x(), position_m.y(), 0.0, 0.0;
  const double sp = params_.measurement_std_m * params_.measurement_std_m;
  const double sv = params_.initial_velocity_std_mps * params_.initial_velocity_std_mps;
  p_ = Vector4(sp, sp, sv, sv).asDiagonal();
}

void TrackFilter::predict(double dt_s) {
  if (!(dt_s > 0.0)) return;
  Matrix4 f = Matrix4::Identity();
  f(0, 2) = dt_s;
  f(1, 3) = dt_s;
  x_ = f * x_;
  // Discrete white-noise acceleration, per axis: q * [dt^4/4, dt^3/2; dt^3/2, dt^2].
  const double q = params_.acceleration_std_mps2 * params_.acceleration_std_mps2;
  const double dt2 = dt_s * dt_s;
  Matrix4 qm = Matrix4::Zero();
  for (int a = 0; a < 2; ++a) {
    qm(a, a) = q * dt2 * dt2 / 4.0;
    qm(a, a + 2) = q * dt2 * dt_s / 2.0;
    qm(a + 2, a) = qm(a, a + 2);
    qm(a + 2, a + 2) = q * dt2;
  }
  p_ = f * p_ * f.transpose() + qm;
}

double TrackFilter::mahalanobis2(const Eigen::Vector2d& z_m, double extra_std_m) const {
  const Eigen::Matrix2d s =
      positionCovariance() +
      Eigen::Matrix2d::Identity() *
          (params_.measurement_std_m * params_.measurement_std_m + extra_std_m * extra_std_m);
  const Eigen::Vector2d y = z_m - position();
  return y.dot(s.ldlt().solve(y));
}

void TrackFilter::correct(const Eigen::Vector2d& z_m, double extra_std_m) {
  const Eigen::Matrix2d r =
      Eigen::Matrix2d::Identity() *
      (params_.measurement_std_m * params_.measurement_std_m + extra_std_m * extra_std_m);
  const Eigen::Matrix2d s = positionCovariance() + r;
  // K = P H^T S^-1 with H = [I 0].
  const Eigen::Matrix<double, 4, 2> pht = p_.leftCols<2>();
  const Eigen::Matrix<double, 4, 2> k = s.ldlt().solve(pht.transpose()).transpose();
  x_ += k * (z_m - position());
  // Joseph form keeps P symmetric and positive definite.
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = 1.0;
  h(1, 1) = 1.0;
  const Matrix4 ikh = Matrix4::Identity() - k * h;
  p_ = ikh * p_ * ikh.transpose() + k * r * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
}

}  // namespace amr::perception
