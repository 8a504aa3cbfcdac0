#pragma once

// Background subtraction over the local costmap window (docs/perception.md, Moving obstacles).
// Two running averages of each cell's occupancy, fast and slow (costmap_converter's band-pass,
// with time constants in seconds applied with the measured time between frames). Before each
// frame both models are resampled into the window's new origin with the exact, fractional offset
// (bilinear), so a window that moves by a fraction of a cell never turns static structure into
// foreground. A cell is foreground when it is occupied now and the slow model of it and of its 8
// neighbours says "free" (the neighbours absorb one cell of edge jitter and odometry drift).

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "amr/costmap/costmap.hpp"

namespace amr::perception {

struct BackgroundParams {
  // A cell is occupied when its cost is at least this (254: lethal only; inflated costs are not
  // obstacles), and unknown when it is 255.
  int occupied_min_cost = 254;
  double fast_time_constant_s = 0.05;  // s; the fast model: the current frame, one-frame dropouts
  double slow_time_constant_s = 4.0;   // s; the background: what has been there for seconds
  double min_fast_occupancy = 0.5;     // 0..1: the fast model above this ...
  double max_slow_occupancy = 0.4;     // 0..1: ... and the slow model (3x3 max) below this
  // A cell that was unknown (255) or outside the window in the previous frame starts as
  // background with its current value (it was never seen free, so nothing moved into it).
  bool unknown_starts_as_background = true;
  // The background's neighbourhood (radius, cells): a cell is foreground only when the slow
  // model of every cell within this radius says free. It absorbs edge jitter and the drift of
  // static structure in odom (the odometry's error: a few cm/s, i.e. a cell or two per
  // slow_time_constant_s); a moving object leaves it within a fraction of a second.
  int background_radius_cells = 1;
  int morph_close_cells = 1;  // closing (radius, cells) joining fragments of one outline; 0: none
  int border_cells = 0;       // cells along the window's edge never foreground
  double max_frame_gap_s = 1.0;  // s; a longer gap (or time going back) restarts the models

  std::vector<std::string> validate() const;
};

enum class FrameStatus {
  kOk,
  kFirst,      // the first frame (or after a restart): models initialised, no foreground
  kRestarted,  // time went back, the gap was too long or the resolution changed: restarted
  kInvalid,    // empty window or non-finite geometry: ignored
};

class BackgroundSubtractor {
 public:
  /// Throws std::invalid_argument when params.validate() reports errors (configuration).
  explicit BackgroundSubtractor(BackgroundParams params = {});

  /// One frame at t_ns (the costmap's time). Resamples the models into the window's geometry,
  /// updates them with dt = t - previous t and computes the foreground mask.
  FrameStatus update(const costmap::Costmap& window, std::int64_t t_ns);
  void reset();

  /// The images below are the subtractor's buffers, overwritten by the next update (copy with
  /// clone() to keep one).
  /// CV_8U, 255 foreground (after the closing), row y = costmap row y (origin at row 0).
  const cv::Mat& foreground() const { return foreground_; }
  /// CV_8U 0/255: the cells occupied in the last frame.
  const cv::Mat& occupied() const { return occupied_; }
  /// CV_32F 0..1 models, in the last window's cells.
  const cv::Mat& fastModel() const { return fast_; }
  const cv::Mat& slowModel() const { return slow_; }
  const costmap::CostmapGeometry& geometry() const { return geometry_; }
  const BackgroundParams& params() const { return params_; }
  /// Time between the last two frames (0 for a first frame).
  double lastDtS() const { return last_dt_s_; }

 private:
  void resample(const costmap::CostmapGeometry& to);

  BackgroundParams params_;
  bool have_ = false;
  std::int64_t last_ns_ = 0;
  double last_dt_s_ = 0.0;
  costmap::CostmapGeometry geometry_;
  cv::Mat occ_f_;    // current occupancy, CV_32F 0/1
  cv::Mat known_f_;  // current knowledge (not 255), CV_32F 0/1
  cv::Mat fast_;
  cv::Mat slow_;
  cv::Mat known_;  // knowledge of the previous frame, resampled
  cv::Mat valid_;  // scratch: 1 where the resampled models come from inside the old window
  cv::Mat scratch_;
  cv::Mat slow_max_;
  cv::Mat fresh_mask_;  // scratch: cells known in this frame
  // Scratch images kept between frames: a window of 240 x 240 floats is 230 kB, so a fresh
  // temporary per operation cost an mmap and its page faults each time (a third of a 12 m
  // window's frame).
  cv::Mat outside_;
  cv::Mat fresh_;
  cv::Mat product_;
  cv::Mat fg_fast_;
  cv::Mat bg_free_;
  cv::Mat ones_;
  cv::Mat warped_;
  cv::Mat occupied_;
  cv::Mat foreground_;
  cv::Mat kernel_;
  cv::Mat background_kernel_;
};

}  // namespace amr::perception
