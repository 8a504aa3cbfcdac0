#include "amr/tf_ros/cloud_intake.hpp"

#include <chrono>
#include <string>
#include <string_view>
#include <utility>

#include "amr/runtime/topics.hpp"

namespace amr::tf_ros {

tf::Result<geometry::Transform3> lookupExtrapolated(const tf::TransformBuffer& buffer,
                                                    std::string_view target,
                                                    std::string_view source, tf::TimePoint t,
                                                    double max_extrapolation_s,
                                                    bool* extrapolated) {
  if (extrapolated != nullptr) *extrapolated = false;
  const auto exact = buffer.lookup(target, source, t);
  if (exact.ok()) return exact.value().transform;
  if (!(max_extrapolation_s > 0.0)) return exact.error();
  const auto latest = buffer.latestCommonTime(target, source);
  if (!latest.ok() || latest.value() <= tf::TimePoint{0} || t <= latest.value() ||
      t - latest.value() > tf::durationFromSeconds(max_extrapolation_s))
    return exact.error();
  // The newest velocity: within the newest interval of 50 Hz odometry.
  constexpr tf::Duration kWindow = std::chrono::milliseconds(10);
  const auto from = buffer.lookup(target, source, latest.value() - kWindow);
  const auto to = buffer.lookup(target, source, latest.value());
  if (!from.ok() || !to.ok()) return exact.error();
  if (extrapolated != nullptr) *extrapolated = true;
  const double ratio = static_cast<double>((t - latest.value() + kWindow).count()) /
                       static_cast<double>(kWindow.count());
  return geometry::interpolate(from.value().transform, to.value().transform, ratio);
}

CloudIntake::CloudIntake(Node& node, TransformListener& listener, CloudIntakeParams params,
                         Callback on_cloud)
    : node_(node),
      buffer_(listener.buffer()),
      p_(std::move(params)),
      on_cloud_(std::move(on_cloud)) {
  filter_ = std::make_unique<MessageFilter<Cloud>>(
      node, listener,
      tf::MessageFilterParams{.target_frames = {p_.target_frame, p_.robot_base_frame},
                              .queue_size = p_.queue_size,
                              .timeout_s = p_.timeout_s},
      [this](Cloud& cloud) { deliver(cloud); });
  filter_->setMaxExtrapolation(p_.max_extrapolation_s);
  filter_->setDropCallback([this](const Cloud& cloud, tf::DropReason reason, std::string_view why) {
    filter_drop_.note(node_.nowNs(), std::string(tf::toString(reason)) + " (frame '" +
                                         cloud.frame_id + "')" +
                                         (why.empty() ? "" : ": " + std::string(why)));
  });
  subscription_ =
      filter_->subscribe<msg::PointCloud2>(p_.topic, topics::kScanPoints.qos.reader,
                                           [this](const msg::PointCloud2& m) { return parse(m); });
}

CloudIntake::~CloudIntake() = default;

std::optional<Cloud> CloudIntake::parse(const msg::PointCloud2& m) {
  const std::int64_t now = node_.nowNs();
  // Without a clock (use_sim_time before /clock) the filter would time the cloud out at once.
  if (now <= 0) {
    ++before_clock_;
    return std::nullopt;
  }
  ++received_;
  ++period_received_;
  last_cloud_ns_ = now;
  Cloud cloud;
  const CloudStatus status = fromMsg(m, cloud);
  if (status != CloudStatus::kOk) {
    malformed_.note(now, std::string(toString(status)) + " (width " + std::to_string(m.width) +
                             ", point_step " + std::to_string(m.point_step) + ")");
    return std::nullopt;
  }
  points_non_finite_ += cloud.non_finite;
  return cloud;
}

void CloudIntake::deliver(const Cloud& cloud) {
  const tf::TimePoint t{cloud.stamp_ns};
  bool sensor_extrapolated = false;
  bool base_extrapolated = false;
  const auto sensor = lookupExtrapolated(buffer_, p_.target_frame, cloud.frame_id, t,
                                         p_.max_extrapolation_s, &sensor_extrapolated);
  const auto base = lookupExtrapolated(buffer_, p_.target_frame, p_.robot_base_frame, t,
                                       p_.max_extrapolation_s, &base_extrapolated);
  if (!sensor.ok() || !base.ok()) {
    lookup_failed_.note(node_.nowNs(),
                        !sensor.ok() ? sensor.error().message : base.error().message);
    return;
  }
  ++delivered_;
  if (sensor_extrapolated || base_extrapolated) ++extrapolated_;
  on_cloud_(CloudInFrame{cloud, sensor.value(), base.value()});
}

void CloudIntake::report(DiagnosticStatusBuilder& s, double period_s) {
  s.add("rate_hz", static_cast<double>(period_received_) / period_s);
  period_received_ = 0;
  s.add("received", received_);
  s.add("delivered", delivered_);
  s.add("extrapolated", extrapolated_);
  addDiagnostics(s, filter_->counters(), "tf_");
  s.add("tf_held", static_cast<std::uint64_t>(filter_->size()));
  s.add("dropped_before_clock", before_clock_);
  s.add("dropped_malformed", malformed_.count);
  s.add("dropped_lookup_failed", lookup_failed_.count);
  s.add("points_non_finite", points_non_finite_);
  if (!malformed_.detail.empty()) s.add("last_malformed", malformed_.detail);
  if (!filter_drop_.detail.empty()) s.add("last_tf_drop", filter_drop_.detail);
  if (!lookup_failed_.detail.empty()) s.add("last_lookup_error", lookup_failed_.detail);
  const std::int64_t now = node_.nowNs();
  if (received_ == 0) {
    s.summary(DiagnosticLevel::Stale,
              "missing: nothing received on " + node_.resolveTopic(p_.topic));
    return;
  }
  s.summary(DiagnosticLevel::Ok, "ok");
  if (static_cast<double>(now - last_cloud_ns_) * 1e-9 > p_.recent_s)
    s.mergeSummary(DiagnosticLevel::Stale, "stale");
  if (malformed_.recent(now, p_.recent_s))
    s.mergeSummary(DiagnosticLevel::Warn, "malformed clouds: " + malformed_.detail);
  if (filter_drop_.recent(now, p_.recent_s))
    s.mergeSummary(DiagnosticLevel::Warn, "clouds dropped: " + filter_drop_.detail);
  if (lookup_failed_.recent(now, p_.recent_s))
    s.mergeSummary(DiagnosticLevel::Warn, "no transform: " + lookup_failed_.detail);
}

void declareCloudFilterParams(params::Registry& registry, std::int32_t& queue_size,
                              double& timeout_s) {
  registry.declare("filter_queue_size", queue_size,
                   {.description = "clouds held until their transforms arrive; when full the "
                                   "oldest is dropped",
                    .min = 1.0,
                    .max = 1000.0});
  registry.declare("filter_timeout_s", timeout_s,
                   {.description = "how long a cloud waits for the node's frame and the robot's "
                                   "base frame at its stamp before it is dropped (node clock)",
                    .unit = "s",
                    .min = 0.001,
                    .max = 10.0});
}

}  // namespace amr::tf_ros
