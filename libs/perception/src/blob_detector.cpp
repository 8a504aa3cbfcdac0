#include "amr/perception/blob_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace amr::perception {

namespace {

// SimpleBlobDetector keeps min <= value < max; our bounds are inclusive, and 1 means "no upper
// bound" (a disc has inertia ratio and convexity 1).
float upper(double max) {
  return max >= 1.0 ? std::numeric_limits<float>::max()
                    : std::nextafter(static_cast<float>(max), 2.0F);
}

bool ratioOk(double lo, double hi) {
  return std::isfinite(lo) && std::isfinite(hi) && lo >= 0.0 && hi <= 1.0 && lo <= hi;
}

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const auto& e : errors)
    s += (s.empty() ? "" : "; ") + e;
  return s;
}

}  // namespace

std::vector<std::string> BlobParams::validate() const {
  std::vector<std::string> e;
  if (dilate_cells < 0 || dilate_cells > 10) e.emplace_back("dilate_cells must be in [0, 10]");
  if (!(std::isfinite(min_area_m2) && std::isfinite(max_area_m2) && min_area_m2 >= 0.0 &&
        min_area_m2 < max_area_m2))
    e.emplace_back("min_area_m2 / max_area_m2 must be finite with 0 <= min < max");
  if (!ratioOk(min_circularity, max_circularity))
    e.emplace_back("min_circularity / max_circularity must be in [0, 1] with min <= max");
  if (!ratioOk(min_convexity, max_convexity))
    e.emplace_back("min_convexity / max_convexity must be in [0, 1] with min <= max");
  if (!ratioOk(min_inertia_ratio, max_inertia_ratio))
    e.emplace_back("min_inertia_ratio / max_inertia_ratio must be in [0, 1] with min <= max");
  if (!(std::isfinite(min_distance_between_blobs_m) && min_distance_between_blobs_m >= 0.0))
    e.emplace_back("min_distance_between_blobs_m must be finite and >= 0");
  if (!(std::isfinite(max_radius_m) && max_radius_m > 0.0))
    e.emplace_back("max_radius_m must be finite and > 0");
  if (!(std::isfinite(max_depth_ratio) && max_depth_ratio >= 0.0))
    e.emplace_back("max_depth_ratio must be finite and >= 0");
  return e;
}

struct BlobDetector::Impl {
  cv::Ptr<cv::SimpleBlobDetector> detector;
  double resolution_m = 0.0;
  cv::Mat kernel;
  cv::Mat dilated;
  cv::Mat labels;
  std::vector<cv::KeyPoint> keypoints;
  std::vector<int> label_of;  // per keypoint
};

BlobDetector::BlobDetector(BlobParams params) : params_(params), impl_(std::make_unique<Impl>()) {
  const auto errors = params_.validate();
  if (!errors.empty()) throw std::invalid_argument("BlobParams: " + joined(errors));
  if (params_.dilate_cells > 0) {
    const int k = 2 * params_.dilate_cells + 1;
    impl_->kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
  }
}

BlobDetector::~BlobDetector() = default;
BlobDetector::BlobDetector(BlobDetector&&) noexcept = default;
BlobDetector& BlobDetector::operator=(BlobDetector&&) noexcept = default;

void BlobDetector::detect(const cv::Mat& foreground, const cv::Mat& occupied,
                          const costmap::CostmapGeometry& geometry, const Eigen::Vector2d& sensor_m,
                          std::vector<Detection>& out) {
  out.clear();
  last_keypoints_ = 0;
  if (foreground.empty() || cv::countNonZero(foreground) == 0) return;
  const double res = geometry.resolution_m;
  Impl& d = *impl_;
  if (!d.detector || d.resolution_m != res) {
    // Areas and distances are in m^2 and m; the detector counts pixels (cells).
    cv::SimpleBlobDetector::Params p;
    p.minThreshold = 127.0F;  // one binary threshold: the mask is 0 / 255
    p.maxThreshold = 255.0F;
    p.thresholdStep = 200.0F;
    p.minRepeatability = 1;
    // No colour test: the mask is binary, and the centre of an L-shaped or curved outline lies
    // outside it (SimpleBlobDetector's colour test reads the centre pixel).
    p.filterByColor = false;
    p.minDistBetweenBlobs = static_cast<float>(params_.min_distance_between_blobs_m / res);
    p.filterByArea = params_.filter_by_area;
    p.minArea = static_cast<float>(params_.min_area_m2 / (res * res));
    p.maxArea = std::nextafter(static_cast<float>(params_.max_area_m2 / (res * res)),
                               std::numeric_limits<float>::max());
    p.filterByCircularity = params_.filter_by_circularity;
    p.minCircularity = static_cast<float>(params_.min_circularity);
    p.maxCircularity = upper(params_.max_circularity);
    p.filterByConvexity = params_.filter_by_convexity;
    p.minConvexity = static_cast<float>(params_.min_convexity);
    p.maxConvexity = upper(params_.max_convexity);
    p.filterByInertia = params_.filter_by_inertia;
    p.minInertiaRatio = static_cast<float>(params_.min_inertia_ratio);
    p.maxInertiaRatio = upper(params_.max_inertia_ratio);
    d.detector = cv::SimpleBlobDetector::create(p);
    d.resolution_m = res;
  }
  const cv::Mat* mask = &foreground;
  if (!d.kernel.empty()) {
    cv::dilate(foreground, d.dilated, d.kernel);
    mask = &d.dilated;
  }
  d.keypoints.clear();
  d.detector->detect(*mask, d.keypoints);
  last_keypoints_ = d.keypoints.size();
  if (d.keypoints.empty()) return;

  // The region of each kept blob: its connected component of the (dilated) mask.
  const int n_labels = cv::connectedComponents(*mask, d.labels, 8, CV_32S);
  d.label_of.assign(d.keypoints.size(), 0);
  for (std::size_t k = 0; k < d.keypoints.size(); ++k) {
    const cv::Point2f c = d.keypoints[k].pt;
    const int r = std::max(1, static_cast<int>(std::ceil(d.keypoints[k].size / 2.0F)));
    // The centre of an L-shaped outline may fall outside it: the nearest labelled cell.
    double best = std::numeric_limits<double>::infinity();
    for (int y = std::max(0, static_cast<int>(c.y) - r);
         y <= std::min(d.labels.rows - 1, static_cast<int>(c.y) + r); ++y) {
      for (int x = std::max(0, static_cast<int>(c.x) - r);
           x <= std::min(d.labels.cols - 1, static_cast<int>(c.x) + r); ++x) {
        const int l = d.labels.at<int>(y, x);
        if (l == 0) continue;
        const double dd = (x - c.x) * (x - c.x) + (y - c.y) * (y - c.y);
        if (dd < best) {
          best = dd;
          d.label_of[k] = l;
        }
      }
    }
  }

  // Per label: the occupied cells, seen from the sensor.
  struct Acc {
    std::size_t cells = 0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  };
  std::vector<Acc> acc(static_cast<std::size_t>(n_labels));
  const auto centre = [&](int x, int y) {
    return Eigen::Vector2d(geometry.origin_x_m + (x + 0.5) * res,
                           geometry.origin_y_m + (y + 0.5) * res);
  };
  for (int y = 0; y < d.labels.rows; ++y) {
    const int* lrow = d.labels.ptr<int>(y);
    const std::uint8_t* orow = occupied.ptr<std::uint8_t>(y);
    for (int x = 0; x < d.labels.cols; ++x) {
      if (lrow[x] == 0 || orow[x] == 0) continue;
      Acc& a = acc[static_cast<std::size_t>(lrow[x])];
      ++a.cells;
      a.sum += centre(x, y);
    }
  }
  for (std::size_t k = 0; k < d.keypoints.size(); ++k) {
    const int l = d.label_of[k];
    if (l == 0) continue;
    if (std::any_of(d.label_of.begin(), d.label_of.begin() + static_cast<std::ptrdiff_t>(k),
                    [l](int o) { return o == l; }))
      continue;  // two keypoints in one region: one detection
    const Acc& a = acc[static_cast<std::size_t>(l)];
    if (a.cells == 0) continue;
    Detection det;
    det.cells = a.cells;
    det.area_m2 = static_cast<double>(a.cells) * res * res;
    det.centroid_m = a.sum / static_cast<double>(a.cells);
    Eigen::Vector2d u = det.centroid_m - sensor_m;
    if (u.norm() < 1e-6) u = Eigen::Vector2d::UnitX();
    u.normalize();
    const Eigen::Vector2d v(-u.y(), u.x());
    double front = std::numeric_limits<double>::infinity();
    double back = -std::numeric_limits<double>::infinity();
    double lat_min = std::numeric_limits<double>::infinity();
    double lat_max = -std::numeric_limits<double>::infinity();
    for (int y = 0; y < d.labels.rows; ++y) {
      const int* lrow = d.labels.ptr<int>(y);
      const std::uint8_t* orow = occupied.ptr<std::uint8_t>(y);
      for (int x = 0; x < d.labels.cols; ++x) {
        if (lrow[x] != l || orow[x] == 0) continue;
        const Eigen::Vector2d p = centre(x, y) - sensor_m;
        front = std::min(front, u.dot(p));
        back = std::max(back, u.dot(p));
        lat_min = std::min(lat_min, v.dot(p));
        lat_max = std::max(lat_max, v.dot(p));
      }
    }
    // The extreme returns lie inside their cells: the silhouette spans one cell more.
    det.radius_m = 0.5 * (lat_max - lat_min + res);
    if (det.radius_m > params_.max_radius_m) continue;
    det.depth_m = back - front + res;
    if (params_.max_depth_ratio > 0.0 && det.depth_m > params_.max_depth_ratio * 2.0 * det.radius_m)
      continue;
    det.sensor_m = sensor_m;
    det.sight = u;
    det.front_m = front;
    det.lateral_m = v * (0.5 * (lat_min + lat_max));
    det.position_m = sensor_m + u * (front + det.radius_m) + det.lateral_m;
    out.push_back(det);
  }
}

}  // namespace amr::perception
