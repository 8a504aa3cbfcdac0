#include "amr/tf/message_filter.hpp"

#include <cmath>

namespace amr::tf {

MessageTimes scanTimes(TimePoint stamp, double time_increment_s, std::size_t ray_count) {
  if (!std::isfinite(time_increment_s)) return {TimePoint{0}, TimePoint{0}, TimePoint{0}};
  const double spread_s =
      ray_count > 1 ? static_cast<double>(ray_count - 1) * time_increment_s : 0.0;
  const Duration spread = durationFromSeconds(spread_s);
  if (spread < Duration{0}) return {stamp, stamp + spread, stamp};
  return {stamp, stamp, stamp + spread};
}

std::string_view toString(DropReason reason) {
  switch (reason) {
    case DropReason::QueueFull:
      return "QueueFull";
    case DropReason::Timeout:
      return "Timeout";
    case DropReason::Unreachable:
      return "Unreachable";
    case DropReason::TooOld:
      return "TooOld";
    case DropReason::InvalidStamp:
      return "InvalidStamp";
    case DropReason::InvalidFrame:
      return "InvalidFrame";
    case DropReason::OutOfOrder:
      return "OutOfOrder";
    case DropReason::Cleared:
      return "Cleared";
  }
  return "Unknown";
}

void MessageFilterCounters::count(DropReason reason) {
  switch (reason) {
    case DropReason::QueueFull:
      ++dropped_queue_full;
      return;
    case DropReason::Timeout:
      ++dropped_timeout;
      return;
    case DropReason::Unreachable:
      ++dropped_unreachable;
      return;
    case DropReason::TooOld:
      ++dropped_too_old;
      return;
    case DropReason::InvalidStamp:
      ++dropped_invalid_stamp;
      return;
    case DropReason::InvalidFrame:
      ++dropped_invalid_frame;
      return;
    case DropReason::OutOfOrder:
      ++dropped_out_of_order;
      return;
    case DropReason::Cleared:
      ++dropped_cleared;
      return;
  }
}

std::vector<std::string> MessageFilterParams::validate() const {
  std::vector<std::string> errors;
  if (target_frames.empty()) errors.emplace_back("target_frames must name at least one frame");
  for (const std::string& frame : target_frames) {
    if (frame.empty()) errors.emplace_back("target_frames must not contain an empty name");
  }
  if (queue_size == 0) errors.emplace_back("queue_size must be >= 1");
  if (!std::isfinite(timeout_s) || timeout_s < 0.0) {
    errors.push_back("timeout_s must be finite and >= 0 (got " + std::to_string(timeout_s) + ")");
  }
  return errors;
}

TransformCheck checkTransforms(const TransformBuffer& buffer,
                               const std::vector<std::string>& target_frames,
                               std::string_view frame, const MessageTimes& times) {
  const Duration cache_time = durationFromSeconds(buffer.params().cache_time_s);
  for (const std::string& target : target_frames) {
    const TimePoint span[] = {times.earliest, times.latest};
    const std::size_t count = times.earliest == times.latest ? 1 : 2;
    for (std::size_t i = 0; i < count; ++i) {
      const TimePoint time = span[i];
      const Result<StampedTransform> found = buffer.lookup(target, frame, time);
      if (found.ok()) continue;
      TransformCheck check;
      check.detail = found.error().message;
      switch (found.code()) {
        case LookupError::UnknownFrame:
        case LookupError::Disconnected:
          check.reason = DropReason::Unreachable;
          break;
        case LookupError::ExtrapolationFuture:
          check.reason = DropReason::Timeout;
          break;
        case LookupError::ExtrapolationPast: {
          // Behind the cache window of the newest data the buffer refuses samples (TooOld), so
          // the gap can never be filled; inside it a late sample still may.
          check.reason = DropReason::TooOld;
          const Result<TimePoint> newest = buffer.latestCommonTime(target, frame);
          check.never = newest.ok() && time < *newest - cache_time;
          break;
        }
      }
      return check;
    }
  }
  TransformCheck ready;
  ready.ready = true;
  return ready;
}

}  // namespace amr::tf
