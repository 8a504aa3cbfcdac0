#include "amr/report/draw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace amr::report {

namespace {

cv::Scalar scalar(const cv::Vec3b& c) {
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

// a at f = 0, b at f = 1.
cv::Scalar blend(const cv::Vec3b& a, const cv::Vec3b& b, double f) {
  const auto mix = [&](int i) { return (1.0 - f) * a[i] + f * b[i]; };
  return {mix(0), mix(1), mix(2)};
}

struct Extent {
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();
  void add(double x, double y) {
    min_x = std::min(min_x, x);
    min_y = std::min(min_y, y);
    max_x = std::max(max_x, x);
    max_y = std::max(max_y, y);
  }
  bool valid() const { return min_x <= max_x && min_y <= max_y; }
};

void drawPolyline(cv::Mat& img, const PictureFrame& f, const std::vector<Eigen::Vector2d>& pts,
                  const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> px;
  px.reserve(pts.size());
  for (const auto& p : pts)
    px.push_back(f.toPixel(p.x(), p.y()));
  if (px.size() >= 2) cv::polylines(img, px, false, colour, thickness, cv::LINE_8);
}

std::vector<cv::Point> footprintPixels(const PictureFrame& f,
                                       const std::vector<Eigen::Vector2d>& footprint,
                                       const TimedPose& pose) {
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  std::vector<cv::Point> px;
  px.reserve(footprint.size());
  for (const auto& p : footprint)
    px.push_back(f.toPixel(pose.x_m + c * p.x() - s * p.y(), pose.y_m + s * p.x() + c * p.y()));
  return px;
}

void drawObstacleOutline(cv::Mat& img, const PictureFrame& f, const ObstacleState& o,
                         const cv::Scalar& colour) {
  if (o.shape == ObstacleShape::kCircle) {
    const int r = std::max(1, static_cast<int>(std::lround(0.5 * o.size_x_m * f.pixelsPerMetre())));
    cv::circle(img, f.toPixel(o.x_m, o.y_m), r, colour, 2, cv::LINE_8);
    return;
  }
  const double c = std::cos(o.yaw_rad);
  const double s = std::sin(o.yaw_rad);
  const double hx = 0.5 * o.size_x_m;
  const double hy = 0.5 * o.size_y_m;
  std::vector<cv::Point> px;
  for (const auto& [x, y] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}})
    px.push_back(f.toPixel(o.x_m + c * x - s * y, o.y_m + s * x + c * y));
  cv::polylines(img, px, true, colour, 2, cv::LINE_8);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, const cv::Scalar& colour) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
}

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

std::vector<std::string> DrawParams::validate() const {
  std::vector<std::string> errors;
  if (pixels_per_cell < 1 || pixels_per_cell > 16)
    errors.emplace_back("pixels_per_cell must be in [1, 16]");
  if (!(margin_m >= 0.0 && margin_m <= 100.0)) errors.emplace_back("margin_m must be in [0, 100]");
  return errors;
}

PictureFrame::PictureFrame(const RunRecord& run, const DrawParams& params) {
  Extent e;
  double resolution_m = 0.05;
  if (run.map && run.map->width > 0 && run.map->height > 0) {
    const auto& m = *run.map;
    resolution_m = m.resolution_m;
    e.add(m.origin.x, m.origin.y);
    e.add(m.origin.x + m.width * m.resolution_m, m.origin.y + m.height * m.resolution_m);
  } else {
    for (const auto& p : run.truth)
      e.add(p.x_m, p.y_m);
    for (const auto& plan : run.plans)
      for (const auto& p : plan.points)
        e.add(p.x(), p.y());
    for (const auto& snap : run.obstacles)
      for (const auto& o : snap.obstacles)
        e.add(o.x_m, o.y_m);
    if (!e.valid()) e.add(0.0, 0.0);
    e.add(e.min_x - 1.0, e.min_y - 1.0);
    e.add(e.max_x + 1.0, e.max_y + 1.0);
  }
  px_per_m_ = params.pixels_per_cell / resolution_m;
  min_x_m_ = e.min_x - params.margin_m;
  max_y_m_ = e.max_y + params.margin_m;
  size_ =
      cv::Size(static_cast<int>(std::ceil((e.max_x - e.min_x + 2 * params.margin_m) * px_per_m_)),
               static_cast<int>(std::ceil((e.max_y - e.min_y + 2 * params.margin_m) * px_per_m_)));
}

cv::Point PictureFrame::toPixel(double x_m, double y_m) const {
  return {static_cast<int>(std::floor((x_m - min_x_m_) * px_per_m_)),
          static_cast<int>(std::floor((max_y_m_ - y_m) * px_per_m_))};
}

cv::Mat drawRun(const RunRecord& run, const RunSummary& summary,
                const std::vector<Eigen::Vector2d>& footprint, const DrawParams& params) {
  const PictureFrame f(run, params);
  cv::Mat img(f.size(), CV_8UC3, scalar(colour::kUnknown));
  if (run.map && run.map->width > 0) {
    const auto& m = *run.map;
    const int k = params.pixels_per_cell;
    for (std::uint32_t y = 0; y < m.height; ++y) {
      for (std::uint32_t x = 0; x < m.width; ++x) {
        const std::int8_t v = m.data[m.index(x, y)];
        const cv::Vec3b c =
            v < 0 ? colour::kUnknown : (v >= 65 ? colour::kOccupied : colour::kFree);
        // Cell (x, y) spans [origin + x res, origin + (x + 1) res); the picture's top is max y.
        const cv::Point top_left =
            f.toPixel(m.origin.x + x * m.resolution_m, m.origin.y + (y + 1) * m.resolution_m);
        cv::rectangle(img, cv::Rect(top_left.x, top_left.y, k, k), scalar(c), cv::FILLED);
      }
    }
  }
  // Plans (empty ones are none): the oldest dark, the newest light, drawn oldest first so the
  // newest is on top, then the first again above its replans.
  std::vector<const PlanSnapshot*> plans;
  for (const auto& plan : run.plans)
    if (!plan.points.empty()) plans.push_back(&plan);
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const double frac = plans.size() > 1 ? static_cast<double>(i) / (plans.size() - 1) : 0.0;
    drawPolyline(img, f, plans[i]->points, blend(colour::kFirstPlan, colour::kLastReplan, frac),
                 i == 0 ? 2 : 1);
  }
  if (!plans.empty()) drawPolyline(img, f, plans.front()->points, scalar(colour::kFirstPlan), 2);
  // The obstacles' true paths.
  std::map<std::string, std::vector<Eigen::Vector2d>> obstacle_paths;
  for (const auto& snap : run.obstacles)
    for (const auto& o : snap.obstacles)
      obstacle_paths[o.name].emplace_back(o.x_m, o.y_m);
  for (const auto& [name, path] : obstacle_paths)
    drawPolyline(img, f, path, scalar(colour::kObstacleTruth), 1);
  if (!run.obstacles.empty())  // where they were last (static ones have no path to show)
    for (const auto& o : run.obstacles.back().obstacles)
      drawObstacleOutline(img, f, o, scalar(colour::kObstacleTruth));
  // Tracks over time: older ones paler.
  if (!run.tracks.empty()) {
    const double t0 = run.tracks.front().t_s;
    const double t1 = std::max(t0 + 1e-9, run.tracks.back().t_s);
    for (const auto& t : run.tracks) {
      if (!t.moving) continue;
      const double frac = std::clamp((t.t_s - t0) / (t1 - t0), 0.0, 1.0);
      cv::circle(img, f.toPixel(t.x_m, t.y_m), 2, blend(colour::kOldTrack, colour::kTrack, frac),
                 cv::FILLED, cv::LINE_8);
    }
  }
  // The true trajectory.
  std::vector<Eigen::Vector2d> trajectory;
  trajectory.reserve(run.truth.size());
  for (const auto& p : run.truth)
    trajectory.emplace_back(p.x_m, p.y_m);
  drawPolyline(img, f, trajectory, scalar(colour::kTrajectory), 2);
  if (!run.truth.empty()) {
    const auto& start = run.truth.front();
    cv::circle(img, f.toPixel(start.x_m, start.y_m), 5, scalar(colour::kTrajectory), 2, cv::LINE_8);
  }
  if (run.goal) {
    const cv::Point g = f.toPixel(run.goal->x(), run.goal->y());
    cv::drawMarker(img, g, scalar(colour::kTrajectory), cv::MARKER_STAR, 14, 2);
  }
  for (const auto& c : run.collisions)
    cv::drawMarker(img, f.toPixel(c.x_m, c.y_m), scalar(colour::kObstacleTruth),
                   cv::MARKER_TILTED_CROSS, 14, 3);
  // The closest approach.
  const ClosestApproach& ca = summary.closest;
  if (std::isfinite(ca.clearance_m)) {
    const auto robot_px = footprintPixels(f, footprint, ca.robot);
    if (robot_px.size() >= 3) cv::polylines(img, robot_px, true, scalar(colour::kClosest), 2);
    drawObstacleOutline(img, f, ca.obstacle, scalar(colour::kClosest));
    const cv::Point a = f.toPixel(ca.robot.x_m, ca.robot.y_m);
    const cv::Point b = f.toPixel(ca.obstacle.x_m, ca.obstacle.y_m);
    cv::line(img, a, b, scalar(colour::kClosest), 1, cv::LINE_8);
    text(img, "closest " + fixed(ca.clearance_m, 2) + " m",
         {std::min(a.x, b.x), std::min(a.y, b.y) - 24}, scalar(colour::kClosest));
  }
  // Legend and the headline figures.
  int y = 20;
  const auto line = [&](const std::string& s, const cv::Vec3b& c) {
    text(img, s, {10, y}, scalar(c));
    y += 18;
  };
  std::string headline =
      (summary.outcome.empty() ? std::string("no navigator status") : summary.outcome) + "  " +
      fixed(summary.time_s, 1) + " s, driven " + fixed(summary.path_length_m, 1) + " m, " +
      std::to_string(summary.collisions) + " collisions, " + std::to_string(summary.replans) +
      " replans";
  if (summary.cpu_percent) headline += ", CPU " + fixed(*summary.cpu_percent, 1) + " % of one core";
  line(headline, cv::Vec3b{0, 0, 0});
  line("plan (first dark, replans lighter)", colour::kFirstPlan);
  line("true trajectory", colour::kTrajectory);
  line("obstacle (truth)", colour::kObstacleTruth);
  line("tracked obstacle over time", colour::kTrack);
  line("closest approach", colour::kClosest);
  return img;
}

bool writePng(const std::string& path, const cv::Mat& image, std::string* error) {
  try {
    if (cv::imwrite(path, image)) return true;
    if (error != nullptr) *error = "OpenCV could not write '" + path + "'";
  } catch (const cv::Exception& e) {
    if (error != nullptr) *error = "OpenCV could not write '" + path + "': " + e.what();
  }
  return false;
}

}  // namespace amr::report
