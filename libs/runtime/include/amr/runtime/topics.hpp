// Every topic of the graph, with its type and QoS, in one place. Names are relative, so a node
// namespace (/robot1) prefixes them; docs/topics.md lists them with publishers and subscribers.
#pragma once

#include <chrono>
#include <string_view>
#include <vector>

#include "amr/dds/qos.hpp"
#include "amr/msg/types.hpp"

namespace amr::topics {

template <class T>
struct Topic {
  using Message = T;
  std::string_view name;
  dds::TopicQos qos;  // writer and reader sides (dds::profile)
};

using namespace std::chrono_literals;

// How quickly a subscriber learns that one of our command publishers died: the liveliness
// lease our writers offer. Readers request none, so ROS 2 default-QoS writers match too.
inline constexpr std::chrono::milliseconds kCommandLease = 500ms;

// The catalogue, written once: X(variable, message type, relative name, dds::profile QoS).
// Each line declares `topics::<variable>` below and an entry of catalogue().
// clang-format off
#define AMR_TOPIC_CATALOGUE(X)                                                                  \
  /* Sensors */                                                                                 \
  X(kScanFront, LaserScan, "scan_front", sensor())                                              \
  X(kScanRear, LaserScan, "scan_rear", sensor())                                                \
  X(kScan, LaserScan, "scan", sensor()) /* fused 360 degree scan */                             \
  X(kScanPoints, PointCloud2, "scan_points", sensor(2)) /* the fused returns, x y z */          \
  X(kImu, Imu, "imu", sensor(20))                                                               \
  X(kDepthFront, Image, "camera_front/depth/image_rect_raw", image(2))                          \
  X(kDepthFrontInfo, CameraInfo, "camera_front/depth/camera_info", sensor(2))                   \
  X(kDepthRear, Image, "camera_rear/depth/image_rect_raw", image(2))                            \
  X(kDepthRearInfo, CameraInfo, "camera_rear/depth/camera_info", sensor(2))                     \
  /* Robot state; joint_states is read best effort, as robot_state_publisher does */           \
  X(kOdom, Odometry, "odom", state(10))                                                         \
  X(kOdometryFiltered, Odometry, "odometry/filtered", state(10)) /* amr_odom_fusion */          \
  X(kJointStates, JointState, "joint_states", sensor(10))                                       \
  X(kTf, TFMessage, "tf", state(100))                                                           \
  X(kTfStatic, TFMessage, "tf_static", latched())                                               \
  X(kBaseState, BaseState, "base_state", state(10))                                             \
  X(kDiagnostics, DiagnosticArray, "diagnostics", state(20))                                    \
  X(kBaseClearErrors, BaseClearErrors, "base/clear_errors", state(5))                           \
  /* Commands: keep last 1; our writers offer a lease so the base stops when they die */        \
  X(kCmdVel, Twist, "cmd_vel", command(kCommandLease))                                          \
  /* Maps, plans and navigation */                                                              \
  X(kMap, OccupancyGrid, "map", latched())                                                      \
  /* amr_mapping localization: Nav2 AMCL's QoS (latched pose; RViz's initial pose tool) */      \
  X(kAmclPose, PoseWithCovarianceStamped, "amcl_pose", latched())                               \
  X(kInitialPose, PoseWithCovarianceStamped, "initialpose", state(1))                           \
  /* amr_costmap: Nav2's Costmap2DPublisher QoS (reliable, transient local, keep last 1) */     \
  X(kGlobalCostmap, OccupancyGrid, "global_costmap/costmap", latched())                         \
  /* the planner applies every global update: 10 kept, so a burst is not lost (same match) */   \
  X(kGlobalCostmapUpdates, OccupancyGridUpdate, "global_costmap/costmap_updates", latched(10))  \
  X(kLocalCostmap, OccupancyGrid, "local_costmap/costmap", latched())                           \
  X(kLocalCostmapUpdates, OccupancyGridUpdate, "local_costmap/costmap_updates", latched())      \
  /* the navigator's clear_costmap recovery: the obstacle layer forgets its marks */              \
  X(kLocalCostmapClear, ClearCostmap, "local_costmap/clear", state(5))                            \
  X(kPlan, Path, "plan", state(1))                                                              \
  /* amr_planner: goal_pose as RViz's 2D Goal Pose (reliable, volatile); navigator goals */     \
  X(kGoalPose, PoseStamped, "goal_pose", state(10))                                             \
  X(kPlannerGoal, PlannerGoal, "planner/goal", state(10))                                       \
  X(kPlannerStatus, PlannerStatus, "planner/status", latched())                                 \
  X(kTrackedObstacles, TrackedObstacleArray, "tracked_obstacles", state(5))                     \
  X(kControllerStatus, ControllerStatus, "controller/status", state(10)) /* each cycle */       \
  /* the navigator switches the controller (on while FOLLOWING); latched: a restart sees it */    \
  X(kControllerEnable, ControllerEnable, "controller/enable", latched())                          \
  /* goals are acknowledged on navigate/status, not latched (docs/navigation-protocol.md) */    \
  X(kNavigationGoal, NavigationGoal, "navigate/goal", state(10))                                \
  X(kNavigationCancel, NavigationCancel, "navigate/cancel", state(5))                           \
  X(kNavigationStatus, NavigationStatus, "navigate/status", latched())                          \
  /* Simulated time (rclcpp ClockQoS on the reader side) */                                     \
  X(kClock, Clock, "clock", clock())                                                            \
  /* Simulator ground truth: for tests and metrics only, never read by navigation nodes.     */ \
  /* sim/events is latched with history so a late subscriber still sees the run's events.   */ \
  X(kSimGroundTruth, Odometry, "sim/ground_truth", state(10))                                   \
  X(kSimObstacles, SimObstacleArray, "sim/obstacles", state(5))                                 \
  X(kSimEvents, SimEvent, "sim/events", latched(100))
// clang-format on

#define AMR_DECLARE_TOPIC(var, type, topic_name, profile_call) \
  inline const Topic<msg::type> var{topic_name, dds::profile::profile_call};
AMR_TOPIC_CATALOGUE(AMR_DECLARE_TOPIC)
#undef AMR_DECLARE_TOPIC

// Name, ROS type and QoS of every catalogue topic, for tools that only know a topic's name.
struct CatalogueEntry {
  std::string_view name;
  std::string_view ros_type;
  dds::TopicQos qos;
};
const std::vector<CatalogueEntry>& catalogue();
// The catalogue entry whose relative name equals `ros_name` without its namespace prefix
// (e.g. "/robot1/cmd_vel" finds "cmd_vel"), or null.
const CatalogueEntry* findInCatalogue(std::string_view ros_name);

}  // namespace amr::topics
