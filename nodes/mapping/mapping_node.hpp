// amr_mapping: one executable, parameter `mode`.
//  - slam: amr_slam's online SLAM on /scan (base_footprint) with every return of the same merge
//    from /scan_points (paired by stamp, the lidars' height band only) and the odometry (odom ->
//    base_footprint on /tf at each scan's stamp, /odometry/filtered for its covariance);
//    publishes /map (latched, at most map_rate_hz) and map -> odom on /tf.
//  - localization: loads a Nav2 map (map_yaml), serves it on /map latched as map_server does, and
//    runs amr_localization's Monte Carlo localizer; the initial pose from parameters or from
//    /initialpose (RViz); publishes /amcl_pose and map -> odom on /tf, post-dated by
//    transform_tolerance_s as AMCL does.
// Each /scan waits in a tf MessageFilter until odom -> scan frame is known at its rays. Bad input
// (a scan in an unknown frame, a NaN /initialpose, odometry going back in time) is refused or
// handled, counted and named on /diagnostics; the node keeps running. docs/mapping.md.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/laser_scan.hpp"
#include "amr/localization/monte_carlo_localizer.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/slam/slam.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/message_filter.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "conversions.hpp"

namespace amr::mapping {

enum class Mode { kSlam, kLocalization };
enum class InitialPoseMode { kNone, kPose, kUniform };

class Mapping {
 public:
  struct InitialPoseParams {
    InitialPoseMode mode = InitialPoseMode::kNone;
    double x_m = 0.0;
    double y_m = 0.0;
    double yaw_rad = 0.0;
    double std_xy_m = 0.25;     // AMCL's initial_cov_xx/yy 0.25 m^2 is 0.5 m; tighter is usual
    double std_yaw_rad = 0.26;  // AMCL's initial_cov_aa 0.068 rad^2
  };

  struct Params {
    Mode mode = Mode::kSlam;
    std::string map_yaml;  // localization: Nav2 map YAML (relative: cwd, then the repository)
    std::string map_frame = "map";
    std::string odom_frame = "odom";
    std::string base_frame = "base_footprint";
    std::string scan_topic = "scan";
    std::string odometry_topic = "odometry/filtered";  // empty: no odometry covariance
    std::string scan_points_topic = "scan_points";     // slam; empty: /scan's bins only
    // The lidars' scan plane is 0.200 m above the floor (config/robot/scout_mini.urdf), +-5 cm.
    double slam_points_min_z_m = 0.15;
    double slam_points_max_z_m = 0.25;
    double scan_points_wait_s = 0.1;     // a scan out of the tf filter waits this for its cloud
    double transform_tolerance_s = 0.5;  // map -> odom post-dated by this
    double map_rate_hz = 0.5;            // slam: /map at most this often
    std::int32_t filter_queue_size = 10;
    double filter_timeout_s = 0.3;
    InitialPoseParams initial_pose;
    slam::SlamParams slam;
    std::int64_t slam_min_points = 30;  // slam.matcher.min_points (size_t in the library)
    localization::LocalizerParams localization;
    std::int64_t localization_seed = 1;  // localization.seed (uint64 in the library)
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;

    slam::SlamParams slamParams() const;
    localization::LocalizerParams localizerParams() const;
    std::vector<std::string> validate() const;
  };

  static void declareParams(params::Registry& r, Params& p);
  Mapping(Node& node, const Params& p);

 private:
  using Problem = InputProblem;  // amr/runtime/diagnostics.hpp

  // A scan out of the tf filter and the time (node clock) it came out.
  struct ReadyScan {
    geometry::LaserScanData scan;
    std::int64_t ready_ns = 0;
  };
  // The in-band returns of one /scan_points cloud, kept until its scan comes.
  struct StoredCloud {
    std::int64_t stamp_ns = 0;
    std::vector<Eigen::Vector2d> returns_base;
  };

  std::optional<geometry::LaserScanData> fromScan(const msg::LaserScan& m);
  void onScanReady(geometry::LaserScanData& scan);
  void onCloud(const msg::PointCloud2& m);
  void drainReady();
  const StoredCloud* findCloud(std::int64_t stamp_ns) const;
  void onScan(const geometry::LaserScanData& scan,
              const std::vector<Eigen::Vector2d>* returns_base);
  void onInitialPose(const msg::PoseWithCovarianceStamped& m);
  void processSlam(const geometry::LaserScanData& scan,
                   const std::vector<Eigen::Vector2d>* returns_base,
                   const geometry::Pose2& odom_pose, std::int64_t t_ns);
  void processLocalization(const geometry::LaserScanData& scan, const geometry::Pose2& odom_pose,
                           std::int64_t t_ns);
  void applyInitialPose(const geometry::Pose2& pose, const Eigen::Matrix3d& covariance);
  void publishMapToOdom(std::int64_t scan_stamp_ns);
  void publishPose(std::int64_t stamp_ns);
  void publishMap();
  void reportInput(DiagnosticStatusBuilder& s);
  void reportPoints(DiagnosticStatusBuilder& s);
  void reportOdometry(DiagnosticStatusBuilder& s);
  void reportInitialPose(DiagnosticStatusBuilder& s);
  void reportEstimator(DiagnosticStatusBuilder& s);

  Node& node_;
  Params p_;
  tf::TransformBuffer buffer_;
  tf_ros::TransformListener listener_;
  tf_ros::TransformBroadcaster broadcaster_;
  std::unique_ptr<slam::Slam> slam_;
  std::unique_ptr<localization::MonteCarloLocalizer> mcl_;
  maps::OccupancyGrid grid_;  // localization: the map served; slam: the last published
  msg::OccupancyGrid map_msg_{};
  msg::PoseWithCovarianceStamped pose_msg_{};

  // Inputs.
  std::uint64_t scans_received_ = 0;
  std::uint64_t scans_used_ = 0;
  std::uint64_t window_scans_ = 0;
  std::int64_t last_scan_rx_ns_ = 0;
  std::uint64_t before_clock_ = 0;
  Problem unknown_frame_;   // not base_frame, and no transform to it at all
  Problem not_base_frame_;  // slam: a scan of a sensor frame (the library needs base_frame)
  Problem filter_drop_;     // dropped by the tf filter (last reason)
  Problem odometry_backwards_;
  Problem no_odometry_;  // the lookup failed after delivery (cleared buffer)
  Problem initial_pose_rejected_;
  // /scan_points (slam).
  Cloud cloud_;                     // reused
  std::deque<StoredCloud> clouds_;  // the last filter_queue_size usable clouds
  std::deque<ReadyScan> ready_;     // scans out of the filter waiting for their cloud
  std::uint64_t clouds_received_ = 0;
  std::uint64_t clouds_used_ = 0;
  Problem cloud_malformed_;
  Problem cloud_not_base_frame_;
  std::uint64_t points_non_finite_ = 0;
  std::uint64_t points_out_of_band_ = 0;
  std::uint64_t points_in_band_ = 0;
  std::int64_t last_cloud_rx_ns_ = 0;     // a usable cloud, node clock
  std::int64_t last_cloud_stamp_ns_ = 0;  // the last cloud's stamp (usable or not)
  bool any_cloud_ = false;
  std::uint64_t scans_with_points_ = 0;
  std::uint64_t scans_without_points_ = 0;
  std::uint64_t window_with_points_ = 0;
  std::uint64_t window_without_points_ = 0;
  std::uint64_t initial_poses_ = 0;
  std::uint64_t odometry_received_ = 0;
  std::optional<Eigen::Matrix3d> odom_covariance_;
  std::int64_t last_odom_stamp_ns_ = 0;  // stamp of the last scan's odometry used
  std::int64_t time_offset_ns_ = 0;      // added to stamps so the libraries' time never goes back
  bool time_started_ = false;

  // Outputs.
  std::optional<geometry::Pose2> map_to_odom_;
  std::string last_status_ = "none";
  std::uint64_t updates_ = 0;
  std::uint64_t poses_published_ = 0;
  std::uint64_t maps_published_ = 0;
  bool map_dirty_ = false;
  localization::UpdateReport last_report_;
  std::vector<Eigen::Vector2d> points_;  // reused

  std::unique_ptr<tf_ros::MessageFilter<geometry::LaserScanData>> scan_filter_;
  std::shared_ptr<dds::Subscription<msg::LaserScan>> scan_sub_;
  std::shared_ptr<dds::Subscription<msg::PointCloud2>> points_sub_;
  std::shared_ptr<dds::Subscription<msg::Odometry>> odom_sub_;
  std::shared_ptr<dds::Subscription<msg::PoseWithCovarianceStamped>> initial_pose_sub_;
  std::shared_ptr<dds::Publisher<msg::OccupancyGrid>> map_pub_;
  std::shared_ptr<dds::Publisher<msg::PoseWithCovarianceStamped>> pose_pub_;
  std::uint64_t map_timer_ = 0;
  std::uint64_t points_timer_ = 0;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::mapping
