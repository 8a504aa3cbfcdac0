// Holds messages until the transforms they need are in a TransformBuffer (what
// tf2_ros::MessageFilter does), without DDS or a clock: the caller passes every time in.
// The node-side wrapper (subscription, /tf notifications, node clock) is
// amr/tf_ros/message_filter.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "amr/tf/time.hpp"
#include "amr/tf/transform_buffer.hpp"

namespace amr::tf {

/// When a message was taken and which span of time its data covers. `stamp` orders delivery;
/// the transforms must be available at `earliest` and at `latest` (and so, interpolated, at
/// every time between them).
struct MessageTimes {
  TimePoint stamp{0};
  TimePoint earliest{0};
  TimePoint latest{0};
};

/// A message taken at one instant (an image, a point cloud).
inline MessageTimes pointTimes(TimePoint stamp) {
  return {stamp, stamp, stamp};
}

/// A scan: ray i is taken at stamp + i * time_increment_s. A negative increment (the RPLIDAR A1
/// driver) makes the first ray the latest one. A non-finite increment gives stamp 0, which
/// add() drops as InvalidStamp: such a scan cannot be de-skewed.
MessageTimes scanTimes(TimePoint stamp, double time_increment_s, std::size_t ray_count);

enum class DropReason {
  QueueFull,     // the queue was full: the oldest message made room
  Timeout,       // the transform was still in the future when the timeout passed
  Unreachable,   // a frame was unknown or not connected to the target for the whole timeout
  TooOld,        // older than the buffer holds (cache_time), or than its oldest sample at timeout
  InvalidStamp,  // stamp 0 (tf's "latest"), negative, or not within [earliest, latest]
  InvalidFrame,  // empty frame id
  OutOfOrder,    // older than a message already delivered (delivery is in stamp order)
  Cleared,       // clear(): the clock jumped back and the buffer was cleared
};

std::string_view toString(DropReason reason);

/// For /diagnostics. received == delivered + dropped() + held.
struct MessageFilterCounters {
  std::uint64_t received = 0;
  std::uint64_t delivered = 0;
  std::uint64_t dropped_queue_full = 0;
  std::uint64_t dropped_timeout = 0;
  std::uint64_t dropped_unreachable = 0;
  std::uint64_t dropped_too_old = 0;
  std::uint64_t dropped_invalid_stamp = 0;
  std::uint64_t dropped_invalid_frame = 0;
  std::uint64_t dropped_out_of_order = 0;
  std::uint64_t dropped_cleared = 0;

  std::uint64_t dropped() const {
    return dropped_queue_full + dropped_timeout + dropped_unreachable + dropped_too_old +
           dropped_invalid_stamp + dropped_invalid_frame + dropped_out_of_order + dropped_cleared;
  }
  void count(DropReason reason);
};

struct MessageFilterParams {
  std::vector<std::string> target_frames;  // every one must be reachable; at least one
  std::size_t queue_size = 10;             // messages held at most (>= 1)
  double timeout_s = 1.0;                  // how long a message may wait, on the caller's clock
  /// Readable errors; empty when valid.
  std::vector<std::string> validate() const;
};

/// Whether the transforms for one message are there (non-template part of MessageFilter).
struct TransformCheck {
  bool ready = false;
  bool never = false;   // cannot arrive any more: drop at once
  DropReason reason{};  // why, if it is dropped now (not ready)
  std::string detail;   // the lookup failure, for logs
};
TransformCheck checkTransforms(const TransformBuffer& buffer,
                               const std::vector<std::string>& target_frames,
                               std::string_view frame, const MessageTimes& times);

enum class AddStatus {
  Held,     // queued (poll() delivers it when ready)
  Dropped,  // invalid or can never be transformed: counted, the drop callback ran
};

/// Not thread-safe: one thread adds and polls (a node's executor). The buffer is thread-safe and
/// must outlive the filter.
template <class T>
class MessageFilter {
 public:
  /// The message may be moved from.
  using Callback = std::function<void(T& message)>;
  /// Every drop, with the reason and, when a lookup failed, its message.
  using DropCallback =
      std::function<void(const T& message, DropReason reason, std::string_view detail)>;

  /// Throws std::invalid_argument if params.validate() reports errors (a configuration error).
  MessageFilter(const TransformBuffer& buffer, MessageFilterParams params)
      : buffer_(buffer),
        params_(validated(std::move(params))),
        timeout_(durationFromSeconds(params_.timeout_s)) {}

  void setDropCallback(DropCallback callback) { on_drop_ = std::move(callback); }

  /// Queues `message` (in `frame`, covering `times`) as received at `now`. Nothing is delivered
  /// here: call poll(). When the queue is full the message with the oldest stamp is dropped.
  AddStatus add(T message, std::string frame, const MessageTimes& times, TimePoint now) {
    ++counters_.received;
    if (frame.empty()) return drop(message, DropReason::InvalidFrame, {});
    if (times.stamp <= TimePoint{0} || times.earliest > times.stamp || times.latest < times.stamp) {
      return drop(message, DropReason::InvalidStamp, {});
    }
    if (delivered_any_ && times.stamp < last_delivered_stamp_) {
      return drop(message, DropReason::OutOfOrder, {});
    }
    TransformCheck check = checkTransforms(buffer_, params_.target_frames, frame, times);
    if (check.never) return drop(message, check.reason, check.detail);
    // Sorted by stamp; equal stamps keep their arrival order.
    auto position = queue_.end();
    while (position != queue_.begin() && std::prev(position)->times.stamp > times.stamp)
      --position;
    queue_.insert(position, Entry{std::move(message), std::move(frame), times, now});
    if (queue_.size() > params_.queue_size) {
      Entry oldest = std::move(queue_.front());
      queue_.pop_front();
      drop(oldest.message, DropReason::QueueFull, {});
    }
    return AddStatus::Held;
  }

  /// A span (earliest, latest) ordered by its earliest time.
  AddStatus add(T message, std::string frame, TimePoint earliest, TimePoint latest, TimePoint now) {
    return add(std::move(message), std::move(frame), MessageTimes{earliest, earliest, latest}, now);
  }

  /// Delivers, in stamp order, every message whose transforms are available, and drops those
  /// that waited longer than the timeout. A message that is not ready holds back the newer ones
  /// (until it is ready or dropped), so the order holds. Returns the number delivered. The
  /// callback may call add().
  std::size_t poll(TimePoint now, const Callback& deliver) {
    std::size_t delivered = 0;
    while (true) {
      bool blocked = false;
      bool found = false;
      auto next = queue_.begin();
      for (auto it = queue_.begin(); it != queue_.end();) {
        const bool timed_out = now - it->received > timeout_;
        if (blocked && !timed_out) {
          ++it;
          continue;
        }
        TransformCheck check =
            checkTransforms(buffer_, params_.target_frames, it->frame, it->times);
        if (check.ready) {
          if (!blocked) {
            found = true;
            next = it;
            break;
          }
          ++it;  // ready, waits for the older one in front
          continue;
        }
        if (timed_out || check.never) {
          Entry entry = std::move(*it);
          it = queue_.erase(it);
          drop(entry.message, check.reason, check.detail);
          continue;
        }
        blocked = true;
        ++it;
      }
      if (!found) return delivered;  // (an erase invalidates end(): no iterator compare)
      Entry entry = std::move(*next);
      queue_.erase(next);
      ++counters_.delivered;
      ++delivered;
      delivered_any_ = true;
      last_delivered_stamp_ = entry.times.stamp;
      deliver(entry.message);
    }
  }

  /// Drops every held message with `reason` (Cleared after a jump back in time) and forgets the
  /// last delivered stamp, so older stamps are accepted again.
  void clear(DropReason reason = DropReason::Cleared) {
    std::deque<Entry> held;
    held.swap(queue_);
    delivered_any_ = false;
    for (Entry& entry : held)
      drop(entry.message, reason, {});
  }

  std::size_t size() const { return queue_.size(); }
  const MessageFilterCounters& counters() const { return counters_; }
  const MessageFilterParams& params() const { return params_; }

 private:
  struct Entry {
    T message;
    std::string frame;
    MessageTimes times;
    TimePoint received{0};
  };

  static MessageFilterParams validated(MessageFilterParams params) {
    const std::vector<std::string> errors = params.validate();
    if (errors.empty()) return params;
    std::string joined = "invalid tf MessageFilterParams:";
    for (const std::string& error : errors)
      joined += " " + error + ";";
    throw std::invalid_argument(joined);
  }

  AddStatus drop(const T& message, DropReason reason, std::string_view detail) {
    counters_.count(reason);
    if (on_drop_) on_drop_(message, reason, detail);
    return AddStatus::Dropped;
  }

  const TransformBuffer& buffer_;
  MessageFilterParams params_;
  Duration timeout_;
  DropCallback on_drop_;
  std::deque<Entry> queue_;  // sorted by stamp
  bool delivered_any_ = false;
  TimePoint last_delivered_stamp_{0};
  MessageFilterCounters counters_;
};

}  // namespace amr::tf
