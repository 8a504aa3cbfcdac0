// amr_controller (docs/control.md, The amr_controller node): a thin shell around
// control::makeController and control::CollisionMonitor:
//  - inputs: /plan (nav_msgs/Path in map, transformed once into odom through tf at the latest
//    time when it arrives; an empty one stops the controller), the obstacle points
//    (obstacle_source: /scan_points through tf_ros::CloudIntake, or the lethal cells of
//    /local_costmap/costmap, both into odom at their stamp), /tracked_obstacles (odom),
//    /odometry/filtered (pose in odom, body twist);
//  - the footprint (controller and monitor) from the URDF's collision shapes, or a polygon
//    parameter;
//  - a cycle runs update(dt) with the measured dt on the node clock, then the collision monitor
//    on the command and the latest points (in base_footprint now), and publishes /cmd_vel (zero
//    without a plan, with stale odometry or stale points) and controller/status. Cycles run on
//    a timer at rate_hz and, for latency, as soon as fresh points arrive (cycle_on_points); the
//    timer skips a tick that comes less than half a period after such a cycle;
//  - controller/enable (latched, from amr_navigator): once a sample came, enabled=false sends
//    one zero and then leaves /cmd_vel alone (status "disabled"), enabled=true or a new goal_id
//    restarts the controller on the path with the goal's tolerances; never a sample: /plan alone
//    decides;
//  - /diagnostics: per input its rate and what was refused, and the control loop.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/control/collision_monitor.hpp"
#include "amr/control/factory.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/cloud_intake.hpp"
#include "amr/tf_ros/footprint_params.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "conversions.hpp"

namespace amr::controller_node {

enum class ObstacleSource : std::uint8_t { kPoints, kCostmap };

class ControllerNode {
 public:
  struct Params {
    std::string odom_frame = "odom";  // the controller works in it
    std::string robot_base_frame = "base_footprint";
    double rate_hz = 20.0;
    bool cycle_on_points = true;  // a cycle as soon as fresh obstacle points arrive, too
    double odom_timeout_s = 0.5;  // older /odometry/filtered: zero command
    control::ControllerConfig controller;
    control::CollisionMonitorParams monitor;
    ObstacleSource obstacle_source = ObstacleSource::kPoints;
    std::string points_topic = "scan_points";
    // The footprint (controller and monitor): the polygon if given, else the URDF's.
    tf_ros::FootprintSource footprint_source;  // a polygon, or the URDF's collision shapes
    std::int32_t filter_queue_size = 10;
    double filter_timeout_s = 0.3;
    // A cloud at most this much newer than the newest odom transform goes in at once, the
    // transform extrapolated (scan-to-/cmd_vel latency: odometry is not aligned with scans).
    double max_extrapolation_s = 0.03;
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;

    std::vector<std::string> validate() const;
  };

  static void declareParams(params::Registry& r, Params& p);
  ControllerNode(Node& node, const Params& p);

 private:
  // Messages per diagnostics period, for the rates.
  struct Input {
    std::uint64_t received = 0;
    std::uint64_t period = 0;
    std::int64_t last_ns = 0;  // node clock
    InputProblem rejected;
  };

  void onPlan(const msg::Path& m);
  void onCloud(const tf_ros::CloudInFrame& in);
  void onCostmap(const msg::OccupancyGrid& m);
  void onPoints();  // after points_odom_ changed
  void onTracks(const msg::TrackedObstacleArray& m);
  void onOdom(const msg::Odometry& m);
  void onEnable(const msg::ControllerEnable& m);
  // A fresh controller state for a new goal: the goal latch, the traps, the progress window and
  // the limiter forgotten, the path, state and obstacles given again.
  void restartController(const control::ControllerParams& k);
  void onTimeJump();
  void tick();
  void cycle();
  void movePathWithFrame();
  void reportInput(DiagnosticStatusBuilder& s, Input& in, const char* what);
  void reportLoop(DiagnosticStatusBuilder& s);

  Node& node_;
  Params p_;
  tf::TransformBuffer buffer_;
  tf_ros::TransformListener listener_;
  std::unique_ptr<control::Controller> controller_;
  control::CollisionMonitor monitor_;

  PathInput path_in_;                  // reused
  std::vector<geometry::Pose2> path_;  // in odom
  // The plan's own frame (empty: it came in odom) and the odom <- that frame it is in odom with:
  // each cycle moves path_ as that transform changes (movePathWithFrame).
  std::string path_frame_;
  geometry::Pose2 odom_from_path_;
  bool have_path_ = false;
  std::vector<Eigen::Vector2d> points_odom_;
  std::int64_t points_stamp_ns_ = 0;
  bool have_points_ = false;
  std::vector<Eigen::Vector2d> points_body_;  // reused each cycle
  std::vector<perception::Track> tracks_;
  std::vector<control::MovingDisc> tracks_body_;  // the monitor's, in base_footprint
  geometry::Pose2 pose_;
  geometry::Twist2 body_twist_;
  std::int64_t odom_ns_ = 0;  // node clock when the last odometry came
  bool have_odom_ = false;
  std::int64_t last_tick_ns_ = 0;          // node clock of the last cycle, either trigger
  std::int64_t last_points_cycle_ns_ = 0;  // ... of the last one the points triggered
  CostmapInput costmap_msg_;               // reused
  bool halted_ = true;        // the last cycle sent zero for lack of a plan or odometry
  bool have_enable_ = false;  // a controller/enable came: it decides, not /plan alone
  EnableInput enable_;
  bool disabled_zero_sent_ = false;  // the one zero of this disabled spell

  Input plan_;
  Input clouds_in_;
  Input costmap_in_;
  Input tracks_in_;
  Input odom_;
  Input enable_in_;

  // Loop.
  std::uint64_t cycles_ = 0;
  std::uint64_t cycles_on_points_ = 0;
  std::uint64_t ticks_skipped_ = 0;  // right after a points-triggered cycle
  std::uint64_t stopped_by_monitor_ = 0;
  std::uint64_t slowed_by_monitor_ = 0;
  std::uint64_t zero_no_path_ = 0;
  std::uint64_t zero_stale_odom_ = 0;
  std::uint64_t cycles_disabled_ = 0;  // no /cmd_vel: the navigator has it
  std::uint64_t restarts_ = 0;         // by controller/enable
  control::ControlOutput last_;
  control::MonitorResult last_monitor_;
  double last_cycle_ms_ = 0.0;
  double max_cycle_ms_ = 0.0;

  StatusStrings strings_;
  msg::ControllerStatus status_msg_{};

  std::unique_ptr<tf_ros::CloudIntake> clouds_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGrid>> costmap_sub_;
  std::shared_ptr<dds::Subscription<msg::Path>> plan_sub_;
  std::shared_ptr<dds::Subscription<msg::TrackedObstacleArray>> tracks_sub_;
  std::shared_ptr<dds::Subscription<msg::Odometry>> odom_sub_;
  std::shared_ptr<dds::Subscription<msg::ControllerEnable>> enable_sub_;
  std::shared_ptr<dds::Publisher<msg::Twist>> cmd_pub_;
  std::shared_ptr<dds::Publisher<msg::ControllerStatus>> status_pub_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::controller_node
