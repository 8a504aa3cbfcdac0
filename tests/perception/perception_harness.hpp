#pragma once

// What the moving-obstacle acceptance runs (issue 13) share: the stage that feeds the tracker
// from the closed-loop harness (both lidars merged into base_footprint by the scan-fusion stage,
// a local 6 m rolling window in odom from libs/costmap, odom -> base_footprint from the odometry
// fusion of wheels and IMU as in the real graph), the ground truth of the World's obstacles
// expressed in odom, scenario files written for a case, and the documentation picture.

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/fusion/scan_merger.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/harness/harness.hpp"
#include "amr/perception/obstacle_tracker.hpp"

namespace amr::perception_test {

// A World obstacle at a frame's time, in odom: placed through the robot's odometry pose at that
// time (truth relative to the true robot pose, then the odometry pose), so the figures judge
// perception, not the odometry's drift.
struct TruthObstacle {
  std::string name;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  Eigen::Vector2d map_position_m = Eigen::Vector2d::Zero();  // where it is in the map
};

struct Frame {
  std::int64_t t_ns = 0;
  geometry::Pose2 odom;                       // robot, odom frame
  geometry::Twist2 true_twist;                // robot, body frame
  geometry::Pose2 true_pose;                  // robot, map frame (at the stamp)
  std::vector<perception::Track> tracks;      // confirmed
  std::vector<perception::Track> all_tracks;  // tentative ones too (for traces)
  std::vector<perception::Detection> detections;
  std::vector<TruthObstacle> truth;
};

class PerceptionStage : public harness::Stage {
 public:
  PerceptionStage(const harness::Harness& h, const perception::ObstacleTrackerParams& params);
  std::string_view name() const override { return "perception"; }
  void onStep(const harness::StepOutput& step, harness::Harness& h) override;

  fusion::ScanMerger merger;
  costmap::LayeredCostmap window;
  std::shared_ptr<costmap::ObstacleLayer> obstacles;
  perception::ObstacleTracker tracker;
  std::vector<Frame> frames;
  bool fresh_window = true;
  std::chrono::nanoseconds update_time{0};  // costmap + tracker, wall time
  // The frame to draw (snapshot_frame: index into frames when it was taken).
  bool take_snapshot = false;
  std::size_t snapshot_frame = 0;
  costmap::Costmap snapshot_costmap;
  cv::Mat snapshot_foreground;

 private:
  std::vector<std::pair<std::int64_t, geometry::Pose2>> true_poses_;  // per step
  costmap::Observation obs_;
  fusion::MergeOutput out_;
};

/// The local window and the tracker as the acceptance runs use them.
perception::ObstacleTrackerParams trackerParams();

/// The stages of a run, in order: the odometry fusion (harness::OdomFusionStage, which owns
/// odom -> base_footprint: the config needs wheel_odom_tf false and the IMU on), then perception.
std::shared_ptr<PerceptionStage> addPerceptionStages(
    harness::Harness& h, const perception::ObstacleTrackerParams& params);

/// Writes a scenario on cim_lab (map path absolute) into a temporary folder; returns its path.
std::filesystem::path writeScenario(const std::string& name, const std::string& body);

/// Costmap | foreground | tracks with velocity arrows (and the truth), 3 px per cell.
void writeDocImage(const costmap::Costmap& costmap, const cv::Mat& foreground, const Frame& frame,
                   const std::string& path);

inline bool wheelOdomRequested() {
  const char* env = std::getenv("AMR_PERCEPTION_WHEEL_ODOM");
  return env != nullptr && std::string(env) == "1";
}

inline bool writeDocImages() {
  const char* env = std::getenv("AMR_WRITE_DOC_IMAGES");
  return env != nullptr && std::string(env) == "1";
}

}  // namespace amr::perception_test
