#pragma once

// Blobs of the foreground mask (docs/perception.md, Moving obstacles): OpenCV's
// SimpleBlobDetector with the filters the thesis lists (area, circularity, convexity, inertia),
// then one measurement per blob from the occupied cells of its connected region.
//
// A lidar sees an outline, the faces turned towards it, so the centroid of the cells lies in
// front of the object's centre by up to half its depth. The measurement is the silhouette's
// centre instead: seen from the sensor, the blob spans lateral extent w and its nearest cell lies
// at depth d; a disc or a square (far field, any yaw) then has its centre at depth d + w / 2 on
// the line through the middle of the lateral extent, radius w / 2.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "amr/costmap/costmap.hpp"

namespace amr::perception {

struct BlobParams {
  // Before detection the mask is dilated by this many cells: a lidar outline is one or two cells
  // thick, and SimpleBlobDetector measures contour areas, which are zero for a one-cell line.
  int dilate_cells = 1;
  bool filter_by_area = true;
  double min_area_m2 = 0.02;  // m^2 of the dilated blob (one 0.05 m cell: 0.0025 m^2)
  double max_area_m2 = 1.5;
  bool filter_by_circularity = false;  // 4 pi area / perimeter^2 (disc 1, square 0.785)
  double min_circularity = 0.1;
  double max_circularity = 1.0;
  bool filter_by_convexity = false;  // area / convex hull area
  double min_convexity = 0.5;
  double max_convexity = 1.0;
  // Minor / major axis of inertia (disc 1, line 0). Off by default: a lidar sees a box's face
  // head-on as a line of cells (ratio ~0.05 after the dilation).
  bool filter_by_inertia = false;
  double min_inertia_ratio = 0.05;
  double max_inertia_ratio = 1.0;
  double min_distance_between_blobs_m = 0.1;  // m: closer centres are one blob
  double max_radius_m = 1.0;                  // m: a larger silhouette is not one obstacle
  // A lidar sees the faces of a compact object turned towards it: their extent along the line of
  // sight is about half their extent across it (disc r vs 2r, a square at any yaw <= 1/2). A blob
  // deeper than max_depth_ratio times its width (both + one cell) is a wall seen at a grazing
  // angle, whose sparse returns flicker between frames, not an obstacle; 0: no test.
  double max_depth_ratio = 1.0;

  std::vector<std::string> validate() const;
};

/// One blob, in the costmap frame.
struct Detection {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // the silhouette's centre
  Eigen::Vector2d centroid_m = Eigen::Vector2d::Zero();  // of its occupied cells
  double radius_m = 0.0;
  double area_m2 = 0.0;  // of the occupied cells
  std::size_t cells = 0;
  // The line of sight: position_m = sensor_m + sight * (front_m + radius_m) + lateral_m, so a
  // user with a better radius (an occluded silhouette is narrower than the object) can re-place it.
  Eigen::Vector2d sensor_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d sight = Eigen::Vector2d::UnitX();  // unit
  double front_m = 0.0;                              // depth of the nearest cell along sight
  double depth_m = 0.0;  // extent of the occupied cells along sight (+ one cell)
  Eigen::Vector2d lateral_m = Eigen::Vector2d::Zero();
};

class BlobDetector {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit BlobDetector(BlobParams params = {});
  ~BlobDetector();
  BlobDetector(BlobDetector&&) noexcept;
  BlobDetector& operator=(BlobDetector&&) noexcept;
  BlobDetector(const BlobDetector&) = delete;
  BlobDetector& operator=(const BlobDetector&) = delete;

  /// Blobs of `foreground` (CV_8U, 255 = foreground, rows = costmap rows) of a window with
  /// `geometry`; `occupied` (CV_8U) gives the cells measured; `sensor_m` is where the scans were
  /// taken from (costmap frame). `out` is reused.
  void detect(const cv::Mat& foreground, const cv::Mat& occupied,
              const costmap::CostmapGeometry& geometry, const Eigen::Vector2d& sensor_m,
              std::vector<Detection>& out);

  const BlobParams& params() const { return params_; }
  /// Blobs the detector's filters kept in the last frame, before the radius check.
  std::size_t lastKeypoints() const { return last_keypoints_; }

 private:
  struct Impl;
  BlobParams params_;
  std::unique_ptr<Impl> impl_;
  std::size_t last_keypoints_ = 0;
};

}  // namespace amr::perception
