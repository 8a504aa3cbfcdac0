#include "camera_node.hpp"

#include <time.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <system_error>

#include "amr/camera_io/file_depth_source.hpp"
#include "amr/camera_io/v4l2_depth_source.hpp"
#include "amr/runtime/config_path.hpp"
#include "amr/runtime/run_node.hpp"

namespace amr::camera {

namespace {

constexpr std::uint64_t kBackoffSeed = 0x63616d657261ULL;  // "camera"
// At most this many frames are taken per poll, so a burst cannot starve the IMU timer.
constexpr int kMaxFramesPerPoll = 4;

using DiagLevel = DiagnosticLevel;

std::int64_t monotonicNowNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Now on the kernel clock that IIO timestamps use (current_timestamp_clock).
std::int64_t kernelClockNowNs(const std::string& clock) {
  clockid_t id = CLOCK_REALTIME;
  if (clock == "monotonic") id = CLOCK_MONOTONIC;
  if (clock == "monotonic_raw") id = CLOCK_MONOTONIC_RAW;
  if (clock == "boottime") id = CLOCK_BOOTTIME;
  timespec ts{};
  ::clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t secondsToNs(double s) {
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}

void add(camera_io::SourceCounters& total, const camera_io::SourceCounters& c) {
  total.frames += c.frames;
  total.rejected += c.rejected;
  total.dropped += c.dropped;
  total.device_errors += c.device_errors;
  if (!c.last_error.empty()) total.last_error = c.last_error;
}

void add(camera_io::ImuCounters& total, const camera_io::ImuCounters& c) {
  total.samples += c.samples;
  total.bad_values += c.bad_values;
  total.lost += c.lost;
  if (!c.last_error.empty()) total.last_error = c.last_error;
}

double rate(std::uint64_t count, double period_s) {
  return static_cast<double>(count) / period_s;
}

io::BackoffParams backoffParams(const CameraParams& p) {
  io::BackoffParams b;
  b.initial_s = p.retry_initial_s;
  b.max_s = p.retry_max_s;
  return b;
}

camera_io::CameraCalibration loadCalibration(const CameraParams& p) {
  const std::string configured = p.depth.camera_info_file.empty()
                                     ? "config/camera/camera_" + p.position + "_depth.yaml"
                                     : p.depth.camera_info_file;
  camera_io::CameraCalibration c;
  try {
    c = camera_io::loadCameraInfo(resolveConfigPath(configured, AMR_SOURCE_DIR));
  } catch (const camera_io::CameraInfoError& e) {
    throw ConfigError(std::string("depth.camera_info_file: ") + e.what());
  }
  const auto w = static_cast<std::uint32_t>(p.depth.width);
  const auto h = static_cast<std::uint32_t>(p.depth.height);
  if (c.width != w || c.height != h) {
    throw ConfigError("depth.camera_info_file: calibration is " + std::to_string(c.width) + "x" +
                      std::to_string(c.height) + " but depth.width x depth.height is " +
                      std::to_string(w) + "x" + std::to_string(h) +
                      " (calibrate at the capture resolution; decimation scales it)");
  }
  if (p.depth.output_width > 0) {
    c = camera_io::scaleCalibration(c, static_cast<std::uint32_t>(p.depth.output_width),
                                    static_cast<std::uint32_t>(p.depth.output_height));
  }
  return c;
}

}  // namespace

std::vector<std::string> CameraParams::validate() const {
  std::vector<std::string> e;
  if (depth.enabled) {
    if (depth.source == DepthSourceKind::File && depth.file_path.empty()) {
      e.emplace_back("depth.file_path must be set when depth.source is file");
    }
    if (depth.source == DepthSourceKind::V4l2 && depth.device.empty()) {
      e.emplace_back("depth.device must be set when depth.source is v4l2");
    }
    if ((depth.output_width == 0) != (depth.output_height == 0)) {
      e.emplace_back("depth.output_width and depth.output_height must both be 0 or both set");
    }
    if (depth.output_width > depth.width || depth.output_height > depth.height) {
      e.emplace_back(
          "depth.output_width x depth.output_height must not exceed depth.width x "
          "depth.height");
    }
  }
  if (imu.enabled) {
    if (!camera_io::parseAxisMap(imu.axes)) {
      e.emplace_back(
          "imu.axes must name x, y and z once each, optionally with '-', e.g. "
          "[z, -x, -y]");
    }
    if (imu.linear_acceleration_variance_m2ps4.size() != 3) {
      e.emplace_back("imu.linear_acceleration_variance_m2ps4 needs 3 values (x, y, z)");
    }
    if (imu.angular_velocity_variance_rad2ps2.size() != 3) {
      e.emplace_back("imu.angular_velocity_variance_rad2ps2 needs 3 values (x, y, z)");
    }
  }
  if (retry_max_s < retry_initial_s) e.emplace_back("retry_max_s must be >= retry_initial_s");
  return e;
}

void CameraNode::declareParams(params::Registry& r, Params& p) {
  r.declare("position", p.position,
            {.description = "which camera: selects the topics camera_<position>/depth/* and the "
                            "default frame names",
             .allowed = {"front", "rear"}});
  r.declare("retry_initial_s", p.retry_initial_s,
            {.description = "first reopen delay after a device failure (doubles up to "
                            "retry_max_s, with jitter)",
             .unit = "s",
             .min = 0.01,
             .max = 60.0});
  r.declare("retry_max_s", p.retry_max_s,
            {.description = "longest reopen delay", .unit = "s", .min = 0.01, .max = 600.0});
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);

  auto d = r.group("depth");
  d.declare("enabled", p.depth.enabled, {.description = "publish the depth stream"});
  d.declareEnum("source", p.depth.source,
                {{"v4l2", DepthSourceKind::V4l2}, {"file", DepthSourceKind::File}},
                {.description = "v4l2: the camera's Z16 node; file: recorded frames"});
  d.declare("device", p.depth.device, {.description = "V4L2 capture node that offers Z16"});
  d.declare("file_path", p.depth.file_path,
            {.description = "source file: a directory of frames (16-bit PGM or raw LE uint16) "
                            "or one file of raw frames"});
  d.declare("file_loop", p.depth.file_loop,
            {.description = "source file: start again after the last frame"});
  d.declare("width", p.depth.width,
            {.description = "capture width", .unit = "px", .min = 1, .max = 4096});
  d.declare("height", p.depth.height,
            {.description = "capture height", .unit = "px", .min = 1, .max = 4096});
  d.declare("fps", p.depth.fps,
            {.description = "frame rate (V4L2: requested, the driver may adjust)",
             .unit = "Hz",
             .min = 1.0,
             .max = 300.0});
  d.declare("output_width", p.depth.output_width,
            {.description = "decimated width; 0 = publish at the capture size",
             .unit = "px",
             .min = 0,
             .max = 4096});
  d.declare("output_height", p.depth.output_height,
            {.description = "decimated height; 0 = publish at the capture size",
             .unit = "px",
             .min = 0,
             .max = 4096});
  d.declareEnum("decimation", p.depth.decimation,
                {{"min_nonzero", camera_io::DecimationMode::MinNonZero},
                 {"median", camera_io::DecimationMode::Median}},
                {.description = "block value when decimating: nearest return or lower median "
                                "(zeros = no return are ignored)"});
  d.declare("camera_info_file", p.depth.camera_info_file,
            {.description = "calibration (ROS camera_info YAML) at the capture size; empty: "
                            "config/camera/camera_<position>_depth.yaml"});
  d.declare("frame_id", p.depth.frame_id,
            {.description = "header frame; empty: camera_<position>_depth_optical_frame"});
  d.declare("poll_period_s", p.depth.poll_period_s,
            {.description = "how often the source is asked for a frame",
             .unit = "s",
             .min = 0.001,
             .max = 0.1});
  d.declare("stale_after_s", p.depth.stale_after_s,
            {.description = "diagnostics STALE after this long without a frame",
             .unit = "s",
             .min = 0.05,
             .max = 60.0});

  auto i = r.group("imu");
  i.declare("enabled", p.imu.enabled, {.description = "publish the IMU"});
  i.declareEnum("mode", p.imu.mode, {{"sysfs", ImuMode::Sysfs}, {"buffered", ImuMode::Buffered}},
                {.description = "sysfs: poll the *_raw files at rate_hz; buffered: read "
                                "timestamped records from /dev/iio:deviceN"});
  i.declare("sysfs_root", p.imu.sysfs_root, {.description = "IIO devices directory"});
  i.declare("dev_dir", p.imu.dev_dir,
            {.description = "buffered: directory of the iio:deviceN character devices"});
  i.declare(
      "buffer_length", p.imu.buffer_length,
      {.description = "buffered: samples the kernel keeps per device", .min = 2, .max = 65536});
  i.declare("accel_device", p.imu.accel_device,
            {.description = "accelerometer IIO device: its `name` or a directory (iio:deviceN)"});
  i.declare("gyro_device", p.imu.gyro_device,
            {.description = "gyroscope IIO device: its `name` or a directory (iio:deviceN)"});
  i.declare("rate_hz", p.imu.rate_hz,
            {.description = "sysfs: sample rate; buffered: how often the buffers are drained",
             .unit = "Hz",
             .min = 1.0,
             .max = 1000.0});
  i.declare("frame_id", p.imu.frame_id,
            {.description = "header frame; empty: camera_<position>_imu_frame"});
  i.declare("axes", p.imu.axes,
            {.description = "sensor axis for output x, y, z, optionally negated",
             .allowed = {"x", "y", "z", "-x", "-y", "-z"}});
  i.declare("linear_acceleration_variance_m2ps4", p.imu.linear_acceleration_variance_m2ps4,
            {.description = "diagonal of linear_acceleration_covariance (x, y, z)",
             .unit = "(m/s^2)^2",
             .min = 0.0,
             .max = 100.0});
  i.declare("angular_velocity_variance_rad2ps2", p.imu.angular_velocity_variance_rad2ps2,
            {.description = "diagonal of angular_velocity_covariance (x, y, z)",
             .unit = "(rad/s)^2",
             .min = 0.0,
             .max = 100.0});
  i.declare("stale_after_s", p.imu.stale_after_s,
            {.description = "diagnostics STALE after this long without a sample",
             .unit = "s",
             .min = 0.01,
             .max = 60.0});
}

CameraNode::CameraNode(Node& node, const Params& params)
    : node_(node),
      params_(params),
      depth_frame_id_(params.depth.frame_id.empty()
                          ? "camera_" + params.position + "_depth_optical_frame"
                          : params.depth.frame_id),
      imu_frame_id_(params.imu.frame_id.empty() ? "camera_" + params.position + "_imu_frame"
                                                : params.imu.frame_id),
      depth_backoff_(backoffParams(params), kBackoffSeed ^ std::hash<std::string>{}(node.name())),
      imu_backoff_(backoffParams(params), ~kBackoffSeed ^ std::hash<std::string>{}(node.name())),
      diagnostics_(node, params.diagnostics_period_s) {
  const bool rear = params.position == "rear";
  if (params.depth.enabled) {
    calibration_ = loadCalibration(params);
    distortion_ = calibration_.d;
    if (params.depth.output_width > 0) {
      decimator_.emplace(static_cast<std::uint32_t>(params.depth.width),
                         static_cast<std::uint32_t>(params.depth.height),
                         static_cast<std::uint32_t>(params.depth.output_width),
                         static_cast<std::uint32_t>(params.depth.output_height),
                         params.depth.decimation);
    }
    depth_hardware_id_ = params.depth.source == DepthSourceKind::V4l2
                             ? "v4l2:" + params.depth.device
                             : "file:" + params.depth.file_path;
    image_pub_ = node.createPublisher(rear ? topics::kDepthRear : topics::kDepthFront);
    info_pub_ = node.createPublisher(rear ? topics::kDepthRearInfo : topics::kDepthFrontInfo);
    // A recorded source that cannot be read is a configuration error, not a device to wait for.
    if (!openDepth(node.nowNs()) && params.depth.source == DepthSourceKind::File) {
      throw ConfigError("depth.file_path: " + depth_open_error_);
    }
    node.createTimer(std::chrono::nanoseconds(secondsToNs(params.depth.poll_period_s)),
                     [this] { pollDepth(); });
  }
  if (params.imu.enabled) {
    imu_params_.root = params.imu.sysfs_root;
    imu_params_.accel_device = params.imu.accel_device;
    imu_params_.gyro_device = params.imu.gyro_device;
    imu_params_.axes = *camera_io::parseAxisMap(params.imu.axes);  // validate() checked it
    for (std::size_t k = 0; k < 3; ++k) {
      imu_covariances_.linear_acceleration[k] = params.imu.linear_acceleration_variance_m2ps4[k];
      imu_covariances_.angular_velocity[k] = params.imu.angular_velocity_variance_rad2ps2[k];
    }
    imu_hardware_id_ = "iio:" + params.imu.sysfs_root;
    imu_pub_ = node.createPublisher(topics::kImu);
    (void)openImu(node.nowNs());
    node.createTimer(std::chrono::nanoseconds(secondsToNs(1.0 / params.imu.rate_hz)),
                     [this] { pollImu(); });
  }
  // Statuses "<node>: depth" and "<node>: imu", for the streams that are enabled.
  if (params.depth.enabled)
    diagnostics_.add("depth", [this](DiagnosticStatusBuilder& s) { diagnoseDepth(s); });
  if (params.imu.enabled)
    diagnostics_.add("imu", [this](DiagnosticStatusBuilder& s) { diagnoseImu(s); });
}

bool CameraNode::openDepth(std::int64_t now_ns) {
  const DepthParams& d = params_.depth;
  ++depth_totals_.opens;
  io::Result<std::unique_ptr<camera_io::DepthFrameSource>> opened = io::IoError{};
  if (d.source == DepthSourceKind::V4l2) {
    camera_io::V4l2Params v;
    v.device = d.device;
    v.width = static_cast<std::uint32_t>(d.width);
    v.height = static_cast<std::uint32_t>(d.height);
    v.fps = d.fps;
    auto r = camera_io::V4l2DepthSource::open(v);
    if (r) {
      opened = std::unique_ptr<camera_io::DepthFrameSource>(std::move(r).value());
    } else {
      opened = r.error();
    }
  } else {
    camera_io::FileSourceParams f;
    f.path = d.file_path;
    f.width = static_cast<std::uint32_t>(d.width);
    f.height = static_cast<std::uint32_t>(d.height);
    f.fps = d.fps;
    f.loop = d.file_loop;
    auto r = camera_io::FileDepthSource::open(f);
    if (r) {
      opened = std::unique_ptr<camera_io::DepthFrameSource>(std::move(r).value());
    } else {
      opened = r.error();
    }
  }
  if (!opened) {
    ++depth_totals_.open_failures;
    depth_open_error_ = opened.error().message();
    const double delay_s = depth_backoff_.next();
    depth_retry_at_ns_ = now_ns + secondsToNs(delay_s);
    node_.log().warn("depth: {}; retrying in {:.1f} s", depth_open_error_, delay_s);
    return false;
  }
  depth_ = std::move(opened).value();
  depth_open_error_.clear();
  depth_backoff_.reset();
  node_.log().info("depth: {}", depth_->describe());
  return true;
}

void CameraNode::pollDepth() {
  const std::int64_t now_ns = node_.nowNs();
  if (!depth_) {
    if (end_of_stream_ || now_ns < depth_retry_at_ns_) return;
    if (!openDepth(now_ns)) return;
  }
  camera_io::ReadContext ctx;
  ctx.now_ns = now_ns;
  ctx.monotonic_to_stamp_ns = now_ns - monotonicNowNs();
  ctx.timeout = std::chrono::milliseconds(0);  // the executor keeps serving the IMU timer
  for (int n = 0; n < kMaxFramesPerPoll; ++n) {
    const camera_io::FrameStatus status = depth_->next(ctx, frame_);
    if (status == camera_io::FrameStatus::Frame) {
      publishFrame(frame_);
      continue;
    }
    if (status == camera_io::FrameStatus::Rejected) continue;  // counted by the source
    if (status == camera_io::FrameStatus::EndOfStream) {
      node_.log().info("depth: end of the recording after {} frames", depth_->counters().frames);
      add(depth_totals_.counters, depth_->counters());
      depth_.reset();
      end_of_stream_ = true;
    } else if (status == camera_io::FrameStatus::DeviceLost) {
      add(depth_totals_.counters, depth_->counters());
      const double delay_s = depth_backoff_.next();
      depth_retry_at_ns_ = now_ns + secondsToNs(delay_s);
      node_.log().warn("depth: device lost ({}); reopening in {:.1f} s",
                       depth_totals_.counters.last_error, delay_s);
      depth_.reset();
    }
    return;
  }
}

void CameraNode::publishFrame(const camera_io::DepthFrame& frame) {
  const camera_io::DepthFrame* out = &frame;
  if (decimator_) {
    if (!decimator_->apply(frame, reduced_)) return;  // sources only deliver the configured size
    out = &reduced_;
  }
  msg::Image image;
  toImageMsg(*out, depth_frame_id_, image_bytes_, image);
  msg::CameraInfo info;
  toCameraInfoMsg(calibration_, distortion_, out->stamp_ns, depth_frame_id_, info);
  image_pub_->publish(image);
  info_pub_->publish(info);
  ++depth_published_;
  last_frame_ns_ = node_.nowNs();
}

camera_io::SourceCounters CameraNode::depthCounters() const {
  camera_io::SourceCounters c = depth_totals_.counters;
  if (depth_) add(c, depth_->counters());
  return c;
}

bool CameraNode::openImu(std::int64_t now_ns) {
  ++imu_totals_.opens;
  std::string error;
  if (params_.imu.mode == ImuMode::Buffered) {
    camera_io::IioBufferedParams b;
    b.root = imu_params_.root;
    b.dev_dir = params_.imu.dev_dir;
    b.accel_device = imu_params_.accel_device;
    b.gyro_device = imu_params_.gyro_device;
    b.axes = imu_params_.axes;
    b.buffer_length = static_cast<std::uint32_t>(params_.imu.buffer_length);
    auto r = camera_io::IioBufferedImu::open(b);
    if (r) {
      imu_buffered_ = std::move(r).value();
    } else {
      error = r.error().message();
    }
  } else {
    auto r = camera_io::IioImuReader::open(imu_params_);
    if (r) {
      imu_.emplace(std::move(r).value());
    } else {
      error = r.error().message();
    }
  }
  if (!imuOpen()) {
    ++imu_totals_.open_failures;
    imu_open_error_ = error;
    const double delay_s = imu_backoff_.next();
    imu_retry_at_ns_ = now_ns + secondsToNs(delay_s);
    node_.log().warn("imu: {}; retrying in {:.1f} s", imu_open_error_, delay_s);
    return false;
  }
  imu_open_error_.clear();
  imu_backoff_.reset();
  node_.log().info("imu: {}", imu_ ? imu_->describe() : imu_buffered_->describe());
  return true;
}

void CameraNode::publishImu(const camera_io::ImuSample& sample) {
  imu_pub_->publish(toImuMsg(sample, imu_frame_id_, imu_covariances_));
  ++imu_published_;
  last_imu_ns_ = node_.nowNs();
}

void CameraNode::imuLost(std::int64_t now_ns) {
  add(imu_totals_.counters, imu_ ? imu_->counters() : imu_buffered_->counters());
  imu_.reset();
  imu_buffered_.reset();
  const double delay_s = imu_backoff_.next();
  imu_retry_at_ns_ = now_ns + secondsToNs(delay_s);
  node_.log().warn("imu: {}; reopening in {:.1f} s", imu_totals_.counters.last_error, delay_s);
}

void CameraNode::pollImu() {
  const std::int64_t now_ns = node_.nowNs();
  if (!imuOpen()) {
    if (now_ns < imu_retry_at_ns_ || !openImu(now_ns)) return;
  }
  const std::uint64_t bad_before = imuCounters().bad_values;
  camera_io::ImuReadStatus status = camera_io::ImuReadStatus::Ok;
  if (imu_buffered_) {
    imu_batch_.clear();
    status = imu_buffered_->read(now_ns, now_ns - kernelClockNowNs(imu_buffered_->timestampClock()),
                                 imu_batch_);
    for (const auto& sample : imu_batch_)
      publishImu(sample);
  } else {
    camera_io::ImuSample sample;
    status = imu_->read(now_ns, sample);
    if (status == camera_io::ImuReadStatus::Ok) publishImu(sample);
  }
  if (status == camera_io::ImuReadStatus::BadValue && bad_before == 0) {
    node_.log().warn("imu: {} (counted, reported on /diagnostics)", imuCounters().last_error);
  } else if (status == camera_io::ImuReadStatus::DeviceLost) {
    imuLost(now_ns);
  }
}

camera_io::ImuCounters CameraNode::imuCounters() const {
  camera_io::ImuCounters c = imu_totals_.counters;
  if (imu_) add(c, imu_->counters());
  if (imu_buffered_) add(c, imu_buffered_->counters());
  return c;
}

void CameraNode::diagnoseDepth(DiagnosticStatusBuilder& r) {
  const std::int64_t now_ns = node_.nowNs();
  const double period_s = params_.diagnostics_period_s;
  const camera_io::SourceCounters c = depthCounters();
  r.hardwareId(depth_hardware_id_);
  const bool stale =
      last_frame_ns_ == 0 || now_ns - last_frame_ns_ > secondsToNs(params_.depth.stale_after_s);
  if (!depth_ && !end_of_stream_) {
    r.summary(DiagLevel::Error, depth_open_error_.empty()
                                    ? "device lost: " + c.last_error
                                    : "device not open: " + depth_open_error_);
  } else if (end_of_stream_) {
    r.summary(DiagLevel::Ok, "end of recording");
  } else if (c.rejected > reported_rejected_ || c.dropped > reported_dropped_) {
    // Before STALE: frames arrive, but bad ones.
    r.summary(DiagLevel::Warn, "bad or dropped frames: " + c.last_error);
  } else if (stale) {
    r.summary(DiagLevel::Stale,
              "no frame for " + formatDiagnosticValue(params_.depth.stale_after_s) + " s");
  } else {
    r.summary(DiagLevel::Ok, "ok");
  }
  r.add("frames", c.frames);
  r.add("published", depth_published_);
  r.add("rate_hz", rate(c.frames - reported_frames_, period_s));
  r.add("rejected", c.rejected);
  r.add("dropped", c.dropped);
  r.add("device_errors", c.device_errors);
  r.add("open_failures", depth_totals_.open_failures);
  r.add("last_error", c.last_error.empty() ? depth_open_error_ : c.last_error);
  reported_frames_ = c.frames;
  reported_rejected_ = c.rejected;
  reported_dropped_ = c.dropped;
}

void CameraNode::diagnoseImu(DiagnosticStatusBuilder& r) {
  const std::int64_t now_ns = node_.nowNs();
  const double period_s = params_.diagnostics_period_s;
  const camera_io::ImuCounters c = imuCounters();
  r.hardwareId(imu_            ? imu_->describe()
               : imu_buffered_ ? imu_buffered_->describe()
                               : imu_hardware_id_);
  const bool stale =
      last_imu_ns_ == 0 || now_ns - last_imu_ns_ > secondsToNs(params_.imu.stale_after_s);
  if (!imuOpen()) {
    r.summary(DiagLevel::Error,
              "device not open: " + (imu_open_error_.empty() ? c.last_error : imu_open_error_));
  } else if (c.bad_values > reported_bad_values_) {
    r.summary(DiagLevel::Warn, "bad sysfs values: " + c.last_error);
  } else if (stale) {
    r.summary(DiagLevel::Stale,
              "no sample for " + formatDiagnosticValue(params_.imu.stale_after_s) + " s");
  } else {
    r.summary(DiagLevel::Ok, "ok");
  }
  r.add("samples", c.samples);
  r.add("rate_hz", rate(c.samples - reported_samples_, period_s));
  r.add("bad_values", c.bad_values);
  r.add("lost", c.lost);
  r.add("open_failures", imu_totals_.open_failures);
  r.add("last_error", c.last_error.empty() ? imu_open_error_ : c.last_error);
  reported_samples_ = c.samples;
  reported_bad_values_ = c.bad_values;
}

}  // namespace amr::camera
