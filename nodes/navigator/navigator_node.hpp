// amr_navigator: the navigator (docs/navigation.md, The amr_navigator node). A thin shell around
// navigation::Navigator:
//  - inputs: navigate/goal and navigate/cancel (the goal protocol, docs/navigation-protocol.md);
//    planner/status (the planner's answer to each plan request); controller/status (progress,
//    stuck, goal reached; only cycles stamped after the controller was enabled for the current
//    path count); /odometry/filtered (the odom pose for the progress watchdog and the
//    recoveries, the speed for the status); /tracked_obstacles (odom, moved into the body frame:
//    the wait recovery); /scan_points into robot_base_frame through tf (the back-off's rear
//    check).
//  - a timer at rate_hz runs Navigator::update(); a goal, a cancel and a planner answer run it at
//    once (the acknowledgement does not wait for the timer).
//  - the node clock going back (a simulator restart) cancels the active goal.
//  - outputs: planner/goal (a plan request per attempt, cancel = TRUE when a recovery starts
//    or the goal ends); controller/enable (latched, on change: on only while FOLLOWING, with
//    the goal's tolerances); /cmd_vel only while a recovery runs (then one zero);
//    local_costmap/clear; an empty /plan with each planner cancel (a controller without
//    controller/enable stops too);
//    navigate/status (latched) on every change and at status_rate_hz while a goal runs;
//    /diagnostics.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "amr/msg/types.hpp"
#include "amr/navigation/navigator.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/cloud_intake.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "conversions.hpp"

namespace amr::navigator_node {

class NavigatorNode {
 public:
  struct Params {
    navigation::NavigatorParams navigator;  // recoveries and history_size: from the two below
    std::vector<std::string> recoveries{"clear_costmap", "rotate", "back_off", "wait"};
    std::int32_t history_size = 32;
    std::string odom_frame = "odom";  // of /odometry/filtered and /tracked_obstacles
    std::string robot_base_frame = "base_footprint";
    double rate_hz = 10.0;        // Navigator::update() and the recovery twist
    double status_rate_hz = 2.0;  // navigate/status while a goal runs (and on every change)
    std::int32_t filter_queue_size = 10;
    double filter_timeout_s = 0.3;
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;

    std::vector<std::string> validate() const;
    /// navigator with recoveries and history_size filled in (validate() first).
    navigation::NavigatorParams resolved() const;
  };

  static void declareParams(params::Registry& r, Params& p);
  NavigatorNode(Node& node, const Params& p);

 private:
  void onGoal(const msg::NavigationGoal& m);
  void onCancel(const msg::NavigationCancel& m);
  void onPlannerStatus(const msg::PlannerStatus& m);
  void onControllerStatus(const msg::ControllerStatus& m);
  void onOdometry(const msg::Odometry& m);
  void onTracks(const msg::TrackedObstacleArray& m);
  void onCloud(const tf_ros::CloudInFrame& in);
  void onTimeJump(const TimeJump& j);
  void cycle();
  void apply(const navigation::NavigatorOutput& out);
  void clearPlan(std::int64_t now_ns);
  void publishStatus(const navigation::Status& s);
  void setEnable(const EnableState& e);
  void steadyStatus();
  void reportGoals(DiagnosticStatusBuilder& s);
  void reportInputs(DiagnosticStatusBuilder& s);

  Node& node_;
  Params p_;
  tf::TransformBuffer buffer_;
  tf_ros::TransformListener listener_;
  navigation::Navigator navigator_;

  // Inputs.
  std::uint64_t goals_received_ = 0;
  InputProblem goals_invalid_;  // non-finite pose or tolerances (rejected by the navigator)
  std::deque<std::string> invalid_ids_;  // counted once per goal id, not per repeat
  std::deque<std::string> ended_ids_;    // ends counted (repeats are answered again)
  std::uint64_t cancels_received_ = 0;
  std::uint64_t planner_statuses_ = 0;
  std::uint64_t controller_statuses_ = 0;
  std::uint64_t controller_early_ = 0;  // stamped before the controller was enabled: ignored
  std::uint64_t odometry_received_ = 0;
  InputProblem odometry_rejected_;  // another frame, not finite
  bool have_odometry_ = false;
  geometry::Pose2 odom_pose_;
  std::uint64_t tracks_received_ = 0;
  InputProblem tracks_rejected_;                       // another frame
  std::vector<navigation::MovingObstacle> obstacles_;  // reused
  std::vector<Eigen::Vector2d> points_;                // reused

  // Outputs.
  std::uint64_t accepted_ = 0, succeeded_ = 0, failed_ = 0, canceled_ = 0, rejected_ = 0;
  std::uint64_t recoveries_run_ = 0;
  std::uint64_t costmap_clears_ = 0;
  std::uint64_t plans_cleared_ = 0;  // planner goal cleared and an empty /plan sent
  std::uint64_t time_jumps_ = 0;     // the node clock went back (the active goal is canceled)
  std::uint64_t statuses_published_ = 0;
  std::string last_end_;  // the last goal that ended, and how
  bool recovery_twist_sent_ = false;
  std::int64_t enabled_since_ns_ = 0;
  EnableState enable_;
  bool enable_published_ = false;
  std::string last_request_id_;  // for the planner cancel
  navigation::Status status_;    // latest

  StatusStrings status_strings_;
  msg::NavigationStatus status_msg_{};
  msg::PlannerGoal planner_goal_msg_{};
  navigation::PlanRequest plan_request_;  // borrowed by planner_goal_msg_
  msg::ControllerEnable enable_msg_{};
  msg::Path empty_path_{};
  std::string clear_requester_;
  msg::ClearCostmap clear_msg_{};

  std::unique_ptr<tf_ros::CloudIntake> clouds_;
  std::shared_ptr<dds::Subscription<msg::NavigationGoal>> goal_sub_;
  std::shared_ptr<dds::Subscription<msg::NavigationCancel>> cancel_sub_;
  std::shared_ptr<dds::Subscription<msg::PlannerStatus>> planner_sub_;
  std::shared_ptr<dds::Subscription<msg::ControllerStatus>> controller_sub_;
  std::shared_ptr<dds::Subscription<msg::Odometry>> odom_sub_;
  std::shared_ptr<dds::Subscription<msg::TrackedObstacleArray>> tracks_sub_;
  std::shared_ptr<dds::Publisher<msg::NavigationStatus>> status_pub_;
  std::shared_ptr<dds::Publisher<msg::PlannerGoal>> planner_goal_pub_;
  std::shared_ptr<dds::Publisher<msg::ControllerEnable>> enable_pub_;
  std::shared_ptr<dds::Publisher<msg::Path>> plan_pub_;
  std::shared_ptr<dds::Publisher<msg::Twist>> cmd_pub_;
  std::shared_ptr<dds::Publisher<msg::ClearCostmap>> clear_pub_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::navigator_node
