#include "amr/tf/transform_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "amr/geometry/se3.hpp"

namespace amr::tf {
namespace {

// Quaternions further than this from unit norm are garbage rather than rounding drift.
constexpr double kMaxQuaternionNormError = 1e-3;

// Seconds with nine decimals, floored so that -1 ns reads "-1.999999999 s" as a stamp would.
std::string formatTime(TimePoint time) {
  constexpr std::int64_t kNsPerS = 1'000'000'000;
  std::int64_t sec = time.count() / kNsPerS;
  std::int64_t ns = time.count() % kNsPerS;
  if (ns < 0) {
    ns += kNsPerS;
    --sec;
  }
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%lld.%09lld s", static_cast<long long>(sec),
                static_cast<long long>(ns));
  return buffer;
}

std::string quoted(std::string_view name) {
  // Built with append: GCC 12 raises a false -Wrestrict on "'" + std::string at -O3.
  std::string text;
  text.reserve(name.size() + 2);
  text.push_back('\'');
  text.append(name);
  text.push_back('\'');
  return text;
}

}  // namespace

std::string_view toString(LookupError error) {
  switch (error) {
    case LookupError::UnknownFrame:
      return "UnknownFrame";
    case LookupError::Disconnected:
      return "Disconnected";
    case LookupError::ExtrapolationPast:
      return "ExtrapolationPast";
    case LookupError::ExtrapolationFuture:
      return "ExtrapolationFuture";
  }
  return "Unknown";
}

std::string_view toString(SetStatus status) {
  switch (status) {
    case SetStatus::Ok:
      return "Ok";
    case SetStatus::Reparented:
      return "Reparented";
    case SetStatus::EmptyFrameName:
      return "EmptyFrameName";
    case SetStatus::SelfParent:
      return "SelfParent";
    case SetStatus::NonFinite:
      return "NonFinite";
    case SetStatus::InvalidRotation:
      return "InvalidRotation";
    case SetStatus::ConflictingParent:
      return "ConflictingParent";
    case SetStatus::StaticDynamicConflict:
      return "StaticDynamicConflict";
    case SetStatus::WouldCreateCycle:
      return "WouldCreateCycle";
    case SetStatus::TooOld:
      return "TooOld";
  }
  return "Unknown";
}

std::vector<std::string> BufferParams::validate() const {
  std::vector<std::string> errors;
  if (!std::isfinite(cache_time_s) || cache_time_s < 0.0) {
    errors.push_back("cache_time_s must be finite and >= 0 (got " + std::to_string(cache_time_s) +
                     ")");
  }
  if (!std::isfinite(extrapolation_tolerance_s) || extrapolation_tolerance_s < 0.0) {
    errors.push_back("extrapolation_tolerance_s must be finite and >= 0 (got " +
                     std::to_string(extrapolation_tolerance_s) + ")");
  }
  return errors;
}

TransformBuffer::TransformBuffer(BufferParams params) : params_(params) {
  const std::vector<std::string> errors = params_.validate();
  if (!errors.empty()) {
    std::string joined = "invalid tf BufferParams:";
    for (const std::string& error : errors)
      joined += " " + error + ";";
    throw std::invalid_argument(joined);
  }
  cache_time_ = durationFromSeconds(params_.cache_time_s);
  tolerance_ = durationFromSeconds(params_.extrapolation_tolerance_s);
}

SetStatus TransformBuffer::setTransform(const StampedTransform& transform, bool is_static) {
  const std::lock_guard lock(mutex_);
  const SetStatus status = insert(transform, is_static);
  if (isAccepted(status)) {
    ++counters_.accepted;
    if (status == SetStatus::Reparented) ++counters_.reparented;
  } else {
    ++counters_.rejected;
  }
  return status;
}

SetStatus TransformBuffer::insert(const StampedTransform& transform, bool is_static) {
  const std::string& parent = transform.parent_frame;
  const std::string& child = transform.child_frame;
  if (parent.empty() || child.empty()) return SetStatus::EmptyFrameName;
  if (parent == child) return SetStatus::SelfParent;
  if (!transform.transform.isFinite()) return SetStatus::NonFinite;
  const double norm = transform.transform.rotation.norm();
  if (std::abs(norm - 1.0) > kMaxQuaternionNormError) return SetStatus::InvalidRotation;

  const Sample sample{transform.stamp, transform.transform.normalized()};
  auto found = edges_.find(child);
  bool reparent = false;
  if (found != edges_.end()) {
    Edge& edge = found->second;
    if (edge.is_static != is_static) return SetStatus::StaticDynamicConflict;
    if (edge.parent != parent) {
      if (is_static || sample.stamp <= edge.samples.back().stamp) {
        return SetStatus::ConflictingParent;
      }
      reparent = true;
    } else if (is_static) {
      edge.samples.front() = sample;
      return SetStatus::Ok;
    }
  }
  // Only a new edge or a re-parent changes the tree shape; both must keep it acyclic.
  if ((found == edges_.end() || reparent) && isAncestorOf(child, parent)) {
    return SetStatus::WouldCreateCycle;
  }

  if (found == edges_.end()) {
    found = edges_.emplace(child, Edge{parent, is_static, {}}).first;
    frames_.insert(parent);
    frames_.insert(child);
    found->second.samples.push_back(sample);
    return SetStatus::Ok;
  }

  Edge& edge = found->second;
  if (reparent) {
    edge.parent = parent;
    edge.samples.clear();
    edge.samples.push_back(sample);
    frames_.insert(parent);
    return SetStatus::Reparented;
  }

  const TimePoint newest = edge.samples.back().stamp;
  if (sample.stamp < newest - cache_time_) return SetStatus::TooOld;

  // Out-of-order arrivals are common over DDS; keep the deque sorted, replace equal stamps.
  auto position =
      std::lower_bound(edge.samples.begin(), edge.samples.end(), sample.stamp,
                       [](const Sample& held, TimePoint stamp) { return held.stamp < stamp; });
  if (position != edge.samples.end() && position->stamp == sample.stamp) {
    *position = sample;
  } else {
    edge.samples.insert(position, sample);
  }

  const TimePoint horizon = edge.samples.back().stamp - cache_time_;
  while (edge.samples.size() > 1 && edge.samples.front().stamp < horizon) {
    edge.samples.pop_front();
    ++counters_.samples_expired;
  }
  return SetStatus::Ok;
}

bool TransformBuffer::isAncestorOf(const std::string& maybe_ancestor,
                                   const std::string& frame) const {
  const std::string* current = &frame;
  // The tree is acyclic by construction; the bound only guards against a broken invariant.
  for (std::size_t depth = 0; depth <= edges_.size(); ++depth) {
    if (*current == maybe_ancestor) return true;
    const auto edge = edges_.find(*current);
    if (edge == edges_.end()) return false;
    current = &edge->second.parent;
  }
  return false;
}

Result<TransformBuffer::Path> TransformBuffer::findPath(std::string_view target_frame,
                                                        std::string_view source_frame) const {
  for (const std::string_view frame : {target_frame, source_frame}) {
    if (frames_.find(frame) == frames_.end()) {
      return Result<Path>::failure(LookupError::UnknownFrame,
                                   "frame " + quoted(frame) + " does not exist (looking up " +
                                       quoted(target_frame) + " <- " + quoted(source_frame) + ")");
    }
  }

  // Chains of edges from a frame to its root, nearest first.
  const auto chainToRoot = [this](std::string_view frame, std::string& root) {
    std::vector<const EdgeMap::value_type*> chain;
    std::string_view current = frame;
    for (auto edge = edges_.find(current); edge != edges_.end() && chain.size() <= edges_.size();
         edge = edges_.find(current)) {
      chain.push_back(&*edge);
      current = edge->second.parent;
    }
    root = std::string(current);
    return chain;
  };

  std::string source_root;
  std::string target_root;
  Path path;
  path.source_edges = chainToRoot(source_frame, source_root);
  path.target_edges = chainToRoot(target_frame, target_root);
  if (source_root != target_root) {
    return Result<Path>::failure(LookupError::Disconnected,
                                 "frames " + quoted(target_frame) + " and " + quoted(source_frame) +
                                     " are not connected: " + quoted(target_frame) + " has root " +
                                     quoted(target_root) + ", " + quoted(source_frame) +
                                     " has root " + quoted(source_root));
  }

  // Drop the shared part above the common ancestor: both chains end in the same edges.
  while (!path.source_edges.empty() && !path.target_edges.empty() &&
         path.source_edges.back() == path.target_edges.back()) {
    path.source_edges.pop_back();
    path.target_edges.pop_back();
  }
  return path;
}

Result<TimePoint> TransformBuffer::commonTime(const Path& path) const {
  std::optional<TimePoint> latest;
  for (const auto* edges : {&path.source_edges, &path.target_edges}) {
    for (const auto* entry : *edges) {
      const Edge& edge = entry->second;
      if (edge.is_static) continue;
      const TimePoint newest = edge.samples.back().stamp;
      latest = latest ? std::min(*latest, newest) : newest;
    }
  }
  return latest.value_or(kLatestTime);
}

Result<geometry::Transform3> TransformBuffer::edgeAt(const std::string& child, const Edge& edge,
                                                     TimePoint time, std::string_view target_frame,
                                                     std::string_view source_frame) const {
  if (edge.is_static) return edge.samples.front().transform;

  const Sample& oldest = edge.samples.front();
  const Sample& newest = edge.samples.back();
  const auto refuse = [&](LookupError code, std::string_view direction) {
    return Result<geometry::Transform3>::failure(
        code, "lookup " + quoted(target_frame) + " <- " + quoted(source_frame) + " at " +
                  formatTime(time) + " requires extrapolation into the " + std::string(direction) +
                  ": edge " + quoted(edge.parent) + " -> " + quoted(child) + " has data from " +
                  formatTime(oldest.stamp) + " to " + formatTime(newest.stamp) + " (tolerance " +
                  std::to_string(params_.extrapolation_tolerance_s) + " s)");
  };
  if (time > newest.stamp) {
    if (time - newest.stamp > tolerance_) return refuse(LookupError::ExtrapolationFuture, "future");
    return newest.transform;
  }
  if (time < oldest.stamp) {
    if (oldest.stamp - time > tolerance_) return refuse(LookupError::ExtrapolationPast, "past");
    return oldest.transform;
  }

  const auto after =
      std::lower_bound(edge.samples.begin(), edge.samples.end(), time,
                       [](const Sample& held, TimePoint stamp) { return held.stamp < stamp; });
  if (after->stamp == time) return after->transform;
  const auto before = std::prev(after);
  const double ratio = static_cast<double>((time - before->stamp).count()) /
                       static_cast<double>((after->stamp - before->stamp).count());
  return geometry::interpolate(before->transform, after->transform, ratio);
}

Result<StampedTransform> TransformBuffer::lookupLocked(std::string_view target_frame,
                                                       std::string_view source_frame,
                                                       TimePoint time) const {
  Result<Path> path = findPath(target_frame, source_frame);
  if (!path) return path.error();

  TimePoint resolved = time;
  if (time == kLatestTime) resolved = *commonTime(*path);

  // Compose each chain into T_ancestor_frame; the nearest edge is applied first (rightmost).
  const auto compose =
      [&](const std::vector<const EdgeMap::value_type*>& chain) -> Result<geometry::Transform3> {
    geometry::Transform3 ancestor_from_frame;
    for (const auto* entry : chain) {
      Result<geometry::Transform3> step =
          edgeAt(entry->first, entry->second, resolved, target_frame, source_frame);
      if (!step) return step;
      ancestor_from_frame = *step * ancestor_from_frame;
    }
    return ancestor_from_frame;
  };
  const Result<geometry::Transform3> ancestor_from_source = compose(path->source_edges);
  if (!ancestor_from_source) return ancestor_from_source.error();
  const Result<geometry::Transform3> ancestor_from_target = compose(path->target_edges);
  if (!ancestor_from_target) return ancestor_from_target.error();

  return StampedTransform{std::string(target_frame), std::string(source_frame), resolved,
                          ancestor_from_target->inverse() * *ancestor_from_source};
}

Result<StampedTransform> TransformBuffer::lookup(std::string_view target_frame,
                                                 std::string_view source_frame,
                                                 TimePoint time) const {
  const std::lock_guard lock(mutex_);
  return lookupLocked(target_frame, source_frame, time);
}

bool TransformBuffer::canTransform(std::string_view target_frame, std::string_view source_frame,
                                   TimePoint time, std::string* error_message) const {
  const std::lock_guard lock(mutex_);
  const Result<StampedTransform> result = lookupLocked(target_frame, source_frame, time);
  if (!result && error_message != nullptr) *error_message = result.error().message;
  return result.ok();
}

Result<TimePoint> TransformBuffer::latestCommonTime(std::string_view target_frame,
                                                    std::string_view source_frame) const {
  const std::lock_guard lock(mutex_);
  const Result<Path> path = findPath(target_frame, source_frame);
  if (!path) return path.error();
  return commonTime(*path);
}

std::vector<std::string> TransformBuffer::allFrames() const {
  const std::lock_guard lock(mutex_);
  return {frames_.begin(), frames_.end()};
}

bool TransformBuffer::hasFrame(std::string_view frame) const {
  const std::lock_guard lock(mutex_);
  return frames_.find(frame) != frames_.end();
}

std::optional<std::string> TransformBuffer::parentOf(std::string_view frame) const {
  const std::lock_guard lock(mutex_);
  const auto edge = edges_.find(frame);
  if (edge == edges_.end()) return std::nullopt;
  return edge->second.parent;
}

std::optional<TimeRange> TransformBuffer::timeRange(std::string_view child_frame) const {
  const std::lock_guard lock(mutex_);
  const auto edge = edges_.find(child_frame);
  if (edge == edges_.end() || edge->second.is_static) return std::nullopt;
  return TimeRange{edge->second.samples.front().stamp, edge->second.samples.back().stamp};
}

std::size_t TransformBuffer::sampleCount(std::string_view child_frame) const {
  const std::lock_guard lock(mutex_);
  const auto edge = edges_.find(child_frame);
  return edge == edges_.end() ? 0 : edge->second.samples.size();
}

BufferCounters TransformBuffer::counters() const {
  const std::lock_guard lock(mutex_);
  return counters_;
}

void TransformBuffer::clear() {
  const std::lock_guard lock(mutex_);
  edges_.clear();
  frames_.clear();
  counters_ = {};
}

}  // namespace amr::tf
