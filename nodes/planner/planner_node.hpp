// amr_planner: the global planner (docs/planning.md, The amr_planner node). A thin shell around
// planning::GlobalPlanner:
//  - inputs: /global_costmap/costmap (latched; every full costmap resyncs) and its updates
//    (those before the first full costmap wait for it; one older than the full costmap is
//    dropped; one not fitting it is refused, counted, and the node waits for the next full
//    costmap); goals on /goal_pose (RViz) and planner/goal (the
//    navigator, with an id, a tolerance and cancel); the robot's pose from tf (global_frame ->
//    robot_base_frame, latest).
//  - a timer at max_rate_hz calls GlobalPlanner::update(), and so do a goal and every applied
//    update at once (the library's rate limit decides whether to search); the plan time is
//    measured here, around update(), on the steady clock (the library takes no clock).
//  - outputs: /plan (nav_msgs/Path in global_frame) when a new path is produced, planner/status
//    on every change, /diagnostics (plan time, expansions, rejected inputs).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "amr/msg/types.hpp"
#include "amr/planning/global_planner.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "conversions.hpp"

namespace amr::planner_node {

class PlannerNode {
 public:
  struct Params {
    std::string global_frame = "map";  // the costmap's, the plan's and the goals' frame
    std::string robot_base_frame = "base_footprint";
    planning::GlobalPlannerParams planner;
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;

    std::vector<std::string> validate() const;
  };

  static void declareParams(params::Registry& r, Params& p);
  PlannerNode(Node& node, const Params& p);

 private:
  struct Status {
    std::string goal_id;
    std::uint8_t code = msg::PlannerStatusConstants::IDLE;
    std::string reason;
    geometry::Pose2 goal;
    bool goal_moved = false;
    double cost = 0.0;
    double length_m = 0.0;
    double plan_time_ms = 0.0;
    std::uint64_t expansions = 0;
    std::uint32_t replans = 0;
  };

  void onCostmap(const msg::OccupancyGrid& m);
  void onUpdate(const msg::OccupancyGridUpdate& m);
  void applyUpdate(const UpdateInput& u);
  void onGoalPose(const msg::PoseStamped& m);
  void onPlannerGoal(const msg::PlannerGoal& m);
  void handleGoal(const std::string& goal_id, const GoalInput& in, double tolerance_m);
  void rejectGoal(const std::string& goal_id, std::uint8_t code, const std::string& reason);
  void tick();
  void setStatus(std::uint8_t code, const std::string& reason, bool force);
  void publishStatus();
  void publishPath(const std::vector<planning::PathPose>& poses);
  void reportCostmap(DiagnosticStatusBuilder& s);
  void reportGoals(DiagnosticStatusBuilder& s);
  void reportPlanning(DiagnosticStatusBuilder& s);

  Node& node_;
  Params p_;
  tf::TransformBuffer buffer_;
  tf_ros::TransformListener listener_;
  planning::GlobalPlanner planner_;
  costmap::Costmap scratch_;  // the last costmap message, as costs
  UpdateInput update_;        // reused
  Status status_;

  // Inputs.
  std::uint64_t costmaps_received_ = 0;
  std::uint64_t costmaps_accepted_ = 0;
  std::uint64_t rebuilds_ = 0;
  std::int64_t full_stamp_ns_ = 0;
  InputProblem costmap_rejected_;
  std::uint64_t updates_received_ = 0;
  std::uint64_t updates_applied_ = 0;
  InputProblem update_rejected_;     // another frame, not fitting the costmap
  std::uint64_t updates_early_ = 0;  // before any full costmap (kept for it)
  std::uint64_t updates_stale_ = 0;  // stamped before the current full costmap: dropped
  std::vector<UpdateInput> early_;
  std::uint64_t goals_received_ = 0;
  std::uint64_t goals_accepted_ = 0;
  std::uint64_t goals_moved_ = 0;
  std::uint64_t goals_cleared_ = 0;
  InputProblem goal_rejected_;
  InputProblem pose_failed_;  // no robot pose from tf

  // Planning.
  std::uint64_t searches_ = 0;
  std::uint64_t paths_published_ = 0;
  std::uint64_t kept_ = 0;  // searches whose path hysteresis did not take
  double last_plan_ms_ = 0.0;
  double max_plan_ms_ = 0.0;
  std::uint64_t last_expansions_ = 0;
  planning::Trigger last_trigger_ = planning::Trigger::kNone;

  std::string frame_;  // borrowed by the messages
  std::vector<msg::PoseStamped> path_poses_;
  msg::Path path_msg_{};
  msg::PlannerStatus status_msg_{};

  std::shared_ptr<dds::Subscription<msg::OccupancyGrid>> costmap_sub_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGridUpdate>> updates_sub_;
  std::shared_ptr<dds::Subscription<msg::PoseStamped>> goal_pose_sub_;
  std::shared_ptr<dds::Subscription<msg::PlannerGoal>> planner_goal_sub_;
  std::shared_ptr<dds::Publisher<msg::Path>> plan_pub_;
  std::shared_ptr<dds::Publisher<msg::PlannerStatus>> status_pub_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::planner_node
