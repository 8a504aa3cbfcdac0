// Fills a TransformBuffer from /tf and /tf_static (like tf2_ros::TransformListener, but on the
// node's own executor: the buffer is updated on the thread that spins the node).
//
// When the node's clock jumps back (Node::onTimeJump: /clock restarted by a simulator or a
// looping bag), the buffer is cleared with a warning, as tf2_ros does: otherwise new data is
// refused as too old and lookups use stale samples. Unlike tf2_ros, the static transforms this
// listener received are put back at once: they hold at every time, and /tf_static being
// transient local does not help an existing reader (the latched sample is delivered only on
// matching), so after a clear tf2 loses them until their publisher restarts.
//
// Message filters (amr/tf_ros/message_filter.hpp) re-check what they hold when transforms
// arrive (onTransforms) and drop it when the buffer is cleared (onClear).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"

namespace amr::tf_ros {

struct ListenerCounters {
  std::uint64_t messages = 0;  // TFMessages received on both topics
  std::uint64_t accepted = 0;  // transforms the buffer stored
  std::uint64_t rejected = 0;  // transforms the buffer refused (see tf::SetStatus)
  std::uint64_t clears = 0;    // buffer clears after a jump back in time
};

struct ListenerParams {
  double warning_period_s = 5.0;  // at most one rejection warning per period
};

class TransformListener {
 public:
  // Subscribes to topics::kTf and topics::kTfStatic of `node` and registers for its time jumps.
  // The node and the buffer must outlive the listener. Destroying the listener while the node
  // spins on is safe: it removes its subscriptions and callbacks from the node.
  TransformListener(Node& node, tf::TransformBuffer& buffer, ListenerParams params = {});
  ~TransformListener();
  TransformListener(const TransformListener&) = delete;
  TransformListener& operator=(const TransformListener&) = delete;

  // Thread-safe snapshot.
  ListenerCounters counters() const;

  // The buffer this listener fills.
  tf::TransformBuffer& buffer() { return buffer_; }

  // Called on the executor thread after a TFMessage of which the buffer stored at least one
  // transform. Returns an id for removeCallback().
  uint64_t onTransforms(std::function<void()> callback);
  // Called on the executor thread after the buffer was cleared for a jump back in time (the
  // static transforms are back already). Returns an id for removeCallback().
  uint64_t onClear(std::function<void(const TimeJump&)> callback);
  // Not from inside one of these callbacks.
  void removeCallback(uint64_t id);

 private:
  void onMessage(const msg::TFMessage& message, bool is_static);
  void onTimeJump(const TimeJump& jump);

  Node& node_;
  tf::TransformBuffer& buffer_;
  std::chrono::steady_clock::duration warning_period_;
  std::chrono::steady_clock::time_point last_warning_{};
  bool warned_ = false;
  std::uint64_t rejected_since_warning_ = 0;
  std::atomic<std::uint64_t> messages_{0};
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> clears_{0};
  std::map<std::string, tf::StampedTransform, std::less<>> statics_;  // by child frame
  uint64_t time_jump_id_ = 0;
  uint64_t next_callback_id_ = 1;
  std::vector<std::pair<uint64_t, std::function<void()>>> on_transforms_;
  std::vector<std::pair<uint64_t, std::function<void(const TimeJump&)>>> on_clear_;
  std::shared_ptr<dds::Subscription<msg::TFMessage>> tf_sub_;
  std::shared_ptr<dds::Subscription<msg::TFMessage>> tf_static_sub_;
};

}  // namespace amr::tf_ros
