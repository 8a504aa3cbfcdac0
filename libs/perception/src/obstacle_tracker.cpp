#include "amr/perception/obstacle_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace amr::perception {

namespace {

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const auto& e : errors)
    s += (s.empty() ? "" : "; ") + e;
  return s;
}

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

}  // namespace

std::vector<std::string> TrackerParams::validate() const {
  std::vector<std::string> e;
  if (!positive(filter.acceleration_std_mps2))
    e.emplace_back("filter.acceleration_std_mps2 must be finite and > 0");
  if (!positive(filter.measurement_std_m))
    e.emplace_back("filter.measurement_std_m must be finite and > 0");
  if (!positive(filter.initial_velocity_std_mps))
    e.emplace_back("filter.initial_velocity_std_mps must be finite and > 0");
  if (!positive(gate_chi2)) e.emplace_back("gate_chi2 must be finite and > 0");
  if (!(std::isfinite(min_gate_radius_m) && min_gate_radius_m >= 0.0))
    e.emplace_back("min_gate_radius_m must be finite and >= 0");
  if (!positive(max_association_distance_m))
    e.emplace_back("max_association_distance_m must be finite and > 0");
  if (confirm_hits < 1) e.emplace_back("confirm_hits must be >= 1");
  if (max_misses < 1) e.emplace_back("max_misses must be >= 1");
  if (!(std::isfinite(moving_speed_mps) && moving_speed_mps >= 0.0))
    e.emplace_back("moving_speed_mps must be finite and >= 0");
  if (!(std::isfinite(moving_chi2) && moving_chi2 >= 0.0))
    e.emplace_back("moving_chi2 must be finite and >= 0");
  if (!(std::isfinite(min_moving_displacement_m) && min_moving_displacement_m >= 0.0))
    e.emplace_back("min_moving_displacement_m must be finite and >= 0");
  if (!(std::isfinite(viewpoint_offset_m) && viewpoint_offset_m >= 0.0))
    e.emplace_back("viewpoint_offset_m must be finite and >= 0");
  if (!(std::isfinite(radius_smoothing) && radius_smoothing > 0.0 && radius_smoothing <= 1.0))
    e.emplace_back("radius_smoothing must be in (0, 1]");
  return e;
}

std::vector<std::string> ObstacleTrackerParams::validate() const {
  std::vector<std::string> e;
  for (const auto& s : background.validate())
    e.push_back("background." + s);
  for (const auto& s : blobs.validate())
    e.push_back("blobs." + s);
  for (const auto& s : tracks.validate())
    e.push_back("tracks." + s);
  return e;
}

namespace {
const ObstacleTrackerParams& checked(const ObstacleTrackerParams& p) {
  const auto errors = p.validate();
  if (!errors.empty()) throw std::invalid_argument("ObstacleTrackerParams: " + joined(errors));
  return p;
}
}  // namespace

ObstacleTracker::ObstacleTracker(ObstacleTrackerParams params)
    : params_(checked(params)), background_(params_.background), blobs_(params_.blobs) {}

void ObstacleTracker::reset() {
  background_.reset();
  tracks_.clear();
  filters_.clear();
  detections_.clear();
  have_time_ = false;
}

void ObstacleTracker::refresh(Track& track, const TrackFilter& filter) const {
  const TrackerParams& p = params_.tracks;
  track.position_m = filter.position();
  track.velocity_mps = filter.velocity();
  track.covariance = filter.covariance();
  track.confirmed = track.confirmed || track.hits >= p.confirm_hits;
  const Eigen::Vector2d v = filter.velocity();
  const double chi2 = v.dot(filter.velocityCovariance().ldlt().solve(v));
  bool travelled = true;
  if (p.min_moving_displacement_m > 0.0) {
    const Eigen::Matrix2d pp = filter.positionCovariance();
    // Largest eigenvalue of the 2x2 position covariance.
    const double half_tr = 0.5 * (pp(0, 0) + pp(1, 1));
    const double det = pp(0, 0) * pp(1, 1) - pp(0, 1) * pp(1, 0);
    const double sigma =
        std::sqrt(std::max(0.0, half_tr + std::sqrt(std::max(0.0, half_tr * half_tr - det))));
    travelled = (filter.position() - track.birth_position_m).norm() >
                p.min_moving_displacement_m + 3.0 * sigma;
  }
  track.moving =
      track.confirmed && v.norm() > p.moving_speed_mps && chi2 > p.moving_chi2 && travelled;
}

Eigen::Vector2d ObstacleTracker::measurement(const Track& track, const Detection& d) const {
  const TrackerParams& p = params_.tracks;
  // A silhouette narrower than the track's radius is partly hidden (a blocked sector, another
  // object in front of it): its centre lies at least the track's radius behind its front. The
  // gate uses the same measurement as the correction: an object re-emerging from behind another
  // is seen narrow first, and its narrow silhouette's centre lies too near the sensor.
  if (p.use_track_radius && track.hits >= p.confirm_hits && d.radius_m < track.radius_m)
    return d.sensor_m + d.sight * (d.front_m + track.radius_m) + d.lateral_m;
  return d.position_m;
}

double ObstacleTracker::viewpointStd(const Track& track, const Detection& d,
                                     const Eigen::Vector2d& z) const {
  const double offset = params_.tracks.viewpoint_offset_m;
  if (offset <= 0.0) return 0.0;
  // Within the offset itself the ratio is capped at 1: the silhouette is then anywhere on the
  // object.
  const double q = std::min(1.0, offset / std::max((z - d.sensor_m).norm(), 1e-3));
  return track.radius_m * q * q;
}

void ObstacleTracker::associate() {
  const TrackerParams& p = params_.tracks;
  pairs_.clear();
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    for (std::size_t d = 0; d < detections_.size(); ++d) {
      const Track& track = tracks_[t];
      const Detection& det = detections_[d];
      const Eigen::Vector2d z = measurement(track, det);
      const double dist = (z - filters_[t].position()).norm();
      if (dist > p.max_association_distance_m) continue;
      const double d2 = filters_[t].mahalanobis2(z, viewpointStd(track, det, z));
      // A partial silhouette's centre is uncertain by the width that is hidden (which side is
      // cut is unknown): a person re-emerging from behind another, seen as a sliver, lay just
      // outside the gate of its own coasting track and got a new identity.
      const double hidden_m = p.use_track_radius && track.hits >= p.confirm_hits
                                  ? std::max(0.0, track.radius_m - det.radius_m)
                                  : 0.0;
      if (d2 <= p.gate_chi2 || dist <= p.min_gate_radius_m + hidden_m) pairs_.push_back({d2, t, d});
    }
  }
  // Confirmed tracks first, then tentative ones with the detections left; nearest first within
  // each. A tentative track started by a partial silhouette of an object that was hidden (a
  // person re-emerging from behind another) would otherwise take the detections of the object's
  // coasting confirmed track, which then dies and hands the object a new identity.
  std::sort(pairs_.begin(), pairs_.end(), [this](const Pair& a, const Pair& b) {
    const bool ca = tracks_[a.track].confirmed;
    const bool cb = tracks_[b.track].confirmed;
    if (ca != cb) return ca;
    return a.d2 < b.d2;
  });
  assigned_.assign(tracks_.size(), -1);
  used_.assign(detections_.size(), false);
  for (const Pair& pr : pairs_) {
    if (assigned_[pr.track] >= 0 || used_[pr.detection]) continue;
    assigned_[pr.track] = static_cast<int>(pr.detection);
    used_[pr.detection] = true;
  }
}

std::vector<Track> ObstacleTracker::update(const costmap::Costmap& local_window,
                                           const geometry::Pose2& odom_to_base, std::int64_t t_ns) {
  ++counters_.frames;
  if (!std::isfinite(odom_to_base.x) || !std::isfinite(odom_to_base.y)) {
    ++counters_.invalid_frames;
    return {};
  }
  const FrameStatus status = background_.update(local_window, t_ns);
  if (status == FrameStatus::kInvalid) {
    ++counters_.invalid_frames;
    return {};
  }
  if (status == FrameStatus::kRestarted) {
    ++counters_.restarts;
    counters_.tracks_dropped += tracks_.size();
    tracks_.clear();
    filters_.clear();
  }
  const double dt_s = have_time_ ? 1e-9 * static_cast<double>(t_ns - last_ns_) : 0.0;
  last_ns_ = t_ns;
  have_time_ = true;

  blobs_.detect(background_.foreground(), background_.occupied(), background_.geometry(),
                odom_to_base.translation(), detections_);
  counters_.detections += detections_.size();

  for (auto& f : filters_)
    f.predict(dt_s);
  for (auto& t : tracks_)
    t.age_s += dt_s;
  associate();

  const TrackerParams& p = params_.tracks;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    Track& track = tracks_[t];
    if (assigned_[t] >= 0) {
      const Detection& d = detections_[static_cast<std::size_t>(assigned_[t])];
      const Eigen::Vector2d z = measurement(track, d);
      filters_[t].correct(z, viewpointStd(track, d, z));
      ++track.hits;
      track.misses = 0;
      track.radius_m += p.radius_smoothing * (d.radius_m - track.radius_m) *
                        (p.use_track_radius && d.radius_m < track.radius_m ? 0.2 : 1.0);
      track.last_detection_ns = t_ns;
      const bool was = track.confirmed;
      refresh(track, filters_[t]);
      if (!was && track.confirmed) ++counters_.tracks_confirmed;
    } else {
      ++track.misses;
      refresh(track, filters_[t]);
    }
  }
  // Drop: M misses in a row, or predicted out of the window.
  const auto& g = background_.geometry();
  const double x1 = g.origin_x_m + g.width * g.resolution_m;
  const double y1 = g.origin_y_m + g.height * g.resolution_m;
  std::size_t keep = 0;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const Eigen::Vector2d q = filters_[t].position();
    const bool out = !(q.x() >= g.origin_x_m && q.x() < x1 && q.y() >= g.origin_y_m && q.y() < y1);
    // A tentative track that misses is dropped at once: it was most likely noise.
    const int allowed = tracks_[t].confirmed ? p.max_misses : 1;
    if (tracks_[t].misses >= allowed || out) {
      ++counters_.tracks_dropped;
      continue;
    }
    if (keep != t) {
      tracks_[keep] = tracks_[t];
      filters_[keep] = filters_[t];
    }
    ++keep;
  }
  tracks_.resize(keep);
  filters_.resize(keep);
  // New tentative tracks from the detections no track took.
  for (std::size_t d = 0; d < detections_.size(); ++d) {
    if (used_[d]) continue;
    Track track;
    track.id = next_id_++;
    track.hits = 1;
    track.radius_m = detections_[d].radius_m;
    track.birth_position_m = detections_[d].position_m;
    track.last_detection_ns = t_ns;
    filters_.emplace_back(p.filter, detections_[d].position_m);
    refresh(track, filters_.back());
    tracks_.push_back(track);
    ++counters_.tracks_created;
  }
  std::vector<Track> out;
  for (const auto& t : tracks_)
    if (t.confirmed) out.push_back(t);
  return out;
}

}  // namespace amr::perception
