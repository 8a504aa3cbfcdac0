#pragma once

// The navigator's goal state machine (docs/navigation.md), as a step API (PX4 style: no clock,
// no DDS; amr_navigator feeds it, docs/navigation-protocol.md is the contract with clients):
// - submitGoal / cancel queue the requests in arrival order; update(now_s) handles them:
//   idempotent by goal_id (a repeat is answered with that goal's latest status), a new goal
//   preempts the current one (CANCELED "preempted by <id>"), bad frames and poses are REJECTED.
// - A goal that passed the navigator's own checks goes to the planner first; it is ACCEPTED when
//   the planner took it (planner PLANNING or OK), REJECTED with the planner's reason when the
//   planner refused it (outside the map, blocked), so `amr goal` can tell before it exits.
// - setPlannerStatus / setControllerProgress / setOdomPose / setObstacles give the latest inputs;
//   update() returns what the node must do (plan request, controller on/off, recovery twist,
//   clear the local costmap) and the statuses to publish, in order.
// - Watching a goal: timeout -> FAILED; controller stuck, no progress of min_progress_m within
//   progress_timeout_s (paused while the controller yields to a moving obstacle, up to
//   max_yield_s), or no path for planning_timeout_s -> the next recovery; recoveries are
//   bounded (max_recoveries, each behaviour once per goal) -> FAILED with the reason.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/se2.hpp"
#include "amr/navigation/recovery.hpp"

namespace amr::navigation {

/// The values are amr_msgs/NavigationStatus's constants.
enum class GoalState : std::uint8_t {
  kIdle = 0,
  kAccepted = 1,
  kPlanning = 2,
  kFollowing = 3,
  kRecovering = 4,
  kSucceeded = 5,
  kFailed = 6,
  kCanceled = 7,
  kRejected = 8,
};
std::string_view toString(GoalState state);
bool isTerminal(GoalState state);

struct Goal {
  std::string goal_id;
  std::string client_id;
  std::string frame_id = "map";
  geometry::Pose2 target;
  double xy_tolerance_m = 0.0;     // 0: the default
  double yaw_tolerance_rad = 0.0;  // 0: the default; < 0: any heading
  double timeout_s = 0.0;          // 0: the default
};

struct CancelRequest {
  std::string goal_id;  // empty: the active goal
  std::string client_id;
};

/// The planner's answer (amr_msgs/PlannerStatus) for one plan request.
enum class PlannerState : std::uint8_t {
  kIdle,
  kPlanning,
  kOk,
  kNoPath,
  kInvalidStart,
  kRejectedOutsideMap,
  kRejectedBlocked,
  kRejectedInvalid,
};
std::string_view toString(PlannerState state);

struct PlannerFeedback {
  std::string request_id;  // PlannerStatus.goal_id: the PlanRequest's request_id
  PlannerState state = PlannerState::kIdle;
  std::string reason;
  double path_length_m = 0.0;
};

/// The controller's view of the goal (its ControlOutput, reduced).
struct ControllerProgress {
  double distance_remaining_m = -1.0;  // < 0: unknown
  bool stuck = false;                  // escapes did not help
  bool escaping = false;               // informational: the watchdog keeps running
  bool yielding = false;  // waits for a moving obstacle on purpose: the watchdog pauses
  bool goal_reached = false;
};

struct NavigatorParams {
  std::string global_frame = "map";         // goals in another frame are rejected
  double default_xy_tolerance_m = 0.10;     // for goals that give 0
  double default_yaw_tolerance_rad = 0.15;  // for goals that give 0
  double default_timeout_s = 600.0;         // for goals that give 0
  double planner_answer_timeout_s = 2.0;    // no answer to a new goal: REJECTED
  double planning_timeout_s = 5.0;          // no path this long: a recovery
  double progress_timeout_s = 10.0;         // no progress of min_progress_m this long: recovery
  double min_progress_m = 0.2;
  // The controller yielding to a moving obstacle pauses the progress watchdog, at most this long
  // in a row (a robot kept waiting longer gets its recoveries).
  double max_yield_s = 60.0;
  int max_recoveries = 4;  // per goal; at most one run of each behaviour
  std::vector<RecoveryKind> recoveries{RecoveryKind::kClearCostmap, RecoveryKind::kRotate,
                                       RecoveryKind::kBackOff, RecoveryKind::kWait};
  RotateParams rotate;
  BackOffParams back_off;
  WaitParams wait;
  std::size_t history_size = 32;  // finished goals remembered for repeats

  std::vector<std::string> validate() const;
};

/// NavigationStatus's content.
struct Status {
  std::string goal_id;
  std::string client_id;
  GoalState state = GoalState::kIdle;
  std::string frame_id;
  geometry::Pose2 target;
  double distance_remaining_m = -1.0;
  double elapsed_s = 0.0;
  double speed_mps = 0.0;
  std::uint32_t recoveries = 0;
  std::string reason;
};

enum class PlanCommand : std::uint8_t { kNone, kSend, kClear };

struct PlanRequest {
  std::string request_id;  // goal_id + "#" + attempt: a replan is told apart from the last answer
  std::string frame_id;
  geometry::Pose2 target;
};

struct NavigatorOutput {
  PlanCommand plan = PlanCommand::kNone;
  PlanRequest plan_request;         // with kSend
  bool controller_enabled = false;  // give the controller the path (FOLLOWING only)
  double xy_tolerance_m = 0.0;      // of the active goal, for the controller
  double yaw_tolerance_rad = 0.0;
  std::optional<RecoveryKind> recovery;  // running in this step
  geometry::Twist2 recovery_twist;       // body frame: publish it while recovery is set
  bool clear_local_costmap = false;
  std::vector<Status> publish;       // changes and answers to repeats, in order
  std::vector<std::string> notices;  // for the node's log (ignored cancels, recovery results)
  Status status;                     // the latest status, for the steady-rate publication
};

namespace detail {
// The navigator's private state (outside the class so std::optional sees complete types).
struct Event {
  bool is_cancel = false;
  Goal goal;
  CancelRequest cancel;
};
struct Active {
  Goal goal;
  bool accepted = false;  // false: waiting for the planner's first answer
  GoalState state = GoalState::kIdle;
  double received_s = 0.0;
  double accepted_s = 0.0;
  double timeout_s = 0.0;
  int attempt = 0;
  std::string request_id;
  double request_s = 0.0;
  std::optional<PlannerFeedback> planner;
  double planning_since_s = 0.0;
  double yield_since_s = -1.0;  // < 0: the controller is not yielding
  double anchor_s = 0.0;
  geometry::Pose2 anchor_pose;
  std::uint32_t recoveries = 0;
  std::unique_ptr<RecoveryBehavior> behavior;
  std::string recovery_reason;
};
}  // namespace detail

class Navigator {
 public:
  /// Throws std::invalid_argument when params.validate() reports problems.
  explicit Navigator(NavigatorParams params);

  const NavigatorParams& params() const { return params_; }

  void submitGoal(const Goal& goal);
  void cancel(const CancelRequest& request);
  /// The planner's latest status; kept only when it answers the current plan request.
  void setPlannerStatus(const PlannerFeedback& feedback);
  /// The controller's latest step; only steps after the controller was enabled count.
  void setControllerProgress(const ControllerProgress& progress);
  /// The robot in odom (continuous) and its planar speed.
  void setOdomPose(const geometry::Pose2& odom_pose, double speed_mps);
  /// For the recoveries (base_footprint); copied.
  void setObstacles(std::span<const Eigen::Vector2d> points_body);
  void setMovingObstacles(std::span<const MovingObstacle> obstacles_body);

  NavigatorOutput update(double now_s);

  /// The latest status (IDLE before the first goal).
  const Status& status() const { return status_; }
  bool hasActiveGoal() const { return active_.has_value(); }
  std::uint64_t ignoredCancels() const { return ignored_cancels_; }

 private:
  void handleGoal(const Goal& goal, double now_s, NavigatorOutput& out);
  void handleCancel(const CancelRequest& request, double now_s, NavigatorOutput& out);
  void step(double now_s, NavigatorOutput& out);
  void sendPlan(double now_s, NavigatorOutput& out);
  void setState(GoalState state, double now_s, NavigatorOutput& out, std::string reason = {});
  void finishGoal(GoalState state, std::string reason, double now_s, NavigatorOutput& out);
  void startRecovery(const std::string& why, double now_s, NavigatorOutput& out);
  void startFollowing(double now_s, NavigatorOutput& out);
  Status makeStatus(double now_s) const;
  void remember(const Status& status);
  const Status* findFinished(const std::string& goal_id) const;
  std::unique_ptr<RecoveryBehavior> makeBehavior(RecoveryKind kind) const;
  RecoveryInput recoveryInput(double now_s) const;

  NavigatorParams params_;
  std::vector<detail::Event> events_;
  std::optional<detail::Active> active_;
  std::optional<ControllerProgress> controller_;
  geometry::Pose2 odom_pose_;
  double speed_mps_ = 0.0;
  std::vector<Eigen::Vector2d> points_;
  std::vector<MovingObstacle> obstacles_;
  Status status_;
  std::deque<Status> finished_;
  std::uint64_t ignored_cancels_ = 0;
};

}  // namespace amr::navigation
