#pragma once

// What the SLAM acceptance runs (issue 12) share: the stage that feeds amr::slam::Slam from the
// closed-loop harness (both lidars merged into base_footprint by the scan-fusion stage, the
// simulated wheel odometry), the ground truth (the map with the scenario's obstacles drawn in,
// restricted to the cells the lidars could see from the true trajectory), the figures, and the
// documentation picture.

#include <array>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "amr/fusion/scan_merger.hpp"
#include "amr/geometry/se2.hpp"
#include "amr/harness/harness.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "amr/robot_model/blocked_sectors.hpp"
#include "amr/slam/slam.hpp"

namespace amr::slam_test {

inline constexpr double kPi = 3.14159265358979323846;

geometry::Pose2 toPose2(const geometry::Transform3& t);

// One simulated lidar scan and the true base poses at its first and its last beam (the World
// sweeps the beams from the pose of the lidar's previous scan to the current one).
struct TrueScan {
  std::size_t lidar = 0;  // index into the lidars' mounts
  geometry::Pose2 start;
  geometry::Pose2 end;
};

// A lidar as the World renders it: planar mount in base_footprint, beam i at -pi + i * inc in
// the lidar frame, the chassis' blocked sectors left out, returns up to range_max_m.
struct LidarGeometry {
  std::string frame;
  geometry::Pose2 mount;
  std::vector<robot_model::AngularSector> blocked;
  double angle_increment_rad = 0.0;
  double range_max_m = 0.0;
};

class SlamStage : public harness::Stage {
 public:
  SlamStage(const harness::Harness& h, slam::SlamParams slam_params);
  std::string_view name() const override { return "slam"; }
  void onStep(const harness::StepOutput& step, harness::Harness& h) override;

  fusion::ScanMerger merger;
  slam::Slam slam;
  std::vector<LidarGeometry> lidars;
  std::size_t matched = 0;
  std::size_t odometry_only = 0;
  std::vector<geometry::Pose2> estimate;  // per SLAM update
  std::vector<geometry::Pose2> truth;     // the true pose at each update
  std::vector<TrueScan> true_scans;       // every lidar scan of the World

 private:
  std::array<double, 9> odom_cov_{};
  std::vector<Eigen::Vector2d> returns_;         // the merge's points (/scan_points), x and y
  std::vector<geometry::Pose2> last_scan_pose_;  // per lidar
  std::vector<bool> have_last_;
};

// The true map with the scenario's obstacles drawn in (their footprints; all of them reach the
// lidars' scan plane).
maps::OccupancyGrid truthWithObstacles(const harness::Harness& h);

// 1 for every true occupied cell that a beam of a lidar hits first, cast from the true poses of
// every scan the World rendered (the same beams, mounts, blocked sectors and range as the
// simulated lidars, without noise or dropouts): the cells the lidars could see.
std::vector<std::uint8_t> visibleOccupied(const maps::OccupancyGrid& truth,
                                          const std::vector<LidarGeometry>& lidars,
                                          const std::vector<TrueScan>& scans);

struct MapFigures {
  std::size_t true_occupied = 0;  // all occupied cells of the ground truth
  std::size_t visible = 0;        // of which the lidars could see
  std::size_t visible_found = 0;  // with a mapped occupied cell within 1 cell
  std::size_t mapped_occupied = 0;
  std::size_t mapped_far = 0;  // more than 2 cells from a true occupied cell
  double recall() const {
    return static_cast<double>(visible_found) / static_cast<double>(visible);
  }
  double falseFraction() const {
    return static_cast<double>(mapped_far) / static_cast<double>(mapped_occupied);
  }
};
MapFigures compareMaps(const maps::OccupancyGrid& truth, const std::vector<std::uint8_t>& visible,
                       const maps::OccupancyGrid& mapped);

bool occupiedNear(const maps::OccupancyGrid& g, double wx, double wy, int cells);

// Truth (top) above the SLAM map (bottom, resampled on the truth's cells), the true trajectory
// in green and the SLAM estimate in red on the SLAM map.
void writeDocImage(const maps::OccupancyGrid& truth, const maps::OccupancyGrid& mapped,
                   const std::vector<geometry::Pose2>& truth_poses,
                   const std::vector<geometry::Pose2>& estimate, const std::string& path);

inline bool writeDocImages() {
  const char* env = std::getenv("AMR_WRITE_DOC_IMAGES");
  return env != nullptr && std::string(env) == "1";
}

}  // namespace amr::slam_test
