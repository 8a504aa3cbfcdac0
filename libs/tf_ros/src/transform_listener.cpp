#include "amr/tf_ros/transform_listener.hpp"

#include <cmath>
#include <utility>

#include "amr/dds/sequence.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::tf_ros {

TransformListener::TransformListener(Node& node, tf::TransformBuffer& buffer, ListenerParams params)
    : node_(node), buffer_(buffer) {
  const double period_s = std::isfinite(params.warning_period_s) && params.warning_period_s > 0.0
                              ? params.warning_period_s
                              : 5.0;
  warning_period_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(period_s));
  tf_sub_ = node.createSubscription(
      topics::kTf,
      [this](const msg::TFMessage& m, const dds::SampleInfo&) { onMessage(m, false); });
  tf_static_sub_ = node.createSubscription(
      topics::kTfStatic,
      [this](const msg::TFMessage& m, const dds::SampleInfo&) { onMessage(m, true); });
  time_jump_id_ = node.onTimeJump([this](const TimeJump& jump) { onTimeJump(jump); });
}

TransformListener::~TransformListener() {
  node_.removeTimeJumpCallback(time_jump_id_);
  // The subscriptions' callbacks hold `this`: the node must never run them again.
  node_.removeSubscription(tf_sub_);
  node_.removeSubscription(tf_static_sub_);
}

ListenerCounters TransformListener::counters() const {
  return {messages_.load(), accepted_.load(), rejected_.load(), clears_.load()};
}

uint64_t TransformListener::onTransforms(std::function<void()> callback) {
  on_transforms_.emplace_back(next_callback_id_, std::move(callback));
  return next_callback_id_++;
}

uint64_t TransformListener::onClear(std::function<void(const TimeJump&)> callback) {
  on_clear_.emplace_back(next_callback_id_, std::move(callback));
  return next_callback_id_++;
}

void TransformListener::removeCallback(uint64_t id) {
  std::erase_if(on_transforms_, [id](const auto& entry) { return entry.first == id; });
  std::erase_if(on_clear_, [id](const auto& entry) { return entry.first == id; });
}

void TransformListener::onTimeJump(const TimeJump& jump) {
  node_.log().warn(
      "detected jump back in time of {:.3f} s ({:.3f} s -> {:.3f} s): clearing the transform "
      "buffer ({} static transforms kept)",
      static_cast<double>(jump.previous_ns - jump.current_ns) * 1e-9,
      static_cast<double>(jump.previous_ns) * 1e-9, static_cast<double>(jump.current_ns) * 1e-9,
      statics_.size());
  buffer_.clear();
  clears_.fetch_add(1);
  for (const auto& [child, transform] : statics_)
    (void)buffer_.setTransform(transform, true);  // accepted before, into an empty buffer
  for (const auto& [id, callback] : on_clear_)
    callback(jump);
}

void TransformListener::onMessage(const msg::TFMessage& message, bool is_static) {
  messages_.fetch_add(1);
  bool stored = false;
  for (const msg::TransformStamped& item : dds::view(message.transforms)) {
    const tf::StampedTransform t = fromMsg(item);
    const tf::SetStatus status = buffer_.setTransform(t, is_static);
    if (tf::isAccepted(status)) {
      accepted_.fetch_add(1);
      stored = true;
      if (is_static) statics_.insert_or_assign(t.child_frame, t);
      continue;
    }
    rejected_.fetch_add(1);
    ++rejected_since_warning_;
    const auto now = std::chrono::steady_clock::now();
    if (!warned_ || now - last_warning_ >= warning_period_) {
      node_.log().warn("rejected {} transform '{}' -> '{}': {} ({} rejected since last warning)",
                       is_static ? "static" : "dynamic", t.parent_frame, t.child_frame,
                       tf::toString(status), rejected_since_warning_);
      warned_ = true;
      last_warning_ = now;
      rejected_since_warning_ = 0;
    }
  }
  if (!stored) return;
  for (const auto& [id, callback] : on_transforms_)
    callback();
}

}  // namespace amr::tf_ros
