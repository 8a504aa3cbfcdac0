#include "scan_fusion_node.hpp"

#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "amr/robot_model/blocked_sectors.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/runtime/config_path.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/topics.hpp"

namespace amr::scan_fusion {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kMaxScanSpanS = 10.0;  // the merger refuses a longer ray span as malformed

// [from, to] with a margin each side, clipped to [-pi, pi].
void addSector(std::vector<fusion::AngularSector>& out, double from, double to, double margin) {
  out.emplace_back(std::max(-std::numbers::pi, from - margin),
                   std::min(std::numbers::pi, to + margin));
}

std::vector<fusion::LidarConfig> lidarConfigs(const ScanFusion::Params& p) {
  std::vector<fusion::LidarConfig> lidars;
  const double margin = p.blocked_margin_deg * kDegToRad;
  if (!p.blocked_sectors_deg.empty()) {
    for (const auto& frame : p.lidar_frames) {
      fusion::LidarConfig c{frame, {}};
      for (std::size_t i = 0; i + 1 < p.blocked_sectors_deg.size(); i += 2)
        addSector(c.blocked_sectors_rad, p.blocked_sectors_deg[i] * kDegToRad,
                  p.blocked_sectors_deg[i + 1] * kDegToRad, margin);
      lidars.push_back(std::move(c));
    }
    return lidars;
  }
  robot_model::RobotModel model;
  try {
    model = robot_model::loadUrdfFile(resolveConfigPath(p.robot_description_file, AMR_SOURCE_DIR));
  } catch (const robot_model::RobotModelError& e) {
    throw ConfigError(std::string("robot_description_file: ") + e.what());
  }
  for (const auto& frame : p.lidar_frames) {
    const auto mount = model.fixedTransform("base_link", frame);
    if (!mount) {
      throw ConfigError("robot_description_file: no fixed transform base_link -> " + frame +
                        " for the blocked sectors (set blocked_sectors_deg)");
    }
    fusion::LidarConfig c{frame, {}};
    for (const auto& [from, to] : robot_model::lidarBlockedSectors(model, *mount))
      addSector(c.blocked_sectors_rad, from, to, margin);
    lidars.push_back(std::move(c));
  }
  return lidars;
}

fusion::ScanMergerParams mergerParams(const ScanFusion::Params& p) {
  fusion::ScanMergerParams m;
  m.base_frame = p.base_frame;
  m.odom_frame = p.odom_frame;
  m.lidars = lidarConfigs(p);
  m.camera_frames = p.camera_frames;
  m.bin_size_rad = p.bin_size_rad;
  m.output_range_max_m = p.range_max_m;
  m.max_age_s = p.max_age_s;
  m.deskew = p.deskew;
  m.deskew_step_s = p.deskew_step_s;
  // The tf filters deliver a scan once odom -> base reaches max_extrapolation_s before its last
  // ray, so the output stamp is covered or extrapolated: never wait (a clamp would be counted).
  m.transform_wait_s = 0.0;
  m.max_extrapolation_s = p.max_extrapolation_s;
  m.depth_decimation = p.depth_decimation;
  m.depth_min_height_m = p.depth_min_height_m;
  m.depth_max_height_m = p.depth_max_height_m;
  m.depth_range_max_m = p.depth_range_max_m;
  return m;
}

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

}  // namespace

std::vector<std::string> ScanFusion::Params::validate() const {
  std::vector<std::string> errors;
  if (scan_topics.size() != lidar_frames.size())
    errors.emplace_back("scan_topics and lidar_frames must have the same length");
  if (depth_topics.size() != camera_frames.size() ||
      camera_info_topics.size() != camera_frames.size())
    errors.emplace_back(
        "depth_topics, camera_info_topics and camera_frames must have the same "
        "length");
  if (scan_topics.empty() && depth_topics.empty())
    errors.emplace_back("at least one scan or depth topic is needed");
  if (blocked_sectors_deg.size() % 2 != 0)
    errors.emplace_back("blocked_sectors_deg must hold pairs [from, to, ...]");
  for (std::size_t i = 0; i + 1 < blocked_sectors_deg.size(); i += 2) {
    if (blocked_sectors_deg[i] > blocked_sectors_deg[i + 1])
      errors.emplace_back("blocked_sectors_deg: from must not exceed to");
  }
  if (robot_description_file.empty() && blocked_sectors_deg.empty() && !lidar_frames.empty())
    errors.emplace_back("robot_description_file is empty and no blocked_sectors_deg given");
  if (depth_min_height_m >= depth_max_height_m)
    errors.emplace_back("depth_min_height_m must be below depth_max_height_m");
  if (filter_queue_size < 1) errors.emplace_back("filter_queue_size must be >= 1");
  if (!std::isfinite(filter_timeout_s) || filter_timeout_s <= 0.0)
    errors.emplace_back("filter_timeout_s must be > 0");
  else if (filter_timeout_s > max_age_s)
    errors.emplace_back(
        "filter_timeout_s must not exceed max_age_s (a message held longer is stale when it is "
        "merged)");
  return errors;
}

void ScanFusion::declareParams(params::Registry& r, Params& p) {
  r.declare("scan_topics", p.scan_topics, {.description = "lidar scan topics to merge"});
  r.declare("lidar_frames", p.lidar_frames,
            {.description = "frame_id of each scan topic, in the same order (others are dropped)"});
  r.declare("depth_topics", p.depth_topics, {.description = "depth images (16UC1, mm)"});
  r.declare("camera_info_topics", p.camera_info_topics,
            {.description = "CameraInfo of each depth topic, in the same order"});
  r.declare("camera_frames", p.camera_frames,
            {.description = "optical frame of each depth topic, in the same order"});
  r.declare("robot_description_file", p.robot_description_file,
            {.description = "URDF whose chassis gives each lidar's blocked sectors; relative "
                            "paths are tried against the working directory, then the repository"});
  r.declare("blocked_sectors_deg", p.blocked_sectors_deg,
            {.description = "[from, to, ...] in each lidar's own frame, CCW, for every lidar; "
                            "empty: derived from the URDF",
             .unit = "deg",
             .min = -180.0,
             .max = 180.0});
  r.declare("blocked_margin_deg", p.blocked_margin_deg,
            {.description = "added each side of every blocked sector (brackets, beam width)",
             .unit = "deg",
             .min = 0.0,
             .max = 30.0});
  r.declare("base_frame", p.base_frame, {.description = "output frame (z = 0 is the floor)"});
  r.declare("odom_frame", p.odom_frame, {.description = "frame of the robot's motion (de-skew)"});
  r.declare("bin_size_rad", p.bin_size_rad,
            {.description = "angular bin of /scan", .unit = "rad", .min = 1e-3, .max = 0.2});
  r.declare("range_max_m", p.range_max_m,
            {.description = "range_max of /scan: a +inf bin is free up to here",
             .unit = "m",
             .min = 0.5,
             .max = 100.0});
  r.declare("max_age_s", p.max_age_s,
            {.description = "an input older than this is left out (and reported)",
             .unit = "s",
             .min = 0.01,
             .max = 10.0});
  r.declare("deskew", p.deskew,
            {.description = "place every ray with the odometry pose at its own time"});
  r.declare("deskew_step_s", p.deskew_step_s,
            {.description = "odometry lookups this far apart, interpolated between",
             .unit = "s",
             .min = 1e-3,
             .max = 0.5});
  r.declare("max_extrapolation_s", p.max_extrapolation_s,
            {.description = "a message whose last ray is at most this much newer than the newest "
                            "odom_frame transform is merged at once, the motion past it "
                            "extrapolated at the newest odometry velocity (motion_extrapolated); "
                            "0: wait for odometry to cover the last ray",
             .unit = "s",
             .min = 0.0,
             .max = 0.2});
  r.declare("filter_queue_size", p.filter_queue_size,
            {.description = "messages held per input topic until their transforms arrive; when "
                            "full the oldest is dropped (tf_dropped_queue_full)",
             .min = 1.0,
             .max = 1000.0});
  r.declare("filter_timeout_s", p.filter_timeout_s,
            {.description = "how long a message waits for base_frame and odom_frame at its "
                            "first and last ray before it is dropped (node clock; <= max_age_s)",
             .unit = "s",
             .min = 0.001,
             .max = 10.0});
  r.declare("merge_without_odometry", p.merge_without_odometry,
            {.description = "a message that timed out waiting for odom_frame (its mount known) "
                            "is merged without de-skew, not dropped: /scan never stalls because "
                            "odometry died (merged_without_odometry, WARN)"});
  r.declare("depth_decimation", p.depth_decimation,
            {.description = "use every n-th depth row and column", .min = 1.0, .max = 64.0});
  r.declare("depth_min_height_m", p.depth_min_height_m,
            {.description = "depth points lower than this above the floor are left out (floor)",
             .unit = "m",
             .min = -1.0,
             .max = 5.0});
  r.declare("depth_max_height_m", p.depth_max_height_m,
            {.description = "depth points higher than this are left out (above the robot)",
             .unit = "m",
             .min = 0.0,
             .max = 10.0});
  r.declare("depth_range_max_m", p.depth_range_max_m,
            {.description = "depth pixels farther than this are left out",
             .unit = "m",
             .min = 0.1,
             .max = 65.0});
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);
}

ScanFusion::ScanFusion(Node& node, const Params& p)
    : node_(node),
      p_(p),
      listener_(node, buffer_),
      merger_([&p] {
        try {
          return fusion::ScanMerger(mergerParams(p));
        } catch (const std::invalid_argument& e) {
          throw ConfigError(e.what());
        }
      }()),
      intrinsics_(p.camera_frames.size()),
      diagnostics_(node, p.diagnostics_period_s, "scan_fusion") {
  scan_pub_ = node.createPublisher(topics::kScan);
  points_pub_ = node.createPublisher(topics::kScanPoints);
  const auto filterParams = [&p] {
    return tf::MessageFilterParams{.target_frames = {p.base_frame, p.odom_frame},
                                   .queue_size = static_cast<std::size_t>(p.filter_queue_size),
                                   .timeout_s = p.filter_timeout_s};
  };
  for (std::size_t i = 0; i < p.scan_topics.size(); ++i) {
    stats_.push_back({node.resolveTopic(p.scan_topics[i])});
    scan_filters_.push_back(std::make_unique<ScanFilter>(
        node, listener_, filterParams(),
        [this, i](geometry::LaserScanData& scan) { onScan(i, scan); }));
    scan_filters_.back()->setMaxExtrapolation(p.max_extrapolation_s);
    scan_filters_.back()->setDropCallback(
        [this, i](const geometry::LaserScanData& scan, tf::DropReason reason, std::string_view) {
          if (mergeableWithoutOdometry(i, scan.frame_id, reason)) onScan(i, scan);
        });
    scan_subs_.push_back(scan_filters_.back()->subscribe<msg::LaserScan>(
        p.scan_topics[i], topics::kScanFront.qos.reader,
        [this, i](const msg::LaserScan& m) { return fromScan(i, m); }));
  }
  for (std::size_t i = 0; i < p.depth_topics.size(); ++i) {
    stats_.push_back({node.resolveTopic(p.depth_topics[i])});
    depth_filters_.push_back(std::make_unique<DepthFilter>(
        node, listener_, filterParams(), [this, i](DepthFrame& frame) { onDepth(i, frame); }));
    depth_filters_.back()->setMaxExtrapolation(p.max_extrapolation_s);
    const std::size_t input = p.scan_topics.size() + i;
    depth_filters_.back()->setDropCallback(
        [this, i, input](const DepthFrame& frame, tf::DropReason reason, std::string_view) {
          if (mergeableWithoutOdometry(input, frame.frame_id, reason)) onDepth(i, frame);
        });
    image_subs_.push_back(depth_filters_.back()->subscribe<msg::Image>(
        p.depth_topics[i], topics::kDepthFront.qos.reader,
        [this, i](const msg::Image& m) { return fromImage(i, m); }));
    info_subs_.push_back(node.createSubscription<msg::CameraInfo>(
        p.camera_info_topics[i], topics::kDepthFrontInfo.qos.reader,
        [this, i](const msg::CameraInfo& m, const dds::SampleInfo&) {
          intrinsics_[i] = fromMsg(m);
        }));
  }
  for (std::size_t i = 0; i < stats_.size(); ++i) {
    // Status "<node>: input /scan_front".
    diagnostics_.add("input " + stats_[i].topic,
                     [this, i](DiagnosticStatusBuilder& s) { reportInput(i, s); });
  }
  diagnostics_.add("output " + node.resolveTopic(topics::kScan.name),
                   [this](DiagnosticStatusBuilder& s) { reportOutput(s); });
}

std::optional<geometry::LaserScanData> ScanFusion::fromScan(std::size_t lidar,
                                                            const msg::LaserScan& m) {
  InputStats& st = stats_[lidar];
  if (!clockRunning(st)) return std::nullopt;
  // Refused at once what the filter would hold for nothing: a frame of another sensor (it would
  // wait for the timeout and hold back this topic's newer scans) ...
  if (dds::view(m.header.frame_id) != p_.lidar_frames[lidar]) {
    ++st.wrong_frame;
    return std::nullopt;
  }
  geometry::LaserScanData scan;
  fromMsg(m, scan);
  // ... and what the merger refuses whatever the transforms (counted there: empty, malformed).
  const double span_s = std::abs(scan.time_increment_s) * static_cast<double>(scan.ranges_m.size());
  if (scan.ranges_m.empty() || !std::isfinite(span_s) || span_s > kMaxScanSpanS) {
    (void)merger_.addScan(scan);
    return std::nullopt;
  }
  return scan;
}

std::optional<DepthFrame> ScanFusion::fromImage(std::size_t camera, const msg::Image& m) {
  InputStats& st = stats_[p_.scan_topics.size() + camera];
  if (!clockRunning(st)) return std::nullopt;
  if (dds::view(m.header.frame_id) != p_.camera_frames[camera]) {
    ++st.wrong_frame;
    return std::nullopt;
  }
  if (!intrinsics_[camera]) {
    ++st.no_camera_info;
    return std::nullopt;
  }
  DepthFrame frame;
  if (fromMsg(m, frame.depth_mm) != ImageStatus::kOk) {
    ++st.bad_encoding;
    return std::nullopt;
  }
  frame.frame_id = std::string(dds::view(m.header.frame_id));
  frame.stamp_ns = toNanoseconds(m.header.stamp);
  frame.width = static_cast<int>(m.width);
  frame.height = static_cast<int>(m.height);
  frame.intrinsics = *intrinsics_[camera];
  return frame;
}

bool ScanFusion::clockRunning(InputStats& st) {
  const std::int64_t now = node_.nowNs();
  // Without a clock (use_sim_time before /clock) the filter would take 0 as the arrival time
  // and time the message out at the first /clock.
  if (now <= 0) {
    ++st.before_clock;
    return false;
  }
  st.last_rx_ns = now;
  ++st.window_count;
  return true;
}

bool ScanFusion::mergeableWithoutOdometry(std::size_t input, const std::string& frame,
                                          tf::DropReason reason) {
  if (!p_.merge_without_odometry) return false;
  if (reason != tf::DropReason::Timeout && reason != tf::DropReason::Unreachable) return false;
  // Without the sensor's mount there is nothing to merge; odometry alone is what is missing.
  if (!buffer_.lookup(p_.base_frame, frame, tf::kLatestTime).ok()) return false;
  ++stats_[input].merged_without_odometry;
  stats_[input].last_without_odometry_ns = node_.nowNs();
  return true;
}

void ScanFusion::onScan(std::size_t lidar, const geometry::LaserScanData& scan) {
  stats_[lidar].last_delivered_ns = node_.nowNs();
  // Refusals are counted by the merger, per input.
  (void)merger_.addScan(scan);
  tryMerge();
}

void ScanFusion::onDepth(std::size_t camera, const DepthFrame& frame) {
  stats_[p_.scan_topics.size() + camera].last_delivered_ns = node_.nowNs();
  (void)merger_.addDepth(frame.view(), frame.intrinsics);
  if (p_.scan_topics.empty()) tryMerge();
}

const tf::MessageFilterCounters& ScanFusion::filterCounters(std::size_t input) const {
  const std::size_t n = scan_filters_.size();
  return input < n ? scan_filters_[input]->counters() : depth_filters_[input - n]->counters();
}

std::size_t ScanFusion::filterHeld(std::size_t input) const {
  const std::size_t n = scan_filters_.size();
  return input < n ? scan_filters_[input]->size() : depth_filters_[input - n]->size();
}

void ScanFusion::tryMerge() {
  if (merger_.merge(node_.nowNs(), buffer_, out_) != fusion::MergeStatus::kOk) return;
  toMsg(out_.scan, scan_msg_);
  scan_pub_->publish(scan_msg_);
  toMsg(out_.points, out_.scan.stamp_ns, out_.scan.frame_id, cloud_msg_);
  points_pub_->publish(cloud_msg_.cloud);
  ++published_;
  ++window_published_;
}

void ScanFusion::reportInput(std::size_t input, DiagnosticStatusBuilder& s) {
  InputStats& st = stats_[input];
  const auto& c = merger_.inputCounters()[input];
  const bool is_lidar = input < p_.scan_topics.size();
  const std::int64_t now = node_.nowNs();
  const double age_s = st.last_rx_ns == 0 ? INFINITY : seconds(now - st.last_rx_ns);
  s.add("frame", std::string(merger_.inputFrame(input)));
  s.add("rate_hz", static_cast<double>(st.window_count) / p_.diagnostics_period_s);
  st.window_count = 0;
  if (std::isfinite(age_s)) {
    s.add("age_s", age_s);
  } else {
    s.add("age_s", "never");
  }
  // The tf filter first (tf_received = tf_delivered + tf_dropped + tf_held), then the merger.
  const tf::MessageFilterCounters& f = filterCounters(input);
  tf_ros::addDiagnostics(s, f, "tf_");
  const std::size_t held = filterHeld(input);
  s.add("tf_held", static_cast<std::uint64_t>(held));
  s.add("dropped_wrong_frame", st.wrong_frame);
  s.add("dropped_before_clock", st.before_clock);
  s.add("received", c.received);
  s.add("dropped_empty", c.empty);
  s.add("dropped_malformed", c.malformed);
  s.add("dropped_out_of_order", c.out_of_order);
  s.add("left_out_stale", c.stale);
  s.add("left_out_no_transform", c.no_transform);
  if (is_lidar) {
    s.add("rays_nan", c.rays_nan);
    s.add("rays_too_close", c.rays_too_close);
    s.add("rays_out_of_bounds", c.rays_out_of_bounds);
    s.add("rays_blocked", c.rays_blocked);
    s.add("rays_free", c.rays_free);
  } else {
    s.add("dropped_camera_info_mismatch", c.camera_info_mismatch);
    s.add("dropped_no_camera_info", st.no_camera_info);
    s.add("dropped_encoding", st.bad_encoding);
    s.add("pixels_no_data", c.pixels_no_data);
    s.add("pixels_out_of_band", c.pixels_out_of_band);
  }
  std::string last_status = "none";
  for (const auto& r : out_.inputs) {
    if (r.frame_id != merger_.inputFrame(input)) continue;
    last_status = std::string(fusion::toString(r.status));
    if (!r.detail.empty()) s.add("last_transform_error", r.detail);
  }
  s.add("last_merge", last_status);
  s.add("merged_without_odometry", st.merged_without_odometry);
  if (st.last_rx_ns == 0) {
    s.summary(DiagnosticLevel::Stale, "missing: nothing received on " + st.topic);
  } else if (age_s > p_.max_age_s) {
    s.summary(DiagnosticLevel::Stale, "stale: left out of the merge");
  } else if (st.last_delivered_ns == 0 || seconds(now - st.last_delivered_ns) > p_.max_age_s) {
    s.summary(DiagnosticLevel::Warn, "receiving, nothing merged: " + std::to_string(held) +
                                         " held for transforms, " + std::to_string(f.dropped()) +
                                         " dropped");
  } else if (st.last_without_odometry_ns != 0 &&
             seconds(now - st.last_without_odometry_ns) <= p_.max_age_s) {
    s.summary(DiagnosticLevel::Warn, "no odometry: merged without de-skew");
  } else if (last_status == "no_transform") {
    s.summary(DiagnosticLevel::Warn, "no transform: left out of the merge");
  } else {
    s.summary(DiagnosticLevel::Ok, "ok");
  }
}

void ScanFusion::reportOutput(DiagnosticStatusBuilder& s) {
  const auto& c = merger_.counters();
  s.add("rate_hz", static_cast<double>(window_published_) / p_.diagnostics_period_s);
  window_published_ = 0;
  s.add("published", published_);
  s.add("deskewed", out_.deskewed);
  s.add("motion_clamped", c.motion_clamped);
  s.add("motion_extrapolated", c.motion_extrapolated);
  s.add("no_motion", c.no_motion);
  std::uint64_t wrong_frame = c.wrong_frame;
  for (const auto& st : stats_)
    wrong_frame += st.wrong_frame;
  s.add("dropped_wrong_frame", wrong_frame);
  std::string missing;
  const std::int64_t now = node_.nowNs();
  for (const auto& st : stats_) {
    if (st.last_rx_ns == 0 || seconds(now - st.last_rx_ns) > p_.max_age_s)
      missing += (missing.empty() ? "" : ", ") + st.topic;
  }
  if (published_ == 0) {
    s.summary(DiagnosticLevel::Stale,
              missing.empty() ? "no output yet" : "no output; missing: " + missing);
  } else if (!missing.empty()) {
    s.summary(DiagnosticLevel::Warn, "merging without " + missing);
  } else {
    s.summary(DiagnosticLevel::Ok, "ok");
  }
  s.add("missing_inputs", missing.empty() ? std::string("none") : missing);
}

}  // namespace amr::scan_fusion
