// amr_odom_fusion: wheel odometry (/odom) and the IMU (/imu) through amr_fusion's OdomFusion
// (orientation filter + EKF). Publishes /odometry/filtered with the filter's own covariance at
// each wheel update and, when publish_tf, owns odom -> base_footprint on /tf. Inputs are fed by
// their message stamps, in stamp order (a short reorder queue across the two topics); bad input
// is dropped and counted by reason on /diagnostics.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "amr/fusion/odom_fusion.hpp"
#include "amr/msg/types.hpp"
#include "amr/params/registry.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "conversions.hpp"

namespace amr::odom_fusion {

struct Params {
  std::string odom_frame = "odom";            // /odom header.frame_id and our output's
  std::string base_frame = "base_footprint";  // /odom child_frame_id and our output's
  // The IMU's frame is not needed (the filter uses the rate about the measured vertical), but
  // it must not change: empty locks onto the first frame seen; else samples must carry it.
  std::string imu_frame;
  bool publish_tf = true;          // odom -> base_footprint on /tf (the base's then off)
  double publish_rate_hz = 0.0;    // 0: at every wheel update; else at most this often (stamps)
  double input_timeout_s = 0.5;    // WARN when an input is silent for longer
  double max_future_s = 0.5;       // stamps further ahead of the node clock are dropped (0: off)
  double reorder_window_s = 0.05;  // wait this long for the other input before feeding alone
  bool use_reported_covariance = true;  // add /odom's twist covariance to the EKF floors
  double diagnostics_period_s = kDefaultDiagnosticsPeriodS;
  fusion::OdomFusionParams fusion;

  std::vector<std::string> validate() const;
};

// Per input, since the start (kept over filter resets after a time jump).
struct InputCounters {
  std::uint64_t received = 0;
  std::uint64_t accepted = 0;
  std::uint64_t forced = 0;         // taken after repeated gate rejections
  std::uint64_t rejected_gate = 0;  // Mahalanobis outliers
  std::uint64_t dropped_old = 0;    // a stamp from the past
  std::uint64_t dropped_non_finite = 0;
  std::uint64_t dropped_wrong_frame = 0;
  std::uint64_t dropped_future = 0;  // stamp beyond max_future_s ahead of the node clock
};

class OdomFusionNode {
 public:
  using Params = odom_fusion::Params;
  static void declareParams(params::Registry& r, Params& p);

  OdomFusionNode(Node& node, const Params& params);

 private:
  enum class Input { kOdom, kImu };
  // One input waiting in the reorder queue (the numbers only; frames were checked on arrival).
  struct Pending {
    Input input;
    std::int64_t stamp_ns;
    geometry::Twist2 twist;
    bool has_covariance;
    Eigen::Matrix3d covariance;
    Eigen::Vector3d gyro_radps;
    Eigen::Vector3d accel_mps2;
    double gyro_variance;
  };
  struct InputState {
    std::string topic;  // resolved, for logs and status names
    InputCounters counters;
    std::int64_t latest_stamp_ns = 0;
    bool seen = false;
    std::int64_t last_rx_ns = 0;  // node clock
    std::uint64_t window_received = 0;
  };

  void onOdom(const msg::Odometry& m);
  void onImu(const msg::Imu& m);
  bool admitStamp(InputState& in, std::int64_t stamp_ns);
  void dropWrongFrame(InputState& in, std::string_view what);
  void enqueue(const Pending& p);
  void release();
  void apply(const Pending& p);
  void publish();
  void onTimeJump();
  InputCounters countersOf(Input input) const;
  void reportInput(Input input, DiagnosticStatusBuilder& s);
  void reportFilter(DiagnosticStatusBuilder& s);

  Node& node_;
  Params params_;
  std::unique_ptr<fusion::OdomFusion> fusion_;
  // Library counts of fusions replaced after a time jump, so the totals never go back.
  InputCounters prior_odom_;
  InputCounters prior_imu_;
  InputState odom_;
  InputState imu_;
  std::string locked_imu_frame_;
  std::deque<Pending> pending_;  // sorted by stamp
  std::int64_t last_publish_stamp_ns_ = 0;
  bool published_any_ = false;
  std::uint64_t published_ = 0;
  std::uint64_t resets_ = 0;
  std::int64_t diag_prev_ns_ = 0;
  OdometryStorage storage_;
  std::shared_ptr<dds::Subscription<msg::Odometry>> odom_sub_;
  std::shared_ptr<dds::Subscription<msg::Imu>> imu_sub_;
  std::shared_ptr<dds::Publisher<msg::Odometry>> pub_;
  std::unique_ptr<tf_ros::TransformBroadcaster> tf_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::odom_fusion
