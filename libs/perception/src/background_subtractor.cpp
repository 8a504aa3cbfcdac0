#include "amr/perception/background_subtractor.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <opencv2/imgproc.hpp>

namespace amr::perception {

namespace {

bool finiteIn(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const auto& e : errors)
    s += (s.empty() ? "" : "; ") + e;
  return s;
}

}  // namespace

std::vector<std::string> BackgroundParams::validate() const {
  std::vector<std::string> e;
  if (occupied_min_cost < 1 || occupied_min_cost > 254)
    e.emplace_back("occupied_min_cost must be in [1, 254]");
  if (!(std::isfinite(fast_time_constant_s) && fast_time_constant_s > 0.0))
    e.emplace_back("fast_time_constant_s must be finite and > 0");
  if (!(std::isfinite(slow_time_constant_s) && slow_time_constant_s > fast_time_constant_s))
    e.emplace_back("slow_time_constant_s must be finite and > fast_time_constant_s");
  if (!finiteIn(min_fast_occupancy, 0.0, 1.0))
    e.emplace_back("min_fast_occupancy must be in [0, 1]");
  if (!finiteIn(max_slow_occupancy, 0.0, 1.0))
    e.emplace_back("max_slow_occupancy must be in [0, 1]");
  if (background_radius_cells < 0 || background_radius_cells > 10)
    e.emplace_back("background_radius_cells must be in [0, 10]");
  if (morph_close_cells < 0 || morph_close_cells > 10)
    e.emplace_back("morph_close_cells must be in [0, 10]");
  if (border_cells < 0) e.emplace_back("border_cells must be >= 0");
  if (!(std::isfinite(max_frame_gap_s) && max_frame_gap_s > 0.0))
    e.emplace_back("max_frame_gap_s must be finite and > 0");
  return e;
}

BackgroundSubtractor::BackgroundSubtractor(BackgroundParams params) : params_(params) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument("BackgroundParams: " + joined(errors));
  if (params_.morph_close_cells > 0) {
    const int k = 2 * params_.morph_close_cells + 1;
    kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
  }
  const int kb = 2 * params_.background_radius_cells + 1;
  background_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {kb, kb});
}

void BackgroundSubtractor::reset() {
  have_ = false;
  last_dt_s_ = 0.0;
}

void BackgroundSubtractor::resample(const costmap::CostmapGeometry& to) {
  // New cell (x, y) lies at old cell (x + dx, y + dy): the exact, fractional offset of the
  // origins. Cells from outside the old window get weight 0 in valid_ and are filled by the caller.
  const double dx = (to.origin_x_m - geometry_.origin_x_m) / to.resolution_m;
  const double dy = (to.origin_y_m - geometry_.origin_y_m) / to.resolution_m;
  const cv::Size size(static_cast<int>(to.width), static_cast<int>(to.height));
  const cv::Matx23d m(1.0, 0.0, dx, 0.0, 1.0, dy);
  // Into warped_, then swapped with the model: warpAffine must not write into its source, and
  // the two buffers take turns (no allocation once the size is set).
  const auto warp = [&](cv::Mat& model) {
    cv::warpAffine(model, warped_, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(0.0));
    std::swap(model, warped_);
  };
  const bool same =
      dx == 0.0 && dy == 0.0 && to.width == geometry_.width && to.height == geometry_.height;
  if (same) {
    valid_.create(size, CV_32F);
    valid_.setTo(1.0);
    return;
  }
  if (ones_.size() != fast_.size() || ones_.type() != CV_32F)
    ones_ = cv::Mat::ones(fast_.size(), CV_32F);
  cv::warpAffine(ones_, valid_, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(0.0));
  warp(fast_);
  warp(slow_);
  warp(known_);
}

FrameStatus BackgroundSubtractor::update(const costmap::Costmap& window, std::int64_t t_ns) {
  const auto& g = window.geometry();
  if (g.width == 0 || g.height == 0 || !g.validate().empty() ||
      window.data().size() != static_cast<std::size_t>(g.width) * g.height)
    return FrameStatus::kInvalid;
  FrameStatus status = FrameStatus::kOk;
  const double dt_s = have_ ? 1e-9 * static_cast<double>(t_ns - last_ns_) : 0.0;
  if (have_ &&
      (dt_s <= 0.0 || dt_s > params_.max_frame_gap_s || g.resolution_m != geometry_.resolution_m)) {
    have_ = false;
    status = FrameStatus::kRestarted;
  }
  const cv::Size size(static_cast<int>(g.width), static_cast<int>(g.height));
  // The costmap's cells as an image: row y, column x (any aspect ratio).
  const cv::Mat costs(size, CV_8U, const_cast<std::uint8_t*>(window.data().data()));
  cv::compare(costs, params_.occupied_min_cost, occupied_, cv::CMP_GE);
  cv::compare(costs, costmap::kNoInformation, scratch_, cv::CMP_EQ);
  occupied_.setTo(0, scratch_);  // 255 (unknown) is not an obstacle
  occupied_.convertTo(occ_f_, CV_32F, 1.0 / 255.0);
  scratch_.convertTo(known_f_, CV_32F, -1.0 / 255.0, 1.0);

  if (!have_) {
    occ_f_.copyTo(fast_);
    occ_f_.copyTo(slow_);
    known_f_.copyTo(known_);
    foreground_.create(size, CV_8U);
    foreground_.setTo(0);
    geometry_ = g;
    have_ = true;
    last_ns_ = t_ns;
    last_dt_s_ = 0.0;
    return status == FrameStatus::kRestarted ? status : FrameStatus::kFirst;
  }

  resample(g);
  geometry_ = g;
  last_ns_ = t_ns;
  last_dt_s_ = dt_s;

  // The resampled models hold weight valid_ of old content (none beyond the old window); the
  // rest is completed with the current frame, so cells entering the window start as background.
  // With unknown_starts_as_background the same holds for cells unknown in the previous frame
  // (known_, resampled): nothing was seen free there, so nothing can have moved in.
  cv::subtract(cv::Scalar(1.0), valid_, outside_);
  cv::multiply(outside_, occ_f_, product_);
  fast_ += product_;
  if (params_.unknown_starts_as_background) {
    cv::subtract(cv::Scalar(1.0), known_, fresh_);
    cv::multiply(fresh_, occ_f_, product_);
    cv::multiply(slow_, known_, slow_);
  }
  slow_ += product_;  // outside x occupied, or fresh x occupied

  const double a_fast = 1.0 - std::exp(-dt_s / params_.fast_time_constant_s);
  const double a_slow = 1.0 - std::exp(-dt_s / params_.slow_time_constant_s);
  cv::addWeighted(fast_, 1.0 - a_fast, occ_f_, a_fast, 0.0, fast_);

  // Foreground: occupied (fast model) where the background (slow model before this frame, with
  // its 8 neighbours) says free.
  cv::dilate(slow_, slow_max_, background_kernel_);
  cv::compare(fast_, params_.min_fast_occupancy, fg_fast_, cv::CMP_GT);
  cv::compare(slow_max_, params_.max_slow_occupancy, bg_free_, cv::CMP_LT);
  cv::bitwise_and(fg_fast_, bg_free_, foreground_);
  cv::bitwise_and(foreground_, occupied_, foreground_);
  if (!kernel_.empty()) cv::morphologyEx(foreground_, foreground_, cv::MORPH_CLOSE, kernel_);
  if (params_.border_cells > 0) {
    const int b = params_.border_cells;
    foreground_.rowRange(0, std::min(b, size.height)).setTo(0);
    foreground_.rowRange(std::max(0, size.height - b), size.height).setTo(0);
    foreground_.colRange(0, std::min(b, size.width)).setTo(0);
    foreground_.colRange(std::max(0, size.width - b), size.width).setTo(0);
  }

  // The background learns only from cells seen in this frame: a cell unknown now (hidden
  // behind another return, in a blocked sector sweeping past while the robot turns, out of this
  // scan's reach) is not evidence of "free", so it keeps its value. Decaying it instead turns a
  // wall hidden for a few seconds into foreground when it is seen again.
  cv::addWeighted(slow_, 1.0 - a_slow, occ_f_, a_slow, 0.0, scratch_);
  cv::compare(known_f_, 0.5, fresh_mask_, cv::CMP_GT);
  scratch_.copyTo(slow_, fresh_mask_);
  // Knowledge: a cell once known stays known (the obstacle layer keeps what it saw).
  cv::max(known_, known_f_, known_);
  cv::threshold(known_, known_, 0.999, 1.0, cv::THRESH_BINARY);
  return status;
}

}  // namespace amr::perception
