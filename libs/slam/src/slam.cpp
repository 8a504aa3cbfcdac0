#include "amr/slam/slam.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "amr/geometry/angles.hpp"

namespace amr::slam {

namespace {
bool finite(double v) {
  return std::isfinite(v);
}

// Symmetric part with negative eigenvalues cut to zero.
Eigen::Matrix3d psdPart(const Eigen::Matrix3d& m) {
  const Eigen::Matrix3d s = 0.5 * (m + m.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}
}  // namespace

std::string_view toString(UpdateStatus status) {
  switch (status) {
    case UpdateStatus::kInitialized:
      return "initialized";
    case UpdateStatus::kMatched:
      return "matched";
    case UpdateStatus::kOdometryOnly:
      return "odometry_only";
    case UpdateStatus::kRejected:
      return "rejected";
  }
  return "unknown";
}

std::vector<std::string> SlamParams::validate() const {
  std::vector<std::string> e = map.validate();
  for (auto& m : matcher.validate())
    e.push_back(std::move(m));
  if (!initial_pose.isFinite()) e.emplace_back("initial_pose must be finite");
  if (!finite(min_travel_m) || min_travel_m < 0.0) e.emplace_back("min_travel_m must be >= 0");
  if (!finite(min_rotation_rad) || min_rotation_rad < 0.0)
    e.emplace_back("min_rotation_rad must be >= 0");
  if (!finite(max_update_range_m) || max_update_range_m <= 0.0 || max_update_range_m > 100.0)
    e.emplace_back("max_update_range_m must be in (0, 100]");
  if (!finite(min_odom_std_m) || min_odom_std_m <= 0.0)
    e.emplace_back("min_odom_std_m must be > 0");
  if (!finite(min_odom_std_rad) || min_odom_std_rad <= 0.0)
    e.emplace_back("min_odom_std_rad must be > 0");
  if (!finite(odom_std_per_m) || odom_std_per_m < 0.0)
    e.emplace_back("odom_std_per_m must be >= 0");
  if (!finite(odom_std_per_rad) || odom_std_per_rad < 0.0)
    e.emplace_back("odom_std_per_rad must be >= 0");
  return e;
}

namespace {
SlamParams checked(SlamParams p) {
  const auto errors = p.validate();
  if (!errors.empty()) throw std::invalid_argument("SlamParams: " + errors.front());
  return p;
}
}  // namespace

Slam::Slam(SlamParams params)
    : params_(checked(params)), map_(params_.map), matcher_(params_.matcher) {}

UpdateResult Slam::addScan(const geometry::LaserScanData& scan, const geometry::Pose2& odom_pose,
                           const Eigen::Matrix3d& odom_covariance, std::int64_t t_ns) {
  return update(scan, nullptr, odom_pose, odom_covariance, t_ns);
}

UpdateResult Slam::addScan(const geometry::LaserScanData& scan,
                           const std::vector<Eigen::Vector2d>& returns_base,
                           const geometry::Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance,
                           std::int64_t t_ns) {
  return update(scan, &returns_base, odom_pose, odom_covariance, t_ns);
}

UpdateResult Slam::update(const geometry::LaserScanData& scan,
                          const std::vector<Eigen::Vector2d>* returns_base,
                          const geometry::Pose2& odom_pose, const Eigen::Matrix3d& odom_covariance,
                          std::int64_t t_ns) {
  ++counters_.scans;
  UpdateResult out;
  out.pose = pose_;
  out.covariance = covariance_;
  const bool bad_scan = scan.ranges_m.empty() || !finite(scan.angle_min_rad) ||
                        !finite(scan.angle_increment_rad) || scan.angle_increment_rad == 0.0;
  if (bad_scan || !odom_pose.isFinite() || !odom_covariance.allFinite() ||
      (initialized_ && t_ns < last_t_ns_)) {
    ++counters_.rejected;
    return out;
  }
  last_t_ns_ = t_ns;

  points_.clear();
  if (returns_base != nullptr) {
    for (const Eigen::Vector2d& p : *returns_base) {
      const double r = p.norm();
      if (!finite(r) || r <= 0.0 || r > params_.max_update_range_m) continue;
      points_.push_back(p);
    }
  } else {
    for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
      const double r = scan.ranges_m[i];
      if (!finite(r) || r <= 0.0 || r > params_.max_update_range_m) continue;
      const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
      points_.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  }
  const bool hits_from_returns = returns_base != nullptr;

  if (!initialized_) {
    initialized_ = true;
    pose_ = params_.initial_pose;
    covariance_ = Eigen::Matrix3d::Zero();
    map_.reset(pose_.translation());
    integrate(scan, pose_, hits_from_returns);
    last_update_pose_ = pose_;
    last_odom_ = odom_pose;
    last_odom_cov_ = odom_covariance;
    map_to_odom_ = pose_ * odom_pose.inverse();
    out.status = UpdateStatus::kInitialized;
    out.pose = pose_;
    out.covariance = covariance_;
    out.map_updated = true;
    return out;
  }

  // Prediction: the odometry increment applied to the last corrected pose.
  const geometry::Pose2 delta = last_odom_.inverse() * odom_pose;
  const geometry::Pose2 prediction = pose_ * delta;
  // The increment's covariance: what the odometry's own covariance grew by (rotated into the
  // map frame), plus a floor that grows with the motion.
  const double c = std::cos(map_to_odom_.yaw);
  const double s = std::sin(map_to_odom_.yaw);
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  rot.topLeftCorner<2, 2>() << c, -s, s, c;
  Eigen::Matrix3d q = rot * psdPart(odom_covariance - last_odom_cov_) * rot.transpose();
  const double dist = std::hypot(delta.x, delta.y);
  const double st = std::max(params_.min_odom_std_m, params_.odom_std_per_m * dist);
  const double sr =
      std::max(params_.min_odom_std_rad, params_.odom_std_per_rad * std::abs(delta.yaw));
  q += Eigen::Vector3d(st * st, st * st, sr * sr).asDiagonal();

  out.match = matcher_.match(map_, points_, prediction);
  if (out.match.ok) {
    const Eigen::Vector3d v(out.match.pose.x - prediction.x, out.match.pose.y - prediction.y,
                            geometry::angleDifference(out.match.pose.yaw, prediction.yaw));
    const Eigen::Matrix3d k = q * (q + out.match.covariance).inverse();
    const Eigen::Vector3d dx = k * v;
    pose_ = {prediction.x + dx.x(), prediction.y + dx.y(),
             geometry::normalizeAngle(prediction.yaw + dx.z())};
    covariance_ = (Eigen::Matrix3d::Identity() - k) * q;
    covariance_ = 0.5 * (covariance_ + covariance_.transpose());
    out.status = UpdateStatus::kMatched;
    ++counters_.matched;
  } else {
    pose_ = prediction;
    covariance_ = q;
    out.status = UpdateStatus::kOdometryOnly;
    ++counters_.odometry_only;
  }
  last_odom_ = odom_pose;
  last_odom_cov_ = odom_covariance;
  map_to_odom_ = pose_ * odom_pose.inverse();

  const geometry::Pose2 moved = last_update_pose_.inverse() * pose_;
  if (std::hypot(moved.x, moved.y) > params_.min_travel_m ||
      std::abs(moved.yaw) > params_.min_rotation_rad) {
    integrate(scan, pose_, hits_from_returns);
    last_update_pose_ = pose_;
    out.map_updated = true;
  }
  out.pose = pose_;
  out.covariance = covariance_;
  return out;
}

void Slam::integrate(const geometry::LaserScanData& scan, const geometry::Pose2& pose,
                     bool hits_from_returns) {
  ++counters_.map_updates;
  const Eigen::Vector2d origin = pose.translation();
  const double clear_range_m =
      std::min(params_.max_update_range_m, finite(scan.range_max_m) && scan.range_max_m > 0.0
                                               ? scan.range_max_m
                                               : params_.max_update_range_m);
  // Grow the map first so that every ray fits (up to max_side_m).
  Eigen::Vector2d lo = origin;
  Eigen::Vector2d hi = origin;
  bool any_free = false;
  for (const float r : scan.ranges_m)
    any_free = any_free || (std::isinf(r) && r > 0.0F);
  for (const auto& p : points_) {
    const Eigen::Vector2d w = pose.transformPoint(p);
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  if (any_free) {
    lo = lo.cwiseMin(origin - Eigen::Vector2d::Constant(clear_range_m));
    hi = hi.cwiseMax(origin + Eigen::Vector2d::Constant(clear_range_m));
  }
  map_.ensureContains(lo, hi);

  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    const double a =
        pose.yaw + scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    if (std::isnan(r) || (std::isinf(r) && r < 0.0) || r <= 0.0) {
      ++counters_.rays_no_information;  // blocked sector, -inf, NaN: never clear
      continue;
    }
    if (std::isinf(r) || r > params_.max_update_range_m) {
      ++counters_.rays_free;
      map_.integrateRay(origin, origin + clear_range_m * dir, false);
      continue;
    }
    if (hits_from_returns) {
      map_.integrateFree(origin, origin + r * dir);
    } else {
      map_.integrateRay(origin, origin + r * dir, true);
    }
  }
  if (hits_from_returns) {
    for (const auto& p : points_)
      map_.integrateHit(pose.transformPoint(p));
  }
}

}  // namespace amr::slam
