// The picture of a run (libs/report/README.md): the map, each plan (the first
// dark blue, later replans lighter), the true trajectory (green), the obstacles' true paths and
// last outlines (red), the tracks over time (orange, darker when newer), collisions (red crosses)
// and the closest approach (magenta: robot footprint, obstacle, the line between, the clearance as
// text).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "amr/report/run_report.hpp"

namespace amr::report {

struct DrawParams {
  int pixels_per_cell = 2;  // map cells to pixels
  double margin_m = 0.0;    // drawn area beyond the map (or the run's extent without a map)
  std::vector<std::string> validate() const;
};

// Colours (BGR) the picture uses, for readers and tests.
namespace colour {
inline const cv::Vec3b kFree{255, 255, 255};
inline const cv::Vec3b kOccupied{0, 0, 0};
inline const cv::Vec3b kUnknown{205, 205, 205};
inline const cv::Vec3b kFirstPlan{160, 60, 0};
inline const cv::Vec3b kLastReplan{250, 210, 170};
inline const cv::Vec3b kTrajectory{0, 160, 0};
inline const cv::Vec3b kObstacleTruth{0, 0, 220};
inline const cv::Vec3b kTrack{0, 140, 255};       // the newest track point
inline const cv::Vec3b kOldTrack{200, 225, 255};  // the oldest
inline const cv::Vec3b kClosest{200, 0, 200};
}  // namespace colour

// Map frame to picture: x right, y up; without a map the run's extent (truth, plans, obstacles).
class PictureFrame {
 public:
  PictureFrame(const RunRecord& run, const DrawParams& params);
  cv::Point toPixel(double x_m, double y_m) const;
  cv::Size size() const { return size_; }
  double pixelsPerMetre() const { return px_per_m_; }

 private:
  double min_x_m_ = 0.0;
  double max_y_m_ = 0.0;
  double px_per_m_ = 1.0;
  cv::Size size_;
};

// BGR picture of the run. footprint: as for summarize().
cv::Mat drawRun(const RunRecord& run, const RunSummary& summary,
                const std::vector<Eigen::Vector2d>& footprint, const DrawParams& params = {});

// Writes a PNG; false (and the reason in *error) when OpenCV cannot.
bool writePng(const std::string& path, const cv::Mat& image, std::string* error);

}  // namespace amr::report
