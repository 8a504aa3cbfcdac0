#include "odom_fusion_node.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "amr/runtime/run_node.hpp"

namespace amr::odom_fusion {

namespace {

// Bounds the reorder queue when one input floods or its stamps run ahead (1 s at 200 Hz).
constexpr std::size_t kMaxPending = 200;

std::int64_t toNs(double s) {
  return std::llround(s * 1e9);
}

void addInto(InputCounters& total, const InputCounters& c) {
  total.received += c.received;
  total.accepted += c.accepted;
  total.forced += c.forced;
  total.rejected_gate += c.rejected_gate;
  total.dropped_old += c.dropped_old;
  total.dropped_non_finite += c.dropped_non_finite;
  total.dropped_wrong_frame += c.dropped_wrong_frame;
  total.dropped_future += c.dropped_future;
}

// What the library counted for one input.
InputCounters libraryCounters(const fusion::OdomFusion& f, bool wheel) {
  const fusion::MeasurementCounters& m = wheel ? f.ekf().wheelCounters() : f.ekf().imuCounters();
  const fusion::OdomFusionDrops d = f.drops();
  InputCounters c;
  c.accepted = m.accepted;
  c.forced = m.forced;
  c.rejected_gate = m.rejected_gate;
  c.dropped_old = wheel ? d.wheel_old : d.imu_old;
  c.dropped_non_finite = wheel ? d.wheel_non_finite : d.imu_non_finite;
  return c;
}

}  // namespace

std::vector<std::string> Params::validate() const {
  std::vector<std::string> errors;
  for (const auto& e : fusion.validate())
    errors.push_back(e);
  if (odom_frame.empty() || base_frame.empty())
    errors.emplace_back("odom_frame and base_frame must not be empty");
  if (odom_frame == base_frame) errors.emplace_back("odom_frame and base_frame must differ");
  return errors;
}

void OdomFusionNode::declareParams(params::Registry& r, Params& p) {
  r.declare("odom_frame", p.odom_frame,
            {.description = "frame of /odom (required on its header) and of /odometry/filtered"});
  r.declare("base_frame", p.base_frame,
            {.description = "robot frame: /odom child_frame_id (required) and ours"});
  r.declare("imu_frame", p.imu_frame,
            {.description = "required /imu frame; empty: the first frame seen, which must then "
                            "not change"});
  r.declare("publish_tf", p.publish_tf,
            {.description = "publish odom -> base_footprint on /tf (switch the base's off)"});
  r.declare("publish_rate_hz", p.publish_rate_hz,
            {.description = "/odometry/filtered at most this often (0: at every /odom)",
             .unit = "Hz",
             .min = 0.0,
             .max = 1000.0});
  r.declare("input_timeout_s", p.input_timeout_s,
            {.description = "WARN on /diagnostics when /odom or /imu is silent for longer",
             .unit = "s",
             .min = 0.01,
             .max = 60.0});
  r.declare("max_future_s", p.max_future_s,
            {.description = "drop inputs stamped further ahead of the node clock (0: off)",
             .unit = "s",
             .min = 0.0,
             .max = 3600.0});
  r.declare("reorder_window_s", p.reorder_window_s,
            {.description = "how long an input waits for the other topic before it is fed alone "
                            "(inputs are fed in stamp order)",
             .unit = "s",
             .min = 0.0,
             .max = 1.0});
  r.declare("use_reported_covariance", p.use_reported_covariance,
            {.description = "add /odom's twist covariance to the EKF's wheel noise floors"});
  declareDiagnosticsPeriod(r, p.diagnostics_period_s);

  auto imu = r.group("imu");
  auto& f = p.fusion.imu;
  imu.declare("gain", f.gain,
              {.description = "Madgwick beta: weight of the accelerometer correction",
               .unit = "rad/s",
               .min = 0.0,
               .max = 10.0});
  imu.declare(
      "gravity_mps2", f.gravity_mps2,
      {.description = "accelerometer norm at rest", .unit = "m/s^2", .min = 1.0, .max = 20.0});
  imu.declare("max_dt_s", f.max_dt_s,
              {.description = "a longer gap between IMU samples is not integrated",
               .unit = "s",
               .min = 0.001,
               .max = 10.0});
  imu.declare("still_window_s", f.still_window_s,
              {.description = "stillness (bias learning) needs this long of still wheels and IMU",
               .unit = "s",
               .min = 0.05,
               .max = 60.0});
  imu.declare("still_max_speed_mps", f.still_max_speed_mps,
              {.description = "wheel speed below which the robot may be still",
               .unit = "m/s",
               .min = 0.0,
               .max = 1.0});
  imu.declare("still_max_rate_radps", f.still_max_rate_radps,
              {.description = "wheel turn rate below which the robot may be still",
               .unit = "rad/s",
               .min = 0.0,
               .max = 1.0});
  imu.declare("still_max_accel_std_mps2", f.still_max_accel_std_mps2,
              {.description = "accelerometer norm spread allowed while still",
               .unit = "m/s^2",
               .min = 1e-6,
               .max = 10.0});
  imu.declare("still_max_accel_error_mps2", f.still_max_accel_error_mps2,
              {.description = "accelerometer norm distance from g allowed while still",
               .unit = "m/s^2",
               .min = 1e-6,
               .max = 10.0});
  imu.declare("still_max_gyro_radps", f.still_max_gyro_radps,
              {.description = "gyro rate (minus the bias) allowed while still",
               .unit = "rad/s",
               .min = 1e-6,
               .max = 10.0});
  imu.declare("odom_timeout_s", f.odom_timeout_s,
              {.description = "without /odom for this long the robot is never still",
               .unit = "s",
               .min = 0.01,
               .max = 60.0});
  imu.declare("bias_time_constant_s", f.bias_time_constant_s,
              {.description = "time constant of the still-time bias filter",
               .unit = "s",
               .min = 0.01,
               .max = 3600.0});
  imu.declare("max_gyro_bias_radps", f.max_gyro_bias_radps,
              {.description = "a larger bias estimate is refused",
               .unit = "rad/s",
               .min = 1e-6,
               .max = 10.0});
  imu.declare("max_sample_age_s", f.max_sample_age_s,
              {.description = "IMU samples older than the newest by more are dropped",
               .unit = "s",
               .min = 0.0,
               .max = 10.0});

  auto ekf = r.group("ekf");
  auto& e = p.fusion.ekf;
  ekf.declare("accel_noise_mps2", e.accel_noise_mps2,
              {.description = "process noise: white acceleration on vx, vy",
               .unit = "m/s^2",
               .min = 1e-6,
               .max = 100.0});
  ekf.declare("angular_accel_noise_radps2", e.angular_accel_noise_radps2,
              {.description = "process noise: white angular acceleration on wz",
               .unit = "rad/s^2",
               .min = 1e-6,
               .max = 100.0});
  ekf.declare("gyro_bias_walk_radps_sqrt_s", e.gyro_bias_walk_radps_sqrt_s,
              {.description = "random walk of the residual gyro bias state (0: frozen)",
               .unit = "rad/s/sqrt(s)",
               .min = 0.0,
               .max = 1.0});
  ekf.declare("wheel_linear_std_mps", e.wheel_linear_std_mps,
              {.description = "wheel vx, vy noise floor", .unit = "m/s", .min = 1e-6, .max = 10.0});
  ekf.declare("wheel_angular_std_radps", e.wheel_angular_std_radps,
              {.description = "wheel wz noise floor", .unit = "rad/s", .min = 1e-6, .max = 10.0});
  ekf.declare("use_wheel_yaw_rate", e.use_wheel_yaw_rate,
              {.description = "fuse the wheels' yaw rate too (a Mecanum base's is biased)"});
  ekf.declare(
      "imu_yaw_rate_std_radps", e.imu_yaw_rate_std_radps,
      {.description = "IMU yaw rate noise floor", .unit = "rad/s", .min = 1e-6, .max = 10.0});
  ekf.declare("wheel_gate_chi2", e.wheel_gate_chi2,
              {.description = "Mahalanobis gate of the wheel twist (3 dof; p = 0.001: 16.27)",
               .min = 0.01,
               .max = 1e6});
  ekf.declare("imu_gate_chi2", e.imu_gate_chi2,
              {.description = "Mahalanobis gate of the IMU yaw rate (1 dof; p = 0.001: 10.83)",
               .min = 0.01,
               .max = 1e6});
  ekf.declare("max_consecutive_rejections", e.max_consecutive_rejections,
              {.description = "after this many gate rejections in a row accept and widen (0: "
                              "never)",
               .min = 0.0,
               .max = 1e6});
  ekf.declare("max_measurement_age_s", e.max_measurement_age_s,
              {.description = "measurements older than the filter time by more are dropped",
               .unit = "s",
               .min = 0.0,
               .max = 10.0});
  ekf.declare(
      "max_predict_step_s", e.max_predict_step_s,
      {.description = "longest single prediction step", .unit = "s", .min = 1e-4, .max = 1.0});
  ekf.declare(
      "initial_pose_std_m", e.initial_pose_std_m,
      {.description = "initial x, y standard deviation", .unit = "m", .min = 0.0, .max = 100.0});
  ekf.declare(
      "initial_yaw_std_rad", e.initial_yaw_std_rad,
      {.description = "initial yaw standard deviation", .unit = "rad", .min = 0.0, .max = 10.0});
  ekf.declare("initial_velocity_std_mps", e.initial_velocity_std_mps,
              {.description = "initial vx, vy standard deviation",
               .unit = "m/s",
               .min = 1e-6,
               .max = 10.0});
  ekf.declare(
      "initial_yaw_rate_std_radps", e.initial_yaw_rate_std_radps,
      {.description = "initial wz standard deviation", .unit = "rad/s", .min = 1e-6, .max = 10.0});
  ekf.declare("initial_gyro_bias_std_radps", e.initial_gyro_bias_std_radps,
              {.description = "initial residual gyro bias standard deviation",
               .unit = "rad/s",
               .min = 0.0,
               .max = 1.0});
}

OdomFusionNode::OdomFusionNode(Node& node, const Params& params)
    : node_(node),
      params_(params),
      fusion_(std::make_unique<fusion::OdomFusion>(params.fusion)),
      locked_imu_frame_(params.imu_frame),
      diagnostics_(node, params.diagnostics_period_s, "odom_fusion") {
  storage_.frame_id = params_.odom_frame;
  storage_.child_frame_id = params_.base_frame;
  odom_.topic = node.resolveTopic(topics::kOdom.name);
  imu_.topic = node.resolveTopic(topics::kImu.name);
  pub_ = node.createPublisher(topics::kOdometryFiltered);
  if (params_.publish_tf) tf_ = std::make_unique<tf_ros::TransformBroadcaster>(node);
  odom_sub_ = node.createSubscription(
      topics::kOdom, [this](const msg::Odometry& m, const dds::SampleInfo&) { onOdom(m); });
  imu_sub_ = node.createSubscription(
      topics::kImu, [this](const msg::Imu& m, const dds::SampleInfo&) { onImu(m); });
  node.onTimeJump([this](const TimeJump&) { onTimeJump(); });
  // Statuses "<node>: /odom", "<node>: /imu", "<node>: filter".
  diagnostics_.add(odom_.topic,
                   [this](DiagnosticStatusBuilder& s) { reportInput(Input::kOdom, s); });
  diagnostics_.add(imu_.topic, [this](DiagnosticStatusBuilder& s) { reportInput(Input::kImu, s); });
  diagnostics_.add("filter", [this](DiagnosticStatusBuilder& s) { reportFilter(s); });
  node.log().info(
      "{} + {} -> {}{}", odom_.topic, imu_.topic, node.resolveTopic(topics::kOdometryFiltered.name),
      params_.publish_tf ? ", " + params_.odom_frame + " -> " + params_.base_frame + " on /tf"
                         : std::string(" (no tf)"));
}

bool OdomFusionNode::admitStamp(InputState& in, std::int64_t stamp_ns) {
  if (stamp_ns <= 0) {  // unset: as old as it gets
    if (in.counters.dropped_old++ == 0)
      node_.log().warn("{}: stamp 0 dropped (counted on /diagnostics)", in.topic);
    return false;
  }
  const std::int64_t now = node_.nowNs();
  if (params_.max_future_s > 0.0 && now > 0 && stamp_ns > now + toNs(params_.max_future_s)) {
    if (in.counters.dropped_future++ == 0) {
      node_.log().warn("{}: stamp {:.3f} s ahead of the clock dropped (counted on /diagnostics)",
                       in.topic, 1e-9 * static_cast<double>(stamp_ns - now));
    }
    return false;
  }
  return true;
}

void OdomFusionNode::dropWrongFrame(InputState& in, std::string_view what) {
  if (in.counters.dropped_wrong_frame++ == 0)
    node_.log().warn("{}: {} (dropped, counted on /diagnostics)", in.topic, what);
}

void OdomFusionNode::onOdom(const msg::Odometry& m) {
  ++odom_.counters.received;
  ++odom_.window_received;
  odom_.last_rx_ns = node_.nowNs();
  const WheelInput in = fromMsg(m);
  if (in.frame_id != params_.odom_frame || in.child_frame_id != params_.base_frame) {
    dropWrongFrame(odom_, "frames '" + std::string(in.frame_id) + "' -> '" +
                              std::string(in.child_frame_id) + "', expected '" +
                              params_.odom_frame + "' -> '" + params_.base_frame + "'");
    return;
  }
  if (!admitStamp(odom_, in.stamp_ns)) return;
  Pending p{};
  p.input = Input::kOdom;
  p.stamp_ns = in.stamp_ns;
  p.twist = in.twist;
  p.has_covariance = params_.use_reported_covariance && in.twist_covariance.has_value();
  if (p.has_covariance) p.covariance = *in.twist_covariance;
  enqueue(p);
}

void OdomFusionNode::onImu(const msg::Imu& m) {
  ++imu_.counters.received;
  ++imu_.window_received;
  imu_.last_rx_ns = node_.nowNs();
  const ImuInput in = fromMsg(m);
  if (in.frame_id.empty()) {
    dropWrongFrame(imu_, "empty frame_id");
    return;
  }
  if (locked_imu_frame_.empty()) {
    locked_imu_frame_ = std::string(in.frame_id);
    node_.log().info("{}: IMU frame '{}'", imu_.topic, locked_imu_frame_);
  } else if (in.frame_id != locked_imu_frame_) {
    dropWrongFrame(
        imu_, "frame '" + std::string(in.frame_id) + "', expected '" + locked_imu_frame_ + "'");
    return;
  }
  if (!admitStamp(imu_, in.stamp_ns)) return;
  Pending p{};
  p.input = Input::kImu;
  p.stamp_ns = in.stamp_ns;
  p.gyro_radps = in.gyro_radps;
  p.accel_mps2 = in.accel_mps2;
  p.gyro_variance = in.gyro_variance;
  enqueue(p);
}

void OdomFusionNode::enqueue(const Pending& p) {
  InputState& in = p.input == Input::kOdom ? odom_ : imu_;
  if (!in.seen || p.stamp_ns > in.latest_stamp_ns) in.latest_stamp_ns = p.stamp_ns;
  in.seen = true;
  const auto at = std::upper_bound(pending_.begin(), pending_.end(), p.stamp_ns,
                                   [](std::int64_t t, const Pending& q) { return t < q.stamp_ns; });
  pending_.insert(at, p);
  release();
}

// Everything both inputs have passed goes to the filter in stamp order; with one input silent,
// what is older than reorder_window_s behind the newest stamp goes alone.
void OdomFusionNode::release() {
  std::int64_t newest = 0;
  if (odom_.seen) newest = odom_.latest_stamp_ns;
  if (imu_.seen) newest = std::max(newest, imu_.latest_stamp_ns);
  std::int64_t horizon = newest - toNs(params_.reorder_window_s);
  if (odom_.seen && imu_.seen)
    horizon = std::max(horizon, std::min(odom_.latest_stamp_ns, imu_.latest_stamp_ns));
  while (!pending_.empty() &&
         (pending_.front().stamp_ns <= horizon || pending_.size() > kMaxPending)) {
    const Pending p = pending_.front();
    pending_.pop_front();
    apply(p);
  }
}

void OdomFusionNode::apply(const Pending& p) {
  if (p.input == Input::kImu) {
    fusion_->addImu(p.stamp_ns, p.gyro_radps, p.accel_mps2, p.gyro_variance);
    return;
  }
  const fusion::MeasurementResult r =
      fusion_->addWheelOdometry(p.stamp_ns, p.twist, p.has_covariance ? &p.covariance : nullptr);
  if (r == fusion::MeasurementResult::kDroppedOld ||
      r == fusion::MeasurementResult::kDroppedNonFinite)
    return;
  publish();
}

void OdomFusionNode::publish() {
  const fusion::OdometryEkf& ekf = fusion_->ekf();
  if (!ekf.started()) return;
  const std::int64_t stamp = ekf.timeNs();
  // tf2 warns about repeated stamps (TF_REPEATED_DATA): never send the same time twice.
  if (published_any_ && stamp <= last_publish_stamp_ns_) return;
  if (published_any_ && params_.publish_rate_hz > 0.0 &&
      stamp - last_publish_stamp_ns_ < toNs(1.0 / params_.publish_rate_hz))
    return;
  pub_->publish(toOdometryMsg(ekf, storage_));
  if (tf_) tf_->send(toOdomTransform(ekf, storage_));
  published_any_ = true;
  last_publish_stamp_ns_ = stamp;
  ++published_;
}

// The clock went back (a simulator restart, a bag loop): the inputs start a new time line, so
// the filter starts over at the origin of odom, as the base's odometry does.
void OdomFusionNode::onTimeJump() {
  addInto(prior_odom_, libraryCounters(*fusion_, true));
  addInto(prior_imu_, libraryCounters(*fusion_, false));
  fusion_ = std::make_unique<fusion::OdomFusion>(params_.fusion);
  pending_.clear();
  odom_.seen = false;
  imu_.seen = false;
  published_any_ = false;
  ++resets_;
  node_.log().warn("time jumped back: filter reset (odom starts again at the robot)");
}

InputCounters OdomFusionNode::countersOf(Input input) const {
  const bool wheel = input == Input::kOdom;
  InputCounters c = wheel ? odom_.counters : imu_.counters;
  addInto(c, wheel ? prior_odom_ : prior_imu_);
  addInto(c, libraryCounters(*fusion_, wheel));
  return c;
}

void OdomFusionNode::reportInput(Input input, DiagnosticStatusBuilder& st) {
  using L = DiagnosticLevel;
  InputState& in = input == Input::kOdom ? odom_ : imu_;
  const std::int64_t now = node_.nowNs();
  const double dt_s = diag_prev_ns_ == 0 ? params_.diagnostics_period_s
                                         : 1e-9 * static_cast<double>(now - diag_prev_ns_);
  const double age_s =
      in.last_rx_ns == 0 ? INFINITY : 1e-9 * static_cast<double>(now - in.last_rx_ns);
  if (in.last_rx_ns == 0) {
    st.summary(L::Warn, "no message yet");
  } else if (age_s > params_.input_timeout_s) {
    st.summary(L::Warn, "no message for " + formatDiagnosticValue(age_s, 1) + " s");
  } else {
    st.summary(L::Ok, "ok");
  }
  const InputCounters c = countersOf(input);
  const fusion::MeasurementCounters& m =
      input == Input::kOdom ? fusion_->ekf().wheelCounters() : fusion_->ekf().imuCounters();
  st.add("rate_hz", dt_s > 0.0 ? static_cast<double>(in.window_received) / dt_s : 0.0, 1);
  st.add("age_s", age_s);
  st.add("received", c.received);
  st.add("accepted", c.accepted);
  st.add("rejected_gate", c.rejected_gate);
  st.add("forced", c.forced);
  st.add("dropped_old", c.dropped_old);
  st.add("dropped_non_finite", c.dropped_non_finite);
  st.add("dropped_wrong_frame", c.dropped_wrong_frame);
  st.add("dropped_future", c.dropped_future);
  st.add("last_mahalanobis2", m.last_mahalanobis2);
  if (input == Input::kImu)
    st.add("frame", locked_imu_frame_.empty() ? std::string("none yet") : locked_imu_frame_);
  in.window_received = 0;
  // The filter status runs last and closes the rate window for both inputs.
}

void OdomFusionNode::reportFilter(DiagnosticStatusBuilder& st) {
  using L = DiagnosticLevel;
  const fusion::OdometryEkf& ekf = fusion_->ekf();
  const fusion::OrientationFilter& f = fusion_->orientation();
  if (imu_.seen && !f.biasValid()) {
    st.summary(L::Warn, "gyro bias not learned yet (needs the robot still)");
  } else {
    st.summary(L::Ok, ekf.started() ? "ok" : "waiting for input");
  }
  const Eigen::Matrix3d p = ekf.poseCovariance();
  st.add("gyro_bias_radps", fusion_->yawRateBiasRadps(), 6);
  st.add("gyro_bias_valid", f.biasValid());
  st.add("still", f.still());
  st.add("x_m", ekf.pose().x);
  st.add("y_m", ekf.pose().y);
  st.add("yaw_rad", ekf.pose().yaw);
  st.add("std_x_m", std::sqrt(std::max(0.0, p(0, 0))), 4);
  st.add("std_y_m", std::sqrt(std::max(0.0, p(1, 1))), 4);
  st.add("std_yaw_rad", std::sqrt(std::max(0.0, p(2, 2))), 4);
  st.add("published", published_);
  st.add("pending", static_cast<std::uint64_t>(pending_.size()));
  st.add("resets", resets_);
  diag_prev_ns_ = node_.nowNs();
}

}  // namespace amr::odom_fusion
