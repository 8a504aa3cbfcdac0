// The node side of tf::MessageFilter (amr/tf/message_filter.hpp): messages from a subscription
// (or added by the node) are held until the TransformListener's buffer can transform them, on
// the node's clock, and re-checked when /tf brings transforms and on a timer; a clear of the
// buffer after a jump back in time drops what is held (reason Cleared).
//
//   // A scan, converted once into the node's own type (the DDS sample is only a loan):
//   tf_ros::MessageFilter<geometry::LaserScanData> scans(node, listener,
//       {.target_frames = {"base_footprint"}, .queue_size = 5, .timeout_s = 0.5},
//       [this](geometry::LaserScanData& scan) { merge(scan); });
//   scans.subscribe(topics::kScanFront, [](const msg::LaserScan& m) { return toScanData(m); });
//
//   // A depth image with the latest CameraInfo: subscribe to the info yourself and let the
//   // conversion pair them (frame and stamp come from the image's header).
//   depth.subscribe(topics::kDepthFront, [this](const msg::Image& m)
//       -> std::optional<DepthFrame> { if (!info_) return std::nullopt; return toFrame(m, *info_);
//       });
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "amr/dds/sequence.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf/message_filter.hpp"
#include "amr/tf_ros/transform_listener.hpp"

namespace amr::tf_ros {

struct FrameAndTimes {
  std::string frame;
  tf::MessageTimes times;
};

// A message with a header: its frame, taken at its stamp.
template <class M>
requires requires(const M& m) {
  m.header.stamp;
  m.header.frame_id;
}
FrameAndTimes frameAndTimes(const M& message) {
  return {std::string(dds::view(message.header.frame_id)),
          tf::pointTimes(tf::TimePoint{toNanoseconds(message.header.stamp)})};
}
// A scan covers its rays: stamp + i * time_increment, either sign (tf::scanTimes).
FrameAndTimes frameAndTimes(const msg::LaserScan& scan);

// The times a filter checks when its receiver extrapolates odometry up to
// `max_extrapolation_s` past the newest transform (ScanMergerParams::max_extrapolation_s): the
// check at `latest` moves back by it, `earliest` and `stamp` no later than that (an image, one
// instant, is checked max_extrapolation_s before its stamp). The stamp keeps its place in the
// span, so the delivery order of one topic's messages stays theirs. 0 returns `times`.
tf::MessageTimes extrapolationTimes(const tf::MessageTimes& times, double max_extrapolation_s);

// The counters as key-values of a /diagnostics status: `<prefix>received`, `delivered`,
// `dropped` (the sum), `dropped_queue_full`, `dropped_timeout`, ... one per tf::DropReason.
// The prefix tells two filters in one status apart ("front_"). The level is the node's call.
void addDiagnostics(DiagnosticStatusBuilder& status, const tf::MessageFilterCounters& counters,
                    std::string_view prefix = {});

// Runs on the node's executor thread, like every callback of the node. The node and the listener
// must outlive the filter.
template <class T>
class MessageFilter {
 public:
  using Callback = typename tf::MessageFilter<T>::Callback;
  using DropCallback = typename tf::MessageFilter<T>::DropCallback;
  template <class M>
  using Convert = std::function<std::optional<T>(const M&)>;

  // Throws std::invalid_argument if params.validate() reports errors.
  MessageFilter(Node& node, TransformListener& listener, tf::MessageFilterParams params,
                Callback callback)
      : node_(node),
        listener_(listener),
        core_(listener.buffer(), std::move(params)),
        callback_(std::move(callback)) {
    transforms_id_ = listener_.onTransforms([this] { poll(); });
    clear_id_ = listener_.onClear([this](const TimeJump&) { core_.clear(); });
    // Only timeouts need the timer: arrivals are seen through /tf and add().
    const auto period =
        std::clamp<Duration>(tf::durationFromSeconds(core_.params().timeout_s / 4.0),
                             std::chrono::milliseconds(10), std::chrono::milliseconds(250));
    timer_id_ = node_.createTimer(period, [this] { poll(); });
  }
  ~MessageFilter() {
    listener_.removeCallback(transforms_id_);
    listener_.removeCallback(clear_id_);
    node_.cancelTimer(timer_id_);
  }
  MessageFilter(const MessageFilter&) = delete;
  MessageFilter& operator=(const MessageFilter&) = delete;

  // A message is ready when the transforms reach `max_extrapolation_s` before its latest time
  // (extrapolationTimes): for a receiver that extrapolates the rest. 0 (the default): all of it.
  void setMaxExtrapolation(double max_extrapolation_s) {
    max_extrapolation_s_ = max_extrapolation_s;
  }

  // Holds `message` as received now (node clock) and delivers whatever is ready.
  tf::AddStatus add(T message, std::string frame, const tf::MessageTimes& times) {
    const tf::AddStatus status =
        core_.add(std::move(message), std::move(frame),
                  extrapolationTimes(times, max_extrapolation_s_), tf::TimePoint{node_.nowNs()});
    poll();
    return status;
  }

  // Subscribes to `topic`; each sample is converted into the node's own T by `convert` (an
  // owned copy: the sample is a loan; std::nullopt skips it, the node counts its own
  // rejections) and added with frameAndTimes(sample). Samples that arrive after the filter was
  // destroyed are ignored.
  template <dds::DdsMessage M>
  std::shared_ptr<dds::Subscription<M>> subscribe(std::string_view topic, const dds::Qos& qos,
                                                  std::type_identity_t<Convert<M>> convert) {
    std::weak_ptr<int> alive = alive_;
    return node_.createSubscription<M>(
        topic, qos,
        [this, alive = std::move(alive), convert = std::move(convert)](const M& sample,
                                                                       const dds::SampleInfo&) {
          if (alive.expired()) return;
          std::optional<T> owned = convert(sample);
          if (!owned) return;
          FrameAndTimes where = frameAndTimes(sample);
          add(std::move(*owned), std::move(where.frame), where.times);
        });
  }
  template <dds::DdsMessage M>
  std::shared_ptr<dds::Subscription<M>> subscribe(const topics::Topic<M>& topic,
                                                  std::type_identity_t<Convert<M>> convert) {
    return subscribe<M>(topic.name, topic.qos.reader, std::move(convert));
  }

  // Delivers what is ready and drops what timed out (/tf arrivals and the timer call it too).
  std::size_t poll() { return core_.poll(tf::TimePoint{node_.nowNs()}, callback_); }

  void setDropCallback(DropCallback callback) { core_.setDropCallback(std::move(callback)); }
  const tf::MessageFilterCounters& counters() const { return core_.counters(); }
  std::size_t size() const { return core_.size(); }

 private:
  Node& node_;
  TransformListener& listener_;
  tf::MessageFilter<T> core_;
  Callback callback_;
  std::uint64_t transforms_id_ = 0;
  std::uint64_t clear_id_ = 0;
  std::uint64_t timer_id_ = 0;
  double max_extrapolation_s_ = 0.0;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);  // subscriptions outlive the filter
};

}  // namespace amr::tf_ros
