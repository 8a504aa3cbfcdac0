#include "amr/localization/monte_carlo_localizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include <Eigen/Eigenvalues>

#include "amr/geometry/angles.hpp"

namespace amr::localization {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
bool nonNegative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

// Exact 1-D squared Euclidean distance transform (Felzenszwalb & Huttenlocher 2012) of f
// (0 at sites, +inf elsewhere), in place; v, z are scratch.
void edt1d(std::vector<double>& f, std::vector<int>& v, std::vector<double>& z,
           std::vector<double>& d) {
  const int n = static_cast<int>(f.size());
  int k = 0;
  int first = 0;
  while (first < n && !std::isfinite(f[static_cast<std::size_t>(first)]))
    ++first;
  if (first == n) return;  // no site: all stay +inf
  v[0] = first;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = first + 1; q < n; ++q) {
    const auto qs = static_cast<std::size_t>(q);
    if (!std::isfinite(f[qs])) continue;
    double s = 0.0;
    while (true) {
      const auto vk = static_cast<std::size_t>(v[static_cast<std::size_t>(k)]);
      s = ((f[qs] + static_cast<double>(q) * q) -
           (f[vk] + static_cast<double>(vk) * static_cast<double>(vk))) /
          (2.0 * q - 2.0 * static_cast<double>(vk));
      if (s <= z[static_cast<std::size_t>(k)] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = s;
    z[static_cast<std::size_t>(k) + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(k) + 1] < q)
      ++k;
    const int vk = v[static_cast<std::size_t>(k)];
    const double dq = static_cast<double>(q - vk);
    d[static_cast<std::size_t>(q)] = dq * dq + f[static_cast<std::size_t>(vk)];
  }
  f.swap(d);
}

// KLD bound (Fox 2003): particles needed for k occupied bins.
double kldBound(std::size_t k, double err, double z) {
  if (k <= 1) return 0.0;
  const double km1 = static_cast<double>(k - 1);
  const double a = 2.0 / (9.0 * km1);
  const double b = 1.0 - a + std::sqrt(a) * z;
  return km1 / (2.0 * err) * b * b * b;
}

// Upper standard normal quantile for probability p (Acklam's rational approximation).
double normalQuantile(double p) {
  static constexpr std::array<double, 6> a{-3.969683028665376e+01, 2.209460984245205e+02,
                                           -2.759285104469687e+02, 1.383577518672690e+02,
                                           -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr std::array<double, 5> b{-5.447609879822406e+01, 1.615858368580409e+02,
                                           -1.556989798598866e+02, 6.680131188771972e+01,
                                           -1.328068155288572e+01};
  static constexpr std::array<double, 6> c{-7.784894002430293e-03, -3.223964580411365e-01,
                                           -2.400758277161838e+00, -2.549732539343734e+00,
                                           4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr std::array<double, 4> d{7.784695709041462e-03, 3.224671290700398e-01,
                                           2.445134137142996e+00, 3.754408661907416e+00};
  const double pl = 0.02425;
  if (p < pl) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - pl) {
    const double q = std::sqrt(-2.0 * std::log(1.0 - p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double q = p - 0.5;
  const double r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

struct BinKey {
  static std::int64_t of(const geometry::Pose2& p, double xy, double yaw) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x / xy)) & 0x1FFFFF;
    const auto iy = static_cast<std::int64_t>(std::floor(p.y / xy)) & 0x1FFFFF;
    const auto it = static_cast<std::int64_t>(std::floor((p.yaw + kPi) / yaw)) & 0x1FFFFF;
    return (ix << 42) | (iy << 21) | it;
  }
};

// Clusters of particles: connected (26-neighbour, yaw wrapping) occupied bins of cxy x cxy x
// cyaw. Writes each particle's cluster index into label and returns the number of clusters.
std::size_t clusterLabels(const std::vector<Particle>& particles, double cxy, double cyaw,
                          std::vector<int>& label) {
  struct Bin {
    std::int64_t ix, iy, it;
    int cluster = -1;
  };
  const auto yaw_bins = static_cast<std::int64_t>(std::ceil(2.0 * kPi / cyaw));
  auto key = [](std::int64_t ix, std::int64_t iy, std::int64_t it) {
    return ((ix & 0x1FFFFF) << 42) | ((iy & 0x1FFFFF) << 21) | (it & 0x1FFFFF);
  };
  std::unordered_map<std::int64_t, Bin> bins;
  bins.reserve(particles.size());
  std::vector<std::int64_t> particle_bin(particles.size());
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const auto& p = particles[k].pose;
    const auto ix = static_cast<std::int64_t>(std::floor(p.x / cxy));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y / cxy));
    const auto it =
        std::min(static_cast<std::int64_t>(std::floor((p.yaw + kPi) / cyaw)), yaw_bins - 1);
    const auto kk = key(ix, iy, it);
    auto& b = bins[kk];
    b.ix = ix;
    b.iy = iy;
    b.it = it;
    particle_bin[k] = kk;
  }
  int clusters = 0;
  std::vector<std::int64_t> todo;
  for (auto& [k0, b0] : bins) {
    if (b0.cluster >= 0) continue;
    b0.cluster = clusters;
    todo.assign(1, k0);
    while (!todo.empty()) {
      const Bin b = bins[todo.back()];
      todo.pop_back();
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dt = -1; dt <= 1; ++dt) {
            const std::int64_t t = ((b.it + dt) % yaw_bins + yaw_bins) % yaw_bins;  // yaw wraps
            const auto it = bins.find(key(b.ix + dx, b.iy + dy, t));
            if (it == bins.end() || it->second.cluster >= 0) continue;
            it->second.cluster = clusters;
            todo.push_back(it->first);
          }
    }
    ++clusters;
  }
  label.resize(particles.size());
  for (std::size_t k = 0; k < particles.size(); ++k)
    label[k] = bins.at(particle_bin[k]).cluster;
  return static_cast<std::size_t>(clusters);
}

}  // namespace

const char* toString(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kNoMap:
      return "no map";
    case Status::kNotInitialized:
      return "not initialized";
    case Status::kInvalidInput:
      return "invalid input";
    case Status::kTimeWentBackwards:
      return "time went backwards";
    case Status::kNoFreeSpace:
      return "no free space";
    case Status::kSkipped:
      return "skipped (not moved enough)";
    case Status::kTooFewBeams:
      return "too few beams";
  }
  return "?";
}

std::vector<std::string> LocalizerParams::validate() const {
  std::vector<std::string> e;
  const auto& m = motion;
  for (const auto& [name, v] : {std::pair{"motion.rot_from_rot", m.rot_from_rot},
                                {"motion.rot_from_trans", m.rot_from_trans},
                                {"motion.trans_from_trans", m.trans_from_trans},
                                {"motion.trans_from_rot", m.trans_from_rot},
                                {"motion.strafe_from_trans", m.strafe_from_trans},
                                {"motion.min_trans_std_m", m.min_trans_std_m},
                                {"motion.min_rot_std_rad", m.min_rot_std_rad},
                                {"update_min_distance_m", update_min_distance_m},
                                {"update_min_angle_rad", update_min_angle_rad},
                                {"alpha_slow", alpha_slow},
                                {"alpha_fast", alpha_fast},
                                {"min_injection_ratio", min_injection_ratio}}) {
    if (!nonNegative(v)) e.push_back(std::string(name) + " must be finite and >= 0");
  }
  for (const auto& [name, v] : {std::pair{"sigma_hit_m", sigma_hit_m},
                                {"max_obstacle_distance_m", max_obstacle_distance_m},
                                {"range_max_m", range_max_m},
                                {"kld_err", kld_err},
                                {"bin_xy_m", bin_xy_m},
                                {"bin_yaw_rad", bin_yaw_rad},
                                {"cluster_xy_m", cluster_xy_m},
                                {"cluster_yaw_rad", cluster_yaw_rad}}) {
    if (!positive(v)) e.push_back(std::string(name) + " must be finite and > 0");
  }
  if (!nonNegative(z_hit) || !nonNegative(z_rand) || !(z_hit + z_rand > 0.0))
    e.push_back("z_hit and z_rand must be >= 0 with a positive sum");
  if (!nonNegative(range_min_m) || !(range_min_m < range_max_m))
    e.push_back("range_min_m must be >= 0 and < range_max_m");
  if (z_rand == 0.0 && z_hit > 0.0)
    e.push_back("z_rand must be > 0 (a beam on an unmapped obstacle would zero a particle)");
  if (max_beams < 3) e.push_back("max_beams must be >= 3");
  if (!(beam_weight > 0.0 && beam_weight <= 1.0)) e.push_back("beam_weight must be in (0, 1]");
  if (!nonNegative(hypothesis_evidence_cap_nats))
    e.push_back("hypothesis_evidence_cap_nats must be finite and >= 0");
  if (!nonNegative(unmapped_min_distance_m))
    e.push_back("unmapped_min_distance_m must be finite and >= 0");
  if (!(unmapped_max_fraction >= 0.0 && unmapped_max_fraction <= 1.0))
    e.push_back("unmapped_max_fraction must be in [0, 1]");
  if (!(unmapped_min_cluster_weight >= 0.0 && unmapped_min_cluster_weight <= 1.0))
    e.push_back("unmapped_min_cluster_weight must be in [0, 1]");
  if (global_yaw_samples < 0) e.push_back("global_yaw_samples must be >= 0");
  if (!nonNegative(global_spread_m)) e.push_back("global_spread_m must be finite and >= 0");
  if (!(ess_floor_ratio >= 0.0 && ess_floor_ratio < 1.0))
    e.push_back("ess_floor_ratio must be in [0, 1)");
  if (min_particles < 1 || max_particles < min_particles)
    e.push_back("need 1 <= min_particles <= max_particles");
  if (!(kld_z > 0.5 && kld_z < 1.0)) e.push_back("kld_z must be in (0.5, 1)");
  if (!(resample_ess_ratio > 0.0 && resample_ess_ratio <= 1.0))
    e.push_back("resample_ess_ratio must be in (0, 1]");
  if (alpha_slow > alpha_fast || alpha_fast > 1.0)
    e.push_back("need 0 <= alpha_slow <= alpha_fast <= 1");
  if (min_injection_ratio > 1.0) e.push_back("min_injection_ratio must be <= 1");
  return e;
}

MonteCarloLocalizer::MonteCarloLocalizer(LocalizerParams params)
    : params_(params), rng_(params_.seed) {
  const auto errors = params_.validate();
  if (!errors.empty()) {
    std::string all = "LocalizerParams:";
    for (const auto& e : errors)
      all += " " + e + ";";
    throw std::invalid_argument(all);
  }
}

Status MonteCarloLocalizer::setMap(const maps::OccupancyGrid& map, int occupied_threshold,
                                   int free_threshold) {
  if (!map.validate().empty()) return Status::kInvalidInput;
  map_ = map;
  free_threshold_ = free_threshold;
  const auto w = static_cast<std::size_t>(map.width);
  const auto h = static_cast<std::size_t>(map.height);
  // Squared distance in cells to the nearest occupied cell: columns, then rows.
  std::vector<double> grid(w * h);
  free_cells_.clear();
  for (std::size_t i = 0; i < w * h; ++i) {
    const std::int8_t v = map.data[i];  // -1 unknown, 0..100
    grid[i] = v >= occupied_threshold ? 0.0 : kInf;
    if (v >= 0 && v < free_threshold) free_cells_.push_back(static_cast<std::uint32_t>(i));
  }
  const std::size_t n = std::max(w, h);
  std::vector<double> f(n);
  std::vector<double> d(n);
  std::vector<double> z(n + 1);
  std::vector<int> v(n);
  for (std::size_t x = 0; x < w; ++x) {
    f.assign(h, 0.0);
    d.assign(h, 0.0);
    for (std::size_t y = 0; y < h; ++y)
      f[y] = grid[y * w + x];
    edt1d(f, v, z, d);
    for (std::size_t y = 0; y < h; ++y)
      grid[y * w + x] = f[y];
  }
  for (std::size_t y = 0; y < h; ++y) {
    f.assign(grid.begin() + static_cast<std::ptrdiff_t>(y * w),
             grid.begin() + static_cast<std::ptrdiff_t>((y + 1) * w));
    d.assign(w, 0.0);
    edt1d(f, v, z, d);
    std::copy(f.begin(), f.end(), grid.begin() + static_cast<std::ptrdiff_t>(y * w));
  }
  distance_m_.resize(w * h);
  for (std::size_t i = 0; i < w * h; ++i) {
    distance_m_[i] = static_cast<float>(
        std::min(std::sqrt(grid[i]) * map.resolution_m, params_.max_obstacle_distance_m));
  }
  has_map_ = true;
  particles_.clear();
  last_odom_.reset();
  return Status::kOk;
}

double MonteCarloLocalizer::distanceToObstacle(const Eigen::Vector2d& p) const {
  if (!has_map_) return params_.max_obstacle_distance_m;
  const auto cell = map_.worldToCell(p.x(), p.y());
  if (!cell) return params_.max_obstacle_distance_m;
  return distance_m_[map_.index(cell->x, cell->y)];
}

geometry::Pose2 MonteCarloLocalizer::randomFreePose() {
  std::uniform_int_distribution<std::size_t> pick(0, free_cells_.size() - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::uint32_t i = free_cells_[pick(rng_)];
  const std::uint32_t col = i % map_.width;
  const std::uint32_t row = i / map_.width;
  const double cx = static_cast<double>(col) + unit(rng_);
  const double cy = static_cast<double>(row) + unit(rng_);
  const double c = std::cos(map_.origin.yaw);
  const double s = std::sin(map_.origin.yaw);
  const double gx = cx * map_.resolution_m;
  const double gy = cy * map_.resolution_m;
  return {map_.origin.x + c * gx - s * gy, map_.origin.y + s * gx + c * gy,
          geometry::normalizeAngle(-kPi + 2.0 * kPi * unit(rng_))};
}

std::size_t MonteCarloLocalizer::removeUnmapped(const geometry::Pose2& pose,
                                                std::vector<Eigen::Vector2d>& points) const {
  const double min_d = params_.unmapped_min_distance_m;
  if (min_d <= 0.0 || points.empty()) return 0;
  const double occupied_m = 0.5 * map_.resolution_m;  // the field is 0 on occupied cells
  const Eigen::Matrix2d r = pose.rotation();
  const Eigen::Vector2d origin = pose.translation();
  auto unmapped = [&](const Eigen::Vector2d& p_base) {
    const Eigen::Vector2d e = r * p_base + origin;
    const auto cell = map_.worldToCell(e.x(), e.y());
    if (!cell) return false;
    const std::int8_t v = map_.data[map_.index(cell->x, cell->y)];
    if (v < 0 || v >= free_threshold_) return false;  // unknown or not free space
    if (distance_m_[map_.index(cell->x, cell->y)] < min_d) return false;
    // Sphere tracing on the distance field from the robot to the end point: an occupied cell
    // on the way means the return went through a mapped wall (a contradiction: kept).
    const double range = p_base.norm();
    const Eigen::Vector2d u = (e - origin) / std::max(range, 1e-9);
    double s = 0.0;
    while (s < range) {
      const double d = distanceToObstacle(origin + s * u);
      if (d < occupied_m) return false;
      s += std::max(d, occupied_m);
    }
    return true;
  };
  std::vector<Eigen::Vector2d> kept;
  kept.reserve(points.size());
  for (const auto& p : points)
    if (!unmapped(p)) kept.push_back(p);
  const std::size_t removed = points.size() - kept.size();
  if (static_cast<double>(removed) >
      params_.unmapped_max_fraction * static_cast<double>(points.size()))
    return 0;
  points.swap(kept);
  return removed;
}

Status MonteCarloLocalizer::setInitialPose(const geometry::Pose2& pose,
                                           const Eigen::Matrix3d& covariance) {
  if (!has_map_) return Status::kNoMap;
  if (!pose.isFinite() || !covariance.allFinite() || !covariance.isApprox(covariance.transpose()))
    return Status::kInvalidInput;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(covariance);
  if (es.eigenvalues().minCoeff() < -1e-12) return Status::kInvalidInput;
  const Eigen::Matrix3d l =
      es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  // As many as KLD asks for this spread, between the limits.
  const std::size_t n = static_cast<std::size_t>(params_.max_particles) / 2 >=
                                static_cast<std::size_t>(params_.min_particles)
                            ? static_cast<std::size_t>(params_.max_particles) / 2
                            : static_cast<std::size_t>(params_.min_particles);
  std::normal_distribution<double> g(0.0, 1.0);
  particles_.assign(n, Particle{});
  for (auto& p : particles_) {
    const Eigen::Vector3d e = l * Eigen::Vector3d(g(rng_), g(rng_), g(rng_));
    p.pose = {pose.x + e.x(), pose.y + e.y(), geometry::normalizeAngle(pose.yaw + e.z())};
    p.weight = 1.0 / static_cast<double>(n);
  }
  force_update_ = true;
  resetQuality();
  global_ = false;
  return Status::kOk;
}

Status MonteCarloLocalizer::setUniform() {
  if (!has_map_) return Status::kNoMap;
  if (free_cells_.empty()) return Status::kNoFreeSpace;
  const auto n = static_cast<std::size_t>(params_.max_particles);
  particles_.assign(n, Particle{});
  for (auto& p : particles_) {
    p.pose = randomFreePose();
    p.weight = 1.0 / static_cast<double>(n);
  }
  force_update_ = true;
  resetQuality();
  global_ = true;
  global_first_ = true;
  return Status::kOk;
}

Status MonteCarloLocalizer::predict(const geometry::Pose2& odom_pose, std::int64_t t_ns) {
  if (!has_map_) return Status::kNoMap;
  if (!odom_pose.isFinite()) return Status::kInvalidInput;
  if (last_odom_ && t_ns < last_odom_ns_) return Status::kTimeWentBackwards;
  if (!last_odom_ || particles_.empty()) {
    last_odom_ = odom_pose;
    last_odom_ns_ = t_ns;
    odom_at_last_update_ = odom_pose;
    return particles_.empty() ? Status::kNotInitialized : Status::kOk;
  }
  const geometry::Pose2 delta = last_odom_->inverse() * odom_pose;
  last_odom_ = odom_pose;
  last_odom_ns_ = t_ns;
  const double trans = std::hypot(delta.x, delta.y);
  const double rot = delta.yaw;
  if (trans < 1e-9 && std::abs(rot) < 1e-9) return Status::kOk;

  const auto& m = params_.motion;
  const double t2 = trans * trans;
  const double r2 = rot * rot;
  const double std_along =
      std::sqrt(m.trans_from_trans * t2 + m.trans_from_rot * r2) + m.min_trans_std_m;
  const double std_across =
      std::sqrt(m.strafe_from_trans * t2 + m.trans_from_rot * r2) + m.min_trans_std_m;
  const double std_rot = std::sqrt(m.rot_from_rot * r2 + m.rot_from_trans * t2) + m.min_rot_std_rad;
  const double bearing = trans > 1e-9 ? std::atan2(delta.y, delta.x) : 0.0;
  const double cb = std::cos(bearing);
  const double sb = std::sin(bearing);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& p : particles_) {
    const double ea = std_along * g(rng_);
    const double ec = std_across * g(rng_);
    const double er = std_rot * g(rng_);
    const geometry::Pose2 noisy{delta.x + ea * cb - ec * sb, delta.y + ea * sb + ec * cb,
                                delta.yaw + er};
    p.pose = p.pose * noisy;
  }
  return Status::kOk;
}

Status MonteCarloLocalizer::update(const geometry::LaserScanData& scan, std::int64_t t_ns,
                                   UpdateReport* report) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(scan.ranges_m.size());
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r)) continue;  // +inf: no return; NaN: no information
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    points.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return update(points, t_ns, report);
}

Status MonteCarloLocalizer::update(const std::vector<Eigen::Vector2d>& points, std::int64_t t_ns,
                                   UpdateReport* report) {
  (void)t_ns;  // the scan is taken at the last predicted pose; t_ns is for the caller's records
  if (!has_map_) return Status::kNoMap;
  if (particles_.empty()) return Status::kNotInitialized;
  if (!force_update_ && last_odom_) {
    const geometry::Pose2 moved = odom_at_last_update_.inverse() * *last_odom_;
    if (std::hypot(moved.x, moved.y) < params_.update_min_distance_m &&
        std::abs(moved.yaw) < params_.update_min_angle_rad) {
      return Status::kSkipped;
    }
  }

  // Usable beams, then evenly spaced ones among them.
  std::vector<Eigen::Vector2d> usable;
  usable.reserve(points.size());
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const double r = p.norm();
    if (r < params_.range_min_m || r > params_.range_max_m) continue;
    usable.push_back(p);
  }
  if (usable.size() < 3) return Status::kTooFewBeams;
  // Returns from unmapped obstacles, judged at the established estimate (not while the belief is
  // global or split between hypotheses: there is no established pose to judge them from).
  std::size_t unmapped_beams = 0;
  if (!global_ && params_.unmapped_min_distance_m > 0.0) {
    const PoseEstimate established = estimate();
    if (established.cluster_weight >= params_.unmapped_min_cluster_weight)
      unmapped_beams = removeUnmapped(established.pose, usable);
  }
  if (usable.size() < 3) return Status::kTooFewBeams;
  std::vector<Eigen::Vector2d> beams;
  const auto max_beams = static_cast<std::size_t>(params_.max_beams);
  if (usable.size() <= max_beams) {
    beams = std::move(usable);
  } else {
    beams.reserve(max_beams);
    const double stride = static_cast<double>(usable.size()) / static_cast<double>(max_beams);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double offset = unit(rng_) * stride;  // a different subset each scan
    for (std::size_t k = 0; k < max_beams; ++k) {
      const auto i = static_cast<std::size_t>(offset + static_cast<double>(k) * stride);
      beams.push_back(usable[std::min(i, usable.size() - 1)]);
    }
  }

  // Likelihood field: per particle the sum of log p over the beams.
  const double inv_res = 1.0 / map_.resolution_m;
  const double oc = std::cos(map_.origin.yaw);
  const double os = std::sin(map_.origin.yaw);
  const double norm = -0.5 / (params_.sigma_hit_m * params_.sigma_hit_m);
  const double rand_density = params_.z_rand / params_.range_max_m;
  const double far = params_.max_obstacle_distance_m;
  const double log_far = std::log(params_.z_hit * std::exp(norm * far * far) + rand_density);
  const auto w = static_cast<std::int64_t>(map_.width);
  const auto h = static_cast<std::int64_t>(map_.height);
  const double nb = static_cast<double>(beams.size());

  // Position spread of the prior cloud (sqrt of the trace of its x-y covariance).
  double mx = 0.0;
  double my = 0.0;
  double mxx = 0.0;
  double myy = 0.0;
  for (const auto& p : particles_) {
    mx += p.weight * p.pose.x;
    my += p.weight * p.pose.y;
    mxx += p.weight * p.pose.x * p.pose.x;
    myy += p.weight * p.pose.y * p.pose.y;
  }
  const double spread_m = std::sqrt(std::max(0.0, mxx - mx * mx + myy - my * my));
  // Global localization: while the particles are sparse, each stands for a region about as
  // wide as their spacing, so it is weighed with the likelihood smoothed over that region
  // (sigma grown by the spacing, spread / cbrt(N)): a particle 0.4 m from the true pose must
  // not count as a refuted hypothesis. The quality (augmented MCL) keeps the nominal sigma, so
  // w_slow learns what a fit looks like, not a blurred one.
  if (spread_m <= params_.global_spread_m) global_ = false;  // concentrated once: over
  const double spacing_m = global_ ? params_.global_smoothing * spread_m /
                                         std::cbrt(static_cast<double>(particles_.size()))
                                   : 0.0;
  const double sigma_eff = std::hypot(params_.sigma_hit_m, spacing_m);
  const bool smoothed = sigma_eff > params_.sigma_hit_m * 1.01;
  const double norm_eff = -0.5 / (sigma_eff * sigma_eff);
  const double log_far_eff =
      std::log(params_.z_hit * std::exp(norm_eff * far * far) + rand_density);
  // Sum over the beams of log p for a pose (cell coordinates inside).
  auto scanLog = [&](const geometry::Pose2& p, double norm_x, double log_far_x) {
    const double c = std::cos(p.yaw - map_.origin.yaw);
    const double s = std::sin(p.yaw - map_.origin.yaw);
    const double px = p.x - map_.origin.x;
    const double py = p.y - map_.origin.y;
    const double gx = (oc * px + os * py) * inv_res;
    const double gy = (-os * px + oc * py) * inv_res;
    double sum_log = 0.0;
    for (const auto& b : beams) {
      const double bx = gx + (c * b.x() - s * b.y()) * inv_res;
      const double by = gy + (s * b.x() + c * b.y()) * inv_res;
      const auto ix = static_cast<std::int64_t>(std::floor(bx));
      const auto iy = static_cast<std::int64_t>(std::floor(by));
      if (ix < 0 || iy < 0 || ix >= w || iy >= h) {
        sum_log += log_far_x;
        continue;
      }
      const double d = distance_m_[static_cast<std::size_t>(iy * w + ix)];
      sum_log += std::log(params_.z_hit * std::exp(norm_x * d * d) + rand_density);
    }
    return sum_log;
  };
  std::vector<double> prior_log(particles_.size());
  for (std::size_t k = 0; k < particles_.size(); ++k)
    prior_log[k] = std::log(std::max(particles_[k].weight, 1e-300));
  // The first scan after setUniform() draws each particle's yaw from the scan: of
  // global_yaw_samples headings (evenly spaced from its random one) one is drawn in proportion
  // to its (smoothed) likelihood, and the particle's weight is corrected so that after this
  // update it is the mean likelihood over the headings (exact importance sampling). A uniform
  // cloud then has its headings where the scan fits rather than a few degrees off.
  if (global_first_ && params_.global_yaw_samples > 1) {
    const auto ky = static_cast<std::size_t>(params_.global_yaw_samples);
    std::vector<double> lj(ky);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (std::size_t k = 0; k < particles_.size(); ++k) {
      geometry::Pose2 q = particles_[k].pose;
      const double yaw0 = q.yaw;
      double max_l = -kInf;
      for (std::size_t j = 0; j < ky; ++j) {
        q.yaw = yaw0 + 2.0 * kPi * static_cast<double>(j) / static_cast<double>(ky);
        lj[j] = params_.beam_weight * scanLog(q, norm_eff, log_far_eff);
        max_l = std::max(max_l, lj[j]);
      }
      double sum = 0.0;
      for (auto& l : lj)
        sum += std::exp(l - max_l);
      double u = unit(rng_) * sum;
      std::size_t pick = ky - 1;
      for (std::size_t j = 0; j < ky; ++j) {
        u -= std::exp(lj[j] - max_l);
        if (u <= 0.0) {
          pick = j;
          break;
        }
      }
      particles_[k].pose.yaw = geometry::normalizeAngle(
          yaw0 + 2.0 * kPi * static_cast<double>(pick) / static_cast<double>(ky));
      prior_log[k] += std::log(sum / static_cast<double>(ky)) + max_l - lj[pick];
    }
  }
  global_first_ = false;
  std::vector<double> beam_log(particles_.size());
  std::vector<double> quality(particles_.size());  // geometric-mean beam likelihood
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    const auto& p = particles_[k].pose;
    const double sum_log = scanLog(p, norm, log_far);
    beam_log[k] = smoothed ? scanLog(p, norm_eff, log_far_eff) : sum_log;
    quality[k] = std::exp(sum_log / nb);
  }
  // Normalised weights and their effective sample size for a beam exponent.
  std::vector<double> weights(particles_.size());
  auto weigh = [&](double exponent) {
    double max_log = -kInf;
    for (std::size_t k = 0; k < weights.size(); ++k) {
      weights[k] = prior_log[k] + exponent * beam_log[k];
      max_log = std::max(max_log, weights[k]);
    }
    double sum = 0.0;
    for (auto& x : weights) {
      x = std::exp(x - max_log);
      sum += x;
    }
    double sum_sq = 0.0;
    for (auto& x : weights) {
      x /= sum;
      sum_sq += x * x;
    }
    return 1.0 / sum_sq;
  };
  double exponent = params_.beam_weight;
  double ess = weigh(exponent);
  // Augmented MCL. The measurement quality is the mean of the particles' qualities under their
  // new weights: how well the belief's likely part explains the scan. (AMCL weighs them with
  // the prior weights; then the injected particles' own poor fit lowers w_fast, which injects
  // more: with w_slow learnt from good tracking, that feedback floods a right cloud.)
  double w_avg = 0.0;
  for (std::size_t k = 0; k < weights.size(); ++k)
    w_avg += weights[k] * quality[k];
  // Both averages are exponential averages started at 0 and divided by their
  // total weight (1 - (1 - alpha)^n, Adam's bias correction): early on they are plain means of
  // the qualities so far. AMCL leaves them biased towards 0, so it cannot inject for the first
  // hundreds of updates; started at the first quality instead, w_slow would stay at the spread
  // start cloud's low quality for 1 / alpha_slow updates and miss a kidnap (or a cloud that
  // settled in the wrong place) that still scores above it.
  auto average = [w_avg](double alpha, double& sum, double& decay) {
    if (alpha <= 0.0) return w_avg;
    sum += alpha * (w_avg - sum);
    decay *= 1.0 - alpha;
    return decay < 1.0 ? sum / (1.0 - decay) : w_avg;
  };
  w_slow_ = average(params_.alpha_slow, slow_sum_, slow_decay_);
  w_fast_ = average(params_.alpha_fast, fast_sum_, fast_decay_);
  double inject = 0.0;
  if (params_.alpha_slow > 0.0 && w_slow_ > 0.0) inject = std::max(0.0, 1.0 - w_fast_ / w_slow_);
  if (inject < params_.min_injection_ratio) inject = 0.0;

  const double ess_floor = params_.ess_floor_ratio * static_cast<double>(particles_.size());
  if (ess < ess_floor && spread_m > params_.ess_floor_min_spread_m) {
    double lo = 0.0;
    double hi = exponent;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (weigh(mid) < ess_floor ? hi : lo) = mid;
    }
    exponent = lo;
    ess = weigh(exponent);
  }
  // Hypotheses (clusters): during global localization none, otherwise the established one (the
  // heaviest before this scan), falls more than hypothesis_evidence_cap_nats behind the best
  // one per scan; within a cluster the weights are the full posterior's.
  bool evidence_capped = false;
  if (params_.hypothesis_evidence_cap_nats > 0.0) {
    std::vector<int> label;
    const std::size_t nc =
        clusterLabels(particles_, params_.cluster_xy_m, params_.cluster_yaw_rad, label);
    // Per cluster: log prior mass and log posterior mass (log-sum-exp about a shared maximum).
    std::vector<double> log_post(particles_.size());
    double max_post = -kInf;
    double max_prior = -kInf;
    for (std::size_t k = 0; k < particles_.size(); ++k) {
      log_post[k] = prior_log[k] + exponent * beam_log[k];
      max_post = std::max(max_post, log_post[k]);
      max_prior = std::max(max_prior, prior_log[k]);
    }
    std::vector<double> prior_mass(nc, 0.0);
    std::vector<double> post_mass(nc, 0.0);
    for (std::size_t k = 0; k < particles_.size(); ++k) {
      const auto c = static_cast<std::size_t>(label[k]);
      prior_mass[c] += std::exp(prior_log[k] - max_prior);
      post_mass[c] += std::exp(log_post[k] - max_post);
    }
    std::vector<double> evidence(nc);  // log(posterior mass / prior mass), up to a constant
    double best = -kInf;
    for (std::size_t c = 0; c < nc; ++c) {
      evidence[c] = std::log(std::max(post_mass[c], 1e-300)) + max_post -
                    std::log(std::max(prior_mass[c], 1e-300)) - max_prior;
      best = std::max(best, evidence[c]);
    }
    const double lowest = best - params_.hypothesis_evidence_cap_nats;
    const auto heaviest = static_cast<std::size_t>(
        std::max_element(prior_mass.begin(), prior_mass.end()) - prior_mass.begin());
    double max_log = -kInf;
    for (std::size_t k = 0; k < particles_.size(); ++k) {
      const auto c = static_cast<std::size_t>(label[k]);
      if (evidence[c] < lowest && (global_ || c == heaviest)) {
        log_post[k] += lowest - evidence[c];
        evidence_capped = true;
      }
      max_log = std::max(max_log, log_post[k]);
    }
    if (evidence_capped) {
      double sum = 0.0;
      for (std::size_t k = 0; k < particles_.size(); ++k) {
        weights[k] = std::exp(log_post[k] - max_log);
        sum += weights[k];
      }
      double sum_sq = 0.0;
      for (auto& x : weights) {
        x /= sum;
        sum_sq += x * x;
      }
      ess = 1.0 / sum_sq;
    }
  }
  for (std::size_t k = 0; k < particles_.size(); ++k)
    particles_[k].weight = weights[k];

  // A capped scan resamples too: the capped weights hold the ESS at the floor, so without a
  // resampling the next scan could add nothing (its exponent would bisect to 0).
  const bool capped = exponent < params_.beam_weight;
  const bool resampled =
      ess < params_.resample_ess_ratio * static_cast<double>(particles_.size()) || inject > 0.0 ||
      capped;
  if (resampled) resample(inject);
  force_update_ = false;
  if (last_odom_) odom_at_last_update_ = *last_odom_;
  if (report != nullptr) {
    report->beams_used = beams.size();
    report->unmapped_beams = unmapped_beams;
    report->ess_before = ess;
    report->exponent = exponent;
    report->evidence_capped = evidence_capped;
    report->resampled = resampled;
    report->injection_ratio = inject;
    report->particles = particles_.size();
  }
  return Status::kOk;
}

void MonteCarloLocalizer::resetQuality() {
  w_slow_ = w_fast_ = slow_sum_ = fast_sum_ = 0.0;
  slow_decay_ = fast_decay_ = 1.0;
}

void MonteCarloLocalizer::resample(double injection_ratio) {
  // Low-variance (systematic) draws at the largest count, in random order, so the KLD rule can
  // stop after any prefix and still have an unbiased sample.
  const auto n_max = static_cast<std::size_t>(params_.max_particles);
  std::vector<std::size_t> draws(n_max);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double step = 1.0 / static_cast<double>(n_max);
  double u = unit(rng_) * step;
  double c = particles_[0].weight;
  std::size_t i = 0;
  for (std::size_t m = 0; m < n_max; ++m) {
    while (u > c && i + 1 < particles_.size()) {
      ++i;
      c += particles_[i].weight;
    }
    draws[m] = i;
    u += step;
  }
  std::shuffle(draws.begin(), draws.end(), rng_);

  const double z = normalQuantile(params_.kld_z);
  std::unordered_set<std::int64_t> bins;
  bins.reserve(n_max * 2);
  std::vector<Particle> next;
  next.reserve(n_max);
  const bool can_inject = injection_ratio > 0.0 && !free_cells_.empty();
  for (std::size_t m = 0; m < n_max; ++m) {
    Particle p;
    p.pose =
        can_inject && unit(rng_) < injection_ratio ? randomFreePose() : particles_[draws[m]].pose;
    bins.insert(BinKey::of(p.pose, params_.bin_xy_m, params_.bin_yaw_rad));
    next.push_back(p);
    const std::size_t n = next.size();
    if (n >= static_cast<std::size_t>(params_.min_particles) &&
        static_cast<double>(n) >= kldBound(bins.size(), params_.kld_err, z)) {
      break;
    }
  }
  for (auto& p : next)
    p.weight = 1.0 / static_cast<double>(next.size());
  particles_ = std::move(next);
}

PoseEstimate MonteCarloLocalizer::estimate() const {
  PoseEstimate out;
  if (particles_.empty()) return out;
  std::vector<int> label;
  const std::size_t clusters =
      clusterLabels(particles_, params_.cluster_xy_m, params_.cluster_yaw_rad, label);
  std::vector<double> cluster_w(clusters, 0.0);
  for (std::size_t k = 0; k < particles_.size(); ++k)
    cluster_w[static_cast<std::size_t>(label[k])] += particles_[k].weight;
  const int best =
      static_cast<int>(std::max_element(cluster_w.begin(), cluster_w.end()) - cluster_w.begin());
  double sx = 0.0;
  double sy = 0.0;
  double sc = 0.0;
  double ss = 0.0;
  double sw = 0.0;
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    if (label[k] != best) continue;
    const auto& p = particles_[k];
    sx += p.weight * p.pose.x;
    sy += p.weight * p.pose.y;
    sc += p.weight * std::cos(p.pose.yaw);
    ss += p.weight * std::sin(p.pose.yaw);
    sw += p.weight;
  }
  out.pose = {sx / sw, sy / sw, std::atan2(ss, sc)};
  for (const auto& p : particles_) {
    const Eigen::Vector3d e(p.pose.x - out.pose.x, p.pose.y - out.pose.y,
                            geometry::angleDifference(p.pose.yaw, out.pose.yaw));
    out.covariance += p.weight * e * e.transpose();
  }
  out.cluster_weight = sw;
  out.clusters = clusters;
  return out;
}

}  // namespace amr::localization
