#include "amr/slam/scan_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "amr/geometry/angles.hpp"

namespace amr::slam {

namespace {
bool finite(double v) {
  return std::isfinite(v);
}
}  // namespace

std::vector<std::string> MatcherParams::validate() const {
  std::vector<std::string> e;
  if (!finite(search_xy_m) || search_xy_m < 0.0 || search_xy_m > 5.0)
    e.emplace_back("matcher.search_xy_m must be in [0, 5]");
  if (!finite(search_yaw_rad) || search_yaw_rad < 0.0 || search_yaw_rad > 1.0)
    e.emplace_back("matcher.search_yaw_rad must be in [0, 1]");
  if (!finite(coarse_yaw_step_rad) || coarse_yaw_step_rad < 1e-4 || coarse_yaw_step_rad > 0.2)
    e.emplace_back("matcher.coarse_yaw_step_rad must be in [1e-4, 0.2]");
  if (refine_levels < 0 || refine_levels > 10) e.emplace_back("matcher.refine_levels in [0, 10]");
  if (!finite(sigma_m) || sigma_m <= 0.0 || sigma_m > 1.0)
    e.emplace_back("matcher.sigma_m must be in (0, 1]");
  if (!finite(score_temperature) || score_temperature <= 0.0)
    e.emplace_back("matcher.score_temperature must be > 0");
  if (!finite(min_score) || min_score < 0.0 || min_score > 1.0)
    e.emplace_back("matcher.min_score must be in [0, 1]");
  if (min_points < 3) e.emplace_back("matcher.min_points must be >= 3");
  if (!finite(max_range_m) || max_range_m <= 0.0 || max_range_m > 100.0)
    e.emplace_back("matcher.max_range_m must be in (0, 100]");
  if (!finite(min_std_m) || min_std_m <= 0.0) e.emplace_back("matcher.min_std_m must be > 0");
  if (!finite(min_std_rad) || min_std_rad <= 0.0) e.emplace_back("matcher.min_std_rad must be > 0");
  if (!finite(degenerate_fraction) || degenerate_fraction <= 0.0 || degenerate_fraction > 1.0)
    e.emplace_back("matcher.degenerate_fraction must be in (0, 1]");
  if (!finite(unconstrained_variance_m2) || unconstrained_variance_m2 <= 0.0)
    e.emplace_back("matcher.unconstrained_variance_m2 must be > 0");
  return e;
}

ScanMatcher::ScanMatcher(MatcherParams params) : params_(params) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument("MatcherParams: " + errors.front());
}

void ScanMatcher::buildField(const LogOddsMap& map, const Eigen::Vector2d& lo,
                             const Eigen::Vector2d& hi) {
  const grid::GridGeometry& g = map.geometry();
  resolution_m_ = g.resolution_m;
  if (kernel_.empty() ||
      kernel_radius_ != static_cast<int>(std::ceil(3.0 * params_.sigma_m / resolution_m_))) {
    kernel_radius_ = static_cast<int>(std::ceil(3.0 * params_.sigma_m / resolution_m_));
    const int n = 2 * kernel_radius_ + 1;
    kernel_.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
    for (int y = -kernel_radius_; y <= kernel_radius_; ++y) {
      for (int x = -kernel_radius_; x <= kernel_radius_; ++x) {
        const double d2 = (x * x + y * y) * resolution_m_ * resolution_m_;
        kernel_[static_cast<std::size_t>(y + kernel_radius_) * static_cast<std::size_t>(n) +
                static_cast<std::size_t>(x + kernel_radius_)] =
            static_cast<float>(std::exp(-0.5 * d2 / (params_.sigma_m * params_.sigma_m)));
      }
    }
  }
  // The field covers map cells [x0, x1) x [y0, y1), clipped to the map.
  const Eigen::Vector2d a = g.worldToCells(lo);
  const Eigen::Vector2d b = g.worldToCells(hi);
  const std::int64_t x0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(a.x())));
  const std::int64_t y0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(a.y())));
  const std::int64_t x1 =
      std::min<std::int64_t>(g.size.width, static_cast<std::int64_t>(std::ceil(b.x())) + 1);
  const std::int64_t y1 =
      std::min<std::int64_t>(g.size.height, static_cast<std::int64_t>(std::ceil(b.y())) + 1);
  field_w_ = std::max<std::int64_t>(0, x1 - x0);
  field_h_ = std::max<std::int64_t>(0, y1 - y0);
  field_origin_ = {g.origin_x_m + static_cast<double>(x0) * resolution_m_,
                   g.origin_y_m + static_cast<double>(y0) * resolution_m_};
  field_.assign(static_cast<std::size_t>(field_w_ * field_h_), 0.0F);
  const int r = kernel_radius_;
  const int n = 2 * r + 1;
  for (std::int64_t y = y0; y < y1; ++y) {
    for (std::int64_t x = x0; x < x1; ++x) {
      if (!map.occupied({x, y})) continue;
      const std::int64_t fx = x - x0;
      const std::int64_t fy = y - y0;
      for (int ky = -r; ky <= r; ++ky) {
        const std::int64_t yy = fy + ky;
        if (yy < 0 || yy >= field_h_) continue;
        for (int kx = -r; kx <= r; ++kx) {
          const std::int64_t xx = fx + kx;
          if (xx < 0 || xx >= field_w_) continue;
          float& f = field_[static_cast<std::size_t>(yy) * static_cast<std::size_t>(field_w_) +
                            static_cast<std::size_t>(xx)];
          f = std::max(f, kernel_[static_cast<std::size_t>(ky + r) * static_cast<std::size_t>(n) +
                                  static_cast<std::size_t>(kx + r)]);
        }
      }
    }
  }
}

double ScanMatcher::fieldNearest(std::int64_t ix, std::int64_t iy) const {
  if (ix < 0 || iy < 0 || ix >= field_w_ || iy >= field_h_) return 0.0;
  return field_[static_cast<std::size_t>(iy * field_w_ + ix)];
}

double ScanMatcher::fieldAt(double cx, double cy) const {
  // Values sit at cell centres.
  const double u = cx - 0.5;
  const double v = cy - 0.5;
  const double fu = std::floor(u);
  const double fv = std::floor(v);
  const auto ix = static_cast<std::int64_t>(fu);
  const auto iy = static_cast<std::int64_t>(fv);
  const double tx = u - fu;
  const double ty = v - fv;
  return (1.0 - ty) * ((1.0 - tx) * fieldNearest(ix, iy) + tx * fieldNearest(ix + 1, iy)) +
         ty * ((1.0 - tx) * fieldNearest(ix, iy + 1) + tx * fieldNearest(ix + 1, iy + 1));
}

MatchResult ScanMatcher::match(const LogOddsMap& map,
                               const std::vector<Eigen::Vector2d>& points_base,
                               const geometry::Pose2& prediction) {
  MatchResult out;
  out.pose = prediction;
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(points_base.size());
  double reach = 0.0;
  for (const auto& p : points_base) {
    const double r = p.norm();
    if (!std::isfinite(r) || r > params_.max_range_m) continue;
    pts.push_back(p);
    reach = std::max(reach, r);
  }
  out.points = pts.size();
  if (pts.size() < params_.min_points) return out;

  const double margin = reach + params_.search_xy_m + 3.0 * params_.sigma_m + resolution_m_;
  const Eigen::Vector2d c = prediction.translation();
  buildField(map, c - Eigen::Vector2d(margin, margin), c + Eigen::Vector2d(margin, margin));
  const double inv_res = 1.0 / resolution_m_;
  const auto n_pts = static_cast<double>(pts.size());

  // Coarse: yaw steps x integer cell shifts, nearest field value.
  const auto n_xy = static_cast<int>(std::floor(params_.search_xy_m * inv_res + 1e-9));
  const auto n_yaw =
      static_cast<int>(std::floor(params_.search_yaw_rad / params_.coarse_yaw_step_rad + 1e-9));
  struct Candidate {
    double dx;
    double dy;
    double dyaw;
    double score;
  };
  std::vector<Candidate> cands;
  const std::size_t side = 2 * static_cast<std::size_t>(n_xy) + 1;
  cands.reserve(side * side * (2 * static_cast<std::size_t>(n_yaw) + 1));
  std::vector<std::int64_t> cell_x(pts.size());
  std::vector<std::int64_t> cell_y(pts.size());
  Candidate best{0.0, 0.0, 0.0, -1.0};
  for (int k = -n_yaw; k <= n_yaw; ++k) {
    const double dyaw = k * params_.coarse_yaw_step_rad;
    const double cy = std::cos(prediction.yaw + dyaw);
    const double sy = std::sin(prediction.yaw + dyaw);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double wx = prediction.x + cy * pts[i].x() - sy * pts[i].y();
      const double wy = prediction.y + sy * pts[i].x() + cy * pts[i].y();
      cell_x[i] = static_cast<std::int64_t>(std::floor((wx - field_origin_.x()) * inv_res));
      cell_y[i] = static_cast<std::int64_t>(std::floor((wy - field_origin_.y()) * inv_res));
    }
    for (int iy = -n_xy; iy <= n_xy; ++iy) {
      for (int ix = -n_xy; ix <= n_xy; ++ix) {
        double s = 0.0;
        for (std::size_t i = 0; i < pts.size(); ++i)
          s += fieldNearest(cell_x[i] + ix, cell_y[i] + iy);
        const Candidate cand{ix * resolution_m_, iy * resolution_m_, dyaw, s};
        cands.push_back(cand);
        // Ties go to the candidate nearest the prediction (the odometry's word).
        const double r2 = cand.dx * cand.dx + cand.dy * cand.dy + cand.dyaw * cand.dyaw;
        const double rb = best.dx * best.dx + best.dy * best.dy + best.dyaw * best.dyaw;
        if (s > best.score || (s == best.score && r2 < rb)) best = cand;
      }
    }
  }

  // Covariance from the score distribution over the window (Olson 2009, sec. IV).
  const double temperature = params_.score_temperature * n_pts;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double wsum = 0.0;
  for (const auto& cand : cands) {
    const double w = std::exp((cand.score - best.score) / temperature);
    const Eigen::Vector3d d(cand.dx, cand.dy, cand.dyaw);
    mean += w * d;
    second += w * d * d.transpose();
    wsum += w;
  }
  mean /= wsum;
  Eigen::Matrix3d cov = second / wsum - mean * mean.transpose();

  // Refinement: halving steps, 3 x 3 x 3 neighbourhood, bilinear field.
  const auto score = [&](double dx, double dy, double dyaw) {
    const double cy = std::cos(prediction.yaw + dyaw);
    const double sy = std::sin(prediction.yaw + dyaw);
    double s = 0.0;
    for (const auto& p : pts) {
      const double wx = prediction.x + dx + cy * p.x() - sy * p.y();
      const double wy = prediction.y + dy + sy * p.x() + cy * p.y();
      s += fieldAt((wx - field_origin_.x()) * inv_res, (wy - field_origin_.y()) * inv_res);
    }
    return s;
  };
  Candidate cur = best;
  cur.score = score(cur.dx, cur.dy, cur.dyaw);
  double step_xy = 0.5 * resolution_m_;
  double step_yaw = 0.5 * params_.coarse_yaw_step_rad;
  for (int level = 0; level < params_.refine_levels; ++level) {
    Candidate next = cur;
    for (int k = -1; k <= 1; ++k) {
      for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
          if (i == 0 && j == 0 && k == 0) continue;
          const Candidate cand{cur.dx + i * step_xy, cur.dy + j * step_xy, cur.dyaw + k * step_yaw,
                               0.0};
          const double s = score(cand.dx, cand.dy, cand.dyaw);
          if (s > next.score) next = {cand.dx, cand.dy, cand.dyaw, s};
        }
      }
    }
    cur = next;
    step_xy *= 0.5;
    step_yaw *= 0.5;
  }

  out.score = cur.score / n_pts;
  out.pose = {prediction.x + cur.dx, prediction.y + cur.dy,
              geometry::normalizeAngle(prediction.yaw + cur.dyaw)};

  // A direction as spread as the window itself is unconstrained (the window bounds it, not the
  // scan): report it as such, so the fusion leaves it to the odometry.
  const double uniform_xy = 2.0 * (n_xy * resolution_m_ + 0.5 * resolution_m_) / std::sqrt(12.0);
  const double uniform_yaw =
      2.0 * (n_yaw * params_.coarse_yaw_step_rad + 0.5 * params_.coarse_yaw_step_rad) /
      std::sqrt(12.0);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov.topLeftCorner<2, 2>());
  Eigen::Vector2d ev = es.eigenvalues();
  for (int i = 0; i < 2; ++i) {
    if (std::sqrt(std::max(0.0, ev(i))) > params_.degenerate_fraction * uniform_xy) {
      ev(i) = params_.unconstrained_variance_m2;
    }
    ev(i) = std::max(ev(i), params_.min_std_m * params_.min_std_m);
  }
  const Eigen::Matrix2d xy = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  double yaw_var = cov(2, 2);
  const bool yaw_free =
      std::sqrt(std::max(0.0, yaw_var)) > params_.degenerate_fraction * uniform_yaw;
  if (yaw_free) yaw_var = params_.unconstrained_variance_m2;
  yaw_var = std::max(yaw_var, params_.min_std_rad * params_.min_std_rad);
  Eigen::Matrix3d result = Eigen::Matrix3d::Zero();
  result.topLeftCorner<2, 2>() = xy;
  result(2, 2) = yaw_var;
  // Keep the x/y-yaw correlation only between constrained directions.
  const bool xy_free = ev.maxCoeff() >= params_.unconstrained_variance_m2;
  if (!yaw_free && !xy_free) {
    result(0, 2) = result(2, 0) = cov(0, 2);
    result(1, 2) = result(2, 1) = cov(1, 2);
    // Stay positive definite after the floors.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es3(result);
    if (es3.eigenvalues().minCoeff() <= 0.0) {
      result(0, 2) = result(2, 0) = result(1, 2) = result(2, 1) = 0.0;
    }
  }
  out.covariance = result;
  out.ok = out.score >= params_.min_score;
  return out;
}

}  // namespace amr::slam
