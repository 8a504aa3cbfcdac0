#pragma once

// Monte Carlo localization in a known occupancy grid (AMCL-like, no DDS, no clock): an
// omnidirectional (Mecanum) motion model, a likelihood-field sensor model from a distance
// transform computed once per map, a KLD-adaptive particle count, low-variance resampling when
// the effective sample size drops, and random-particle injection (augmented MCL) to recover from
// a kidnap, returns from unmapped obstacles left out (judged at the established pose), with
// guards against a confident wrong pick (per-scan evidence cap between
// hypotheses; during global localization a smoothed likelihood and headings drawn from the
// first scan). Step API: predict() with each odometry pose, update() with each scan, then read
// estimate(). See docs/mapping.md "Localization".

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/laser_scan.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/maps/occupancy_grid.hpp"

namespace amr::localization {

/// Odometry noise of the omnidirectional model. The odometry increment between two predict()
/// calls, in the robot frame at the earlier pose, is (dx, dy, dyaw); trans = hypot(dx, dy).
/// Each particle moves by that increment plus zero-mean Gaussian noise with variances
///   along the direction of travel:  trans_from_trans * trans^2 + trans_from_rot * dyaw^2
///   across it (strafe):             strafe_from_trans * trans^2 + trans_from_rot * dyaw^2
///   in yaw:                         rot_from_rot * dyaw^2 + rot_from_trans * trans^2
/// AMCL's omni model names them alpha1 = rot_from_rot, alpha2 = rot_from_trans,
/// alpha3 = trans_from_trans, alpha4 = trans_from_rot, alpha5 = strafe_from_trans (the same
/// meaning; here the noise is applied in the particle's own frame, exactly composed).
struct MotionNoise {
  double rot_from_rot = 0.05;       // rad^2 / rad^2      (alpha1)
  double rot_from_trans = 0.02;     // rad^2 / m^2        (alpha2)
  double trans_from_trans = 0.02;   // m^2 / m^2          (alpha3)
  double trans_from_rot = 0.005;    // m^2 / rad^2        (alpha4)
  double strafe_from_trans = 0.02;  // m^2 / m^2          (alpha5)
  double min_trans_std_m = 0.002;   // per predict with motion: keeps particles apart
  double min_rot_std_rad = 0.002;
};

struct LocalizerParams {
  MotionNoise motion;

  // Likelihood field. Per beam end point at distance d from the nearest occupied cell
  // (d clamped to max_obstacle_distance_m; an end point outside the map counts as the clamp):
  // p = z_hit * exp(-d^2 / (2 sigma_hit^2)) + z_rand / range_max. A particle's weight is
  // multiplied by exp(beam_weight * sum(log p)): beam_weight < 1 tempers the assumption that
  // beams are independent (neighbouring beams are not), which otherwise makes the filter
  // overconfident and collapse.
  double z_hit = 0.9;
  double z_rand = 0.1;
  double sigma_hit_m = 0.10;
  double max_obstacle_distance_m = 2.0;
  double range_max_m = 12.0;  // beams longer than this are skipped (and the z_rand density)
  double range_min_m = 0.05;
  int max_beams = 60;        // beams used per update, evenly spaced over the valid ones
  double beam_weight = 0.5;  // (0, 1]
  // Unmapped obstacles (AMCL's beam skip, decided at the established pose): seen from the
  // estimate (when its cluster holds at least unmapped_min_cluster_weight of the weight, outside
  // global localization), an end point in known free space at least unmapped_min_distance_m
  // from every mapped obstacle, with no occupied cell between the robot and it, can only be a
  // return from something the map does not have (a pallet, a person): such beams are left out
  // for every particle and from the quality (augmented MCL), so they neither pull the cloud onto
  // a pose where they would land on a wall nor read as a kidnap. A return through a mapped wall
  // is kept (a contradiction, not an unmapped object). If more than unmapped_max_fraction of
  // the usable beams are so classified, all are used (the estimate is probably wrong).
  double unmapped_min_distance_m = 0.3;      // >= 0; 0 turns it off
  double unmapped_max_fraction = 0.7;        // [0, 1]
  double unmapped_min_cluster_weight = 0.5;  // [0, 1]
  // Information cap per scan while the belief is spread (position spread, sqrt of the trace of
  // the x-y covariance, above ess_floor_min_spread_m): when one scan would leave fewer than
  // ess_floor_ratio * N effective particles, its exponent is lowered (bisection) until it leaves
  // that many, and the cloud is resampled. Off by default: the hypothesis cap below keeps
  // mirrored hypotheses without starving a kidnap recovery, which this floor did.
  double ess_floor_ratio = 0.0;         // [0, 1); 0 (default) turns it off
  double ess_floor_min_spread_m = 1.0;  // >= 0
  // Hypotheses: the particles grouped as for the estimate (clusters). One scan may leave a
  // hypothesis at most hypothesis_evidence_cap_nats behind the best one (a cluster that loses
  // more is put back at best - cap; within a cluster the weights stay the full posterior's).
  // Scans from nearly the same pose share the same map errors, so their Bayes factors between
  // distant hypotheses are not independent: a hypothesis must lose scan after scan to go.
  // During global localization every hypothesis is kept so; otherwise only the established one
  // (the heaviest before the scan), so a few random particles that one scan spoilt by an
  // unmapped obstacle happens to favour cannot take the estimate, while after a kidnap the
  // right newcomer takes over in about log(N) / cap scans. 0 turns it off.
  double hypothesis_evidence_cap_nats = 0.5;  // >= 0
  // Global localization runs from setUniform() until the cloud's position spread first falls
  // to global_spread_m. Meanwhile the particles are sparse and each stands for the region
  // around it, so the likelihood is smoothed over it: sigma_hit grows to
  // hypot(sigma_hit, global_smoothing * spread / cbrt(N)) (a particle 0.4 m from the true pose
  // is not a refuted hypothesis). And the first scan draws every particle's heading: of
  // global_yaw_samples headings one in proportion to its likelihood, the weight corrected to
  // the mean over them (exact importance sampling), so that a uniform cloud has particles near
  // the true pose with about the true heading rather than by luck.
  double global_spread_m = 0.3;   // >= 0
  double global_smoothing = 1.0;  // >= 0; 0 turns it off
  int global_yaw_samples = 36;    // >= 0; 0 or 1 turns it off

  // Update gating: a scan is used only once the odometry moved this much since the last used
  // scan (AMCL's update_min_d / update_min_a), so a standing robot does not collapse its cloud
  // on one repeated scan. The first scan after setInitialPose()/setUniform() is always used.
  double update_min_distance_m = 0.05;
  double update_min_angle_rad = 0.05;

  // KLD-adaptive particle count (Fox 2003): enough particles that the sample-based estimate
  // is within kld_err (KL divergence) of the true posterior with probability given by kld_z
  // (upper standard normal quantile), on a histogram of bin_xy_m x bin_xy_m x bin_yaw_rad.
  int min_particles = 200;
  int max_particles = 5000;
  double kld_err = 0.05;
  double kld_z = 0.99;
  double bin_xy_m = 0.25;
  double bin_yaw_rad = 0.17453292519943295;  // 10 deg

  // Resampling (low variance) only when the effective sample size 1 / sum(w^2) falls below
  // resample_ess_ratio * N, or when random particles are due.
  double resample_ess_ratio = 0.5;  // (0, 1]

  // Augmented MCL: w_slow and w_fast track the measurement quality with these rates: the mean,
  // under the particles' new weights, of each particle's geometric-mean beam likelihood (so it
  // does not depend on the number of beams); both bias-corrected exponential averages (their
  // first values are plain means). max(0, 1 - w_fast / w_slow) of the resampled particles are
  // drawn uniformly over the free space. 0 < alpha_slow << alpha_fast <= 1;
  // alpha_slow = alpha_fast = 0 turns it off.
  double alpha_slow = 0.001;
  double alpha_fast = 0.1;
  // Injection below this fraction is ignored (steady-state jitter of w_fast).
  double min_injection_ratio = 0.02;

  // Estimate: particles are grouped into clusters (connected histogram bins of
  // cluster_xy_m x cluster_xy_m x cluster_yaw_rad); the pose is the weighted mean of the
  // heaviest cluster, and the covariance is that of ALL particles about that pose, so several
  // modes (a symmetric corridor) show as a large covariance instead of a confident wrong one.
  double cluster_xy_m = 0.5;
  double cluster_yaw_rad = 0.5235987755982988;  // 30 deg

  std::uint64_t seed = 1;

  /// Readable problems; empty if the parameters are usable.
  std::vector<std::string> validate() const;
};

struct Particle {
  geometry::Pose2 pose;  // base_footprint in the map frame
  double weight = 0.0;   // normalised: the particles' weights sum to 1
};

struct PoseEstimate {
  geometry::Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // x, y, yaw (m^2, m*rad, rad^2)
  double cluster_weight = 0.0;  // share of the weight in the reported cluster, (0, 1]
  std::size_t clusters = 0;
};

enum class Status {
  kOk,
  kNoMap,              // setMap() first
  kNotInitialized,     // setInitialPose() or setUniform() first
  kInvalidInput,       // non-finite pose or covariance, covariance not positive semi-definite
  kTimeWentBackwards,  // t_ns older than the previous predict()
  kNoFreeSpace,        // setUniform() on a map without free cells
  kSkipped,            // update(): not moved enough since the last used scan (gating)
  kTooFewBeams,        // update(): fewer than 3 usable beams
};
const char* toString(Status status);

struct UpdateReport {
  std::size_t beams_used = 0;
  std::size_t unmapped_beams = 0;  // usable beams left out as returns from unmapped obstacles
  double ess_before = 0.0;         // effective sample size after weighting
  double exponent = 0.0;         // the beam exponent used (beam_weight, or lower: ess_floor_ratio)
  bool evidence_capped = false;  // a hypothesis was kept at hypothesis_evidence_cap_nats
  bool resampled = false;
  double injection_ratio = 0.0;  // share of random particles drawn at this resampling
  std::size_t particles = 0;     // after the update
};

class MonteCarloLocalizer {
 public:
  /// Throws std::invalid_argument if params.validate() reports errors (configuration).
  explicit MonteCarloLocalizer(LocalizerParams params);

  /// Precomputes the distance field and the free cells (once per map). Occupied: value >=
  /// occupied_threshold; free: 0 <= value < free_threshold. Returns kInvalidInput for an
  /// invalid grid. Clears the particles (initialise again).
  Status setMap(const maps::OccupancyGrid& map, int occupied_threshold = 65,
                int free_threshold = 20);

  /// Gaussian cloud of max(min_particles, ...) particles about pose (covariance x, y, yaw).
  Status setInitialPose(const geometry::Pose2& pose, const Eigen::Matrix3d& covariance);
  /// Global localization: max_particles particles uniformly over the free cells, yaw uniform.
  Status setUniform();

  /// Odometry pose (odom frame) at t_ns. The first call after initialisation only records it;
  /// later calls move the particles by the increment since the previous one.
  Status predict(const geometry::Pose2& odom_pose, std::int64_t t_ns);

  /// End points in base_footprint (NaN / inf skipped), measured at the last predicted pose.
  Status update(const std::vector<Eigen::Vector2d>& points_base, std::int64_t t_ns,
                UpdateReport* report = nullptr);
  /// A scan in base_footprint (REP-117: +-inf and NaN rays carry no end point: skipped).
  Status update(const geometry::LaserScanData& scan_base, std::int64_t t_ns,
                UpdateReport* report = nullptr);

  bool initialized() const { return !particles_.empty(); }
  /// Valid when initialized().
  PoseEstimate estimate() const;
  const std::vector<Particle>& particles() const { return particles_; }
  const LocalizerParams& params() const { return params_; }
  double wSlow() const { return w_slow_; }
  double wFast() const { return w_fast_; }

  /// Distance to the nearest occupied cell at a map point (metres, clamped); for tests.
  double distanceToObstacle(const Eigen::Vector2d& map_point) const;

 private:
  geometry::Pose2 randomFreePose();
  /// Removes the returns from unmapped obstacles seen from pose (see unmapped_min_distance_m)
  /// and returns how many; none if they are more than unmapped_max_fraction of points.
  std::size_t removeUnmapped(const geometry::Pose2& pose,
                             std::vector<Eigen::Vector2d>& points) const;
  void resample(double injection_ratio);
  void resetQuality();

  LocalizerParams params_;
  std::mt19937_64 rng_;
  maps::OccupancyGrid map_;  // geometry only (data kept for free cells)
  bool has_map_ = false;
  int free_threshold_ = 20;                // setMap()'s
  std::vector<float> distance_m_;          // per cell, clamped
  std::vector<std::uint32_t> free_cells_;  // cell indices
  std::vector<Particle> particles_;
  std::optional<geometry::Pose2> last_odom_;
  std::int64_t last_odom_ns_ = 0;
  geometry::Pose2 odom_at_last_update_;
  bool force_update_ = true;
  double w_slow_ = 0.0;
  double w_fast_ = 0.0;
  double slow_sum_ = 0.0;  // the averages before their bias correction
  double fast_sum_ = 0.0;
  double slow_decay_ = 1.0;  // (1 - alpha)^updates
  double fast_decay_ = 1.0;
  bool global_ = false;        // since setUniform(), until the cloud first concentrates
  bool global_first_ = false;  // the first update after setUniform() (headings from the scan)
};

}  // namespace amr::localization
