// /scan_points into a node's frame, for every node that reads the fused returns (costmaps,
// obstacle tracker, controller): the tf MessageFilter, the parse (point_cloud.hpp), the lookups
// of the cloud's frame and of the robot at the cloud's stamp, and the counters of what was
// refused on the way, written once so every reader refuses and reports bad input the same way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "amr/geometry/se3.hpp"
#include "amr/msg/types.hpp"
#include "amr/params/registry.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/message_filter.hpp"
#include "amr/tf_ros/point_cloud.hpp"
#include "amr/tf_ros/transform_listener.hpp"

namespace amr::tf_ros {

struct CloudIntakeParams {
  std::string topic = "scan_points";  // relative: the node's namespace applies
  std::string target_frame;           // the frame the node works in (map, odom)
  std::string robot_base_frame = "base_footprint";
  std::size_t queue_size = 10;  // clouds held while their transforms are missing
  double timeout_s = 0.3;       // held longer: dropped (timeout)
  double recent_s = 5.0;        // a problem this recent makes the status WARN, a cloud older STALE
  // A cloud stamped at most this much past the newest transform is delivered at once, the
  // transforms extrapolated (lookupExtrapolated; counted `extrapolated`). 0: wait for them.
  double max_extrapolation_s = 0.0;
};

// buffer.lookup(target, source, t); when t is past the chain's newest common time by at most
// `max_extrapolation_s`, the transform there continued at the velocity of its newest 10 ms
// (translation and rotation linear in time). `extrapolated` (optional) says which it was.
tf::Result<geometry::Transform3> lookupExtrapolated(const tf::TransformBuffer& buffer,
                                                    std::string_view target,
                                                    std::string_view source, tf::TimePoint t,
                                                    double max_extrapolation_s,
                                                    bool* extrapolated = nullptr);

// A cloud whose transforms are known at its stamp.
struct CloudInFrame {
  const Cloud& cloud;                      // points in the cloud's own frame
  const geometry::Transform3& sensor;      // cloud frame -> target frame
  const geometry::Transform3& robot_base;  // robot_base_frame -> target frame
};

class CloudIntake {
 public:
  using Callback = std::function<void(const CloudInFrame&)>;

  // Subscribes to params.topic (topics::kScanPoints' reader QoS). `listener` and its buffer must
  // outlive the intake; `on_cloud` runs on the executor thread.
  CloudIntake(Node& node, TransformListener& listener, CloudIntakeParams params, Callback on_cloud);
  ~CloudIntake();
  CloudIntake(const CloudIntake&) = delete;
  CloudIntake& operator=(const CloudIntake&) = delete;

  // Counters and the last problems (rate_hz over period_s, received, delivered, tf_*,
  // dropped_before_clock, dropped_malformed, dropped_lookup_failed, points_non_finite, last_*),
  // and the summary: STALE when nothing came or the last cloud is old, WARN on a recent problem.
  // The node adds its own keys and merges its own summary after this.
  void report(DiagnosticStatusBuilder& s, double period_s);

  std::uint64_t received() const { return received_; }
  std::uint64_t delivered() const { return delivered_; }
  std::uint64_t extrapolated() const { return extrapolated_; }

 private:
  std::optional<Cloud> parse(const msg::PointCloud2& m);
  void deliver(const Cloud& cloud);

  Node& node_;
  tf::TransformBuffer& buffer_;
  CloudIntakeParams p_;
  Callback on_cloud_;
  std::uint64_t received_ = 0;
  std::uint64_t delivered_ = 0;
  std::uint64_t extrapolated_ = 0;
  std::uint64_t period_received_ = 0;
  std::int64_t last_cloud_ns_ = 0;  // node clock
  std::uint64_t before_clock_ = 0;
  std::uint64_t points_non_finite_ = 0;
  InputProblem malformed_;
  InputProblem filter_drop_;  // unknown frame, timeout, out of order, cleared, ...
  InputProblem lookup_failed_;
  std::unique_ptr<MessageFilter<Cloud>> filter_;
  std::shared_ptr<dds::Subscription<msg::PointCloud2>> subscription_;
};

// Declares filter_queue_size and filter_timeout_s, the CloudIntakeParams a node exposes, with
// the same descriptions and bounds in every node.
void declareCloudFilterParams(params::Registry& registry, std::int32_t& queue_size,
                              double& timeout_s);

}  // namespace amr::tf_ros
