// amr_scan_fusion: the lidars (any list of scan topics) and the depth cameras merged into one
// 360-degree /scan and /scan_points in base_footprint by amr_fusion's ScanMerger, once per
// completed lidar revolution. Each input topic has its own tf MessageFilter: a message is held
// until base_footprint and odom are known at its first and last ray (so the de-skew has odometry
// at every ray), dropped with a counted reason otherwise. A missing or stale input is left out
// and named on /diagnostics.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/fusion/scan_merger.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/message_filter.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "conversions.hpp"

namespace amr::scan_fusion {

class ScanFusion {
 public:
  struct Params {
    std::vector<std::string> scan_topics{"scan_front", "scan_rear"};
    std::vector<std::string> lidar_frames{"lidar_front", "lidar_rear"};
    std::vector<std::string> depth_topics{"camera_front/depth/image_rect_raw",
                                          "camera_rear/depth/image_rect_raw"};
    std::vector<std::string> camera_info_topics{"camera_front/depth/camera_info",
                                                "camera_rear/depth/camera_info"};
    std::vector<std::string> camera_frames{"camera_front_depth_optical_frame",
                                           "camera_rear_depth_optical_frame"};
    std::string robot_description_file = "config/robot/scout_mini.urdf";
    std::vector<double> blocked_sectors_deg;  // empty: from the URDF; else [from, to, ...]
    double blocked_margin_deg = 2.0;          // added each side (lidar brackets, A1 step)
    std::string base_frame = "base_footprint";
    std::string odom_frame = "odom";
    double bin_size_rad = 0.017453292519943295;
    double range_max_m = 12.0;
    double max_age_s = 0.5;
    bool deskew = true;
    double deskew_step_s = 0.01;
    double max_extrapolation_s = 0.03;    // odometry extrapolated this far past its newest sample
    std::int32_t filter_queue_size = 10;  // messages held per input topic
    double filter_timeout_s = 0.3;        // how long one may wait for its transforms
    // A message whose odometry never came is merged without de-skew rather than dropped, so
    // /scan (the collision monitor's input) never stalls because odometry died.
    bool merge_without_odometry = true;
    std::int32_t depth_decimation = 2;
    double depth_min_height_m = 0.03;
    double depth_max_height_m = 1.0;
    double depth_range_max_m = 3.0;
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;
    std::vector<std::string> validate() const;
  };

  static void declareParams(params::Registry& r, Params& p);
  ScanFusion(Node& node, const Params& p);

 private:
  struct InputStats {
    std::string topic;  // resolved
    std::int64_t last_rx_ns = 0;
    std::int64_t last_delivered_ns = 0;  // out of the tf filter into the merger
    std::uint64_t window_count = 0;
    std::uint64_t wrong_frame = 0;     // not this topic's configured frame
    std::uint64_t before_clock = 0;    // use_sim_time before the first /clock: cannot be timed
    std::uint64_t no_camera_info = 0;  // images before any CameraInfo
    std::uint64_t bad_encoding = 0;    // not 16UC1, or a step that does not fit
    // Timed out waiting for odom -> base while its mount was known: merged without de-skew.
    std::uint64_t merged_without_odometry = 0;
    std::int64_t last_without_odometry_ns = 0;
  };

  using ScanFilter = tf_ros::MessageFilter<geometry::LaserScanData>;
  using DepthFilter = tf_ros::MessageFilter<DepthFrame>;

  // A message the tf filter dropped for want of odometry, to merge without de-skew (counted).
  bool mergeableWithoutOdometry(std::size_t input, const std::string& frame, tf::DropReason reason);
  // Conversions into the filters (std::nullopt: refused here, counted).
  std::optional<geometry::LaserScanData> fromScan(std::size_t lidar, const msg::LaserScan& m);
  std::optional<DepthFrame> fromImage(std::size_t camera, const msg::Image& m);
  bool clockRunning(InputStats& st);  // counts the arrival, or before_clock
  // Deliveries: the transforms for the message are in buffer_.
  void onScan(std::size_t lidar, const geometry::LaserScanData& scan);
  void onDepth(std::size_t camera, const DepthFrame& frame);
  const tf::MessageFilterCounters& filterCounters(std::size_t input) const;
  std::size_t filterHeld(std::size_t input) const;
  void tryMerge();
  void reportInput(std::size_t input, DiagnosticStatusBuilder& s);
  void reportOutput(DiagnosticStatusBuilder& s);

  Node& node_;
  Params p_;
  tf::TransformBuffer buffer_;
  tf_ros::TransformListener listener_;
  fusion::ScanMerger merger_;
  fusion::MergeOutput out_;
  std::vector<InputStats> stats_;  // lidars, then cameras (as the merger's inputs)
  std::vector<std::optional<fusion::CameraIntrinsics>> intrinsics_;
  std::vector<std::unique_ptr<ScanFilter>> scan_filters_;  // one per topic (ordered delivery)
  std::vector<std::unique_ptr<DepthFilter>> depth_filters_;
  msg::LaserScan scan_msg_{};
  PointCloudMessage cloud_msg_;
  std::uint64_t published_ = 0;
  std::uint64_t window_published_ = 0;
  std::shared_ptr<dds::Publisher<msg::LaserScan>> scan_pub_;
  std::shared_ptr<dds::Publisher<msg::PointCloud2>> points_pub_;
  std::vector<std::shared_ptr<dds::Subscription<msg::LaserScan>>> scan_subs_;
  std::vector<std::shared_ptr<dds::Subscription<msg::Image>>> image_subs_;
  std::vector<std::shared_ptr<dds::Subscription<msg::CameraInfo>>> info_subs_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::scan_fusion
