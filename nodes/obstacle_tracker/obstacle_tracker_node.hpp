// amr_obstacle_tracker (docs/perception.md, The amr_obstacle_tracker node): moving obstacles from
// /scan_points. Each cloud (base_footprint, scan fusion's) waits in a tf MessageFilter until
// global_frame (odom) is known at its stamp; its returns go into the node's own rolling window
// (libs/costmap: an obstacle layer holding the latest cloud only, marking range = clearing range,
// unknown tracked), centred on the robot; amr::perception::ObstacleTracker takes the window, the
// robot's pose and the window's time (the stamp minus half a revolution: a return shows where the
// object was when its ray was cast) and the confirmed tracks go out on /tracked_obstacles in
// global_frame, one message per cloud (empty when nothing is tracked). Bad input (malformed
// clouds, NaN points, unknown frames, stamps or /clock going back) is refused, counted and named
// on /diagnostics; the node keeps running.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/msg/types.hpp"
#include "amr/perception/obstacle_tracker.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/cloud_intake.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "conversions.hpp"

namespace amr::obstacle_tracker_node {

class ObstacleTrackerNode {
 public:
  struct Params {
    std::string global_frame = "odom";  // the window's and the tracks' frame
    std::string robot_base_frame = "base_footprint";
    std::string points_topic = "scan_points";
    // The tracker's window: a rolling window centred on the robot, aligned with global_frame.
    double resolution_m = 0.05;
    double width_m = 6.0;
    double height_m = 6.0;
    // true: the window holds the latest cloud only (marks that persist until a ray clears them
    // leave a moving object's trail); false: costmap_2d's persistent marks.
    bool latest_cloud_only = true;
    costmap::ObstacleLayerParams window_layer = [] {
      costmap::ObstacleLayerParams p;
      // Marking as far as clearing, beyond the window's half diagonal (4.24 m): nothing appears
      // at a range limit while the robot drives.
      p.obstacle_max_range_m = 4.5;
      p.raytrace_max_range_m = 4.5;
      p.track_unknown_space = true;
      return p;
    }();
    // One lidar revolution (RPLIDAR A1 at 7 Hz): the window's time is stamp - scan_time_s / 2.
    double scan_time_s = 1.0 / 7.0;
    perception::ObstacleTrackerParams tracker;
    std::int32_t filter_queue_size = 10;
    double filter_timeout_s = 0.3;
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;

    std::vector<std::string> validate() const;
  };

  static void declareParams(params::Registry& r, Params& p);
  ObstacleTrackerNode(Node& node, const Params& p);

 private:
  using Problem = InputProblem;  // amr/runtime/diagnostics.hpp

  void onCloud(const tf_ros::CloudInFrame& in);
  void onTimeJump();
  void publish(const std::vector<perception::Track>& tracks, std::int64_t stamp_ns);
  bool recent(const Problem& p) const;
  void reportInput(DiagnosticStatusBuilder& s);
  void reportTracks(DiagnosticStatusBuilder& s);

  Node& node_;
  Params p_;
  tf::TransformBuffer buffer_;
  tf_ros::TransformListener listener_;
  costmap::LayeredCostmap window_;
  std::shared_ptr<costmap::ObstacleLayer> layer_;
  perception::ObstacleTracker tracker_;
  costmap::Observation observation_;  // reused
  std::vector<msg::TrackedObstacle> obstacles_buffer_;
  msg::TrackedObstacleArray out_msg_{};

  // Inputs.
  std::uint64_t clouds_used_ = 0;
  std::optional<std::int64_t> last_stamp_ns_;  // of the last cloud used
  Problem time_backwards_;                     // a stamp not after the last one used
  Problem clock_jumps_;  // the node clock went back: window and tracks forgotten

  // Outputs.
  std::uint64_t published_ = 0;
  std::size_t last_tracks_ = 0;
  std::size_t last_moving_ = 0;
  double last_update_ms_ = 0.0;
  double max_update_ms_ = 0.0;

  std::unique_ptr<tf_ros::CloudIntake> clouds_;
  std::shared_ptr<dds::Publisher<msg::TrackedObstacleArray>> tracks_pub_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::obstacle_tracker_node
