#include "perception_harness.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "amr/geometry/angles.hpp"
#include "amr/harness/odom_fusion_stage.hpp"

namespace amr::perception_test {

using geometry::Pose2;

namespace {

Pose2 toPose2(const geometry::Transform3& t) {
  return {t.translation.x(), t.translation.y(), geometry::yawFromQuaternion(t.rotation)};
}

costmap::LayeredCostmapParams windowParams() {
  costmap::LayeredCostmapParams p;
  p.rolling_window = true;  // 6 m x 6 m at 0.05 m, odom axes
  p.track_unknown_space = true;
  return p;
}

costmap::ObstacleLayerParams layerParams() {
  costmap::ObstacleLayerParams p;
  // Marking reaches as far as clearing and covers the window (half diagonal 4.24 m): a cell that
  // is cleared is also marked when something is there, so nothing "appears" at a range limit.
  p.obstacle_max_range_m = 4.5;
  p.raytrace_max_range_m = 4.5;
  p.track_unknown_space = true;
  return p;
}

}  // namespace

perception::ObstacleTrackerParams trackerParams() {
  return {};
}

std::shared_ptr<PerceptionStage> addPerceptionStages(
    harness::Harness& h, const perception::ObstacleTrackerParams& params) {
  // Debugging: AMR_PERCEPTION_WHEEL_ODOM=1 feeds the raw wheel odometry instead (the harness's
  // wheel_odom_tf, see config() in the tests), to compare.
  h.addStage(std::make_shared<harness::OdomFusionStage>(fusion::OdomFusionParams{},
                                                        !wheelOdomRequested()));
  auto stage = std::make_shared<PerceptionStage>(h, params);
  h.addStage(stage);
  return stage;
}

PerceptionStage::PerceptionStage(const harness::Harness& h,
                                 const perception::ObstacleTrackerParams& params)
    : merger([&h] {
        fusion::ScanMergerParams mp;
        for (const auto& l : h.world().robot().lidars)
          mp.lidars.push_back({l.frame_id, l.blocked_sectors_rad});
        return mp;
      }()),
      window(windowParams()),
      obstacles(std::make_shared<costmap::ObstacleLayer>(layerParams())),
      tracker(params) {
  window.addLayer(obstacles);
}

void PerceptionStage::onStep(const harness::StepOutput& step, harness::Harness& h) {
  true_poses_.emplace_back(h.timeNs(), h.world().truth().pose);
  for (const auto& s : step.scans)
    merger.addScan(s);
  if (merger.merge(h.timeNs(), h.tf(), out_) != fusion::MergeStatus::kOk) return;
  // The window shows each return where it was when its ray was cast: from up to one revolution
  // before the merge's stamp (its last ray). Its time is the middle of that span.
  const std::int64_t stamp =
      out_.scan.stamp_ns - static_cast<std::int64_t>(0.5e9 * out_.scan.scan_time_s);
  // The merged scan is in base_footprint at its own stamp (every ray de-skewed to it): it is
  // placed in odom with the pose at that stamp, as amr_obstacle_tracker does with the cloud's
  // stamp; placing it with the pose at the middle time instead shifted everything by the robot's
  // motion over half a revolution (3.6 cm at 0.5 m/s, 0.07 rad turning at 1 rad/s), a shift
  // that changes sign when the robot reverses and comes and goes with each turn.
  const auto odom_end = h.tf().lookup("odom", "base_footprint", tf::TimePoint{out_.scan.stamp_ns});
  const auto odom = h.tf().lookup("odom", "base_footprint", tf::TimePoint{stamp});
  if (!odom.ok() || !odom_end.ok()) return;
  const Pose2 pose_end = toPose2(odom_end->transform);
  const Pose2 pose = toPose2(odom->transform);  // the robot at the window's time (truth, traces)

  const auto t0 = std::chrono::steady_clock::now();
  obs_.clear();
  // The tracker's window shows the latest merged scan only: marks of the obstacle layer persist
  // until a ray clears them, which leaves a moving object's trail in the window.
  if (fresh_window) obstacles->reset();
  costmap::appendScan(out_.scan, pose_end, 0.2, obs_);
  obstacles->addObservation(obs_);
  window.update(pose_end.x, pose_end.y);
  Frame f;
  f.t_ns = stamp;
  f.odom = pose;
  f.tracks = tracker.update(window.costmap(), pose_end, stamp);
  update_time += std::chrono::steady_clock::now() - t0;
  f.all_tracks = tracker.tracks();
  f.detections = tracker.detections();

  // The true robot pose at the stamp (the step at or before it).
  auto it = std::upper_bound(true_poses_.begin(), true_poses_.end(), stamp,
                             [](std::int64_t t, const auto& e) { return t < e.first; });
  const Pose2 truth_robot =
      it == true_poses_.begin() ? true_poses_.front().second : (it - 1)->second;
  f.true_twist = h.world().truth().twist_body;
  f.true_pose = truth_robot;
  const Pose2 map_to_odom = truth_robot * pose.inverse();  // odom = map_to_odom^-1 * map
  const Pose2 odom_from_map = map_to_odom.inverse();
  const double c = std::cos(odom_from_map.yaw);
  const double s = std::sin(odom_from_map.yaw);
  for (const auto& o : h.world().scenario().obstacles) {
    const auto st = simulation::evaluateMotion(o, 1e-9 * static_cast<double>(stamp));
    const Pose2 p = odom_from_map * st.pose;
    f.truth.push_back({o.name,
                       {p.x, p.y},
                       {c * st.velocity_mps.x() - s * st.velocity_mps.y(),
                        s * st.velocity_mps.x() + c * st.velocity_mps.y()},
                       {st.pose.x, st.pose.y}});
  }
  // Debugging: AMR_PERCEPTION_DUMP=<dir> writes the picture of every frame with a moving track.
  if (const char* dump = std::getenv("AMR_PERCEPTION_DUMP"); dump != nullptr) {
    const bool any = std::any_of(f.tracks.begin(), f.tracks.end(),
                                 [](const perception::Track& t) { return t.moving; });
    if (any)
      writeDocImage(window.costmap(), tracker.background().foreground(), f,
                    std::string(dump) + "/" + std::to_string(f.t_ns / 10000000) + ".png");
  }
  frames.push_back(std::move(f));
  if (take_snapshot) {
    take_snapshot = false;
    snapshot_frame = frames.size() - 1;
    snapshot_costmap = window.costmap();
    tracker.background().foreground().copyTo(snapshot_foreground);
  }
}

std::filesystem::path writeScenario(const std::string& name, const std::string& body) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("amr_perception_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::create_directories(dir);
  auto path = dir / (name + ".yaml");
  std::ofstream f(path);
  f << "name: " << name << "\n"
    << "description: perception acceptance case\n"
    << "map: " << AMR_SOURCE_DIR << "/config/maps/cim_lab.yaml\n"
    << "time_limit_s: 120.0\n"
    << "goals:\n  - {x: 27.0, y: 0.0, yaw: 0.0}\n"
    << body;
  return path;
}

void writeDocImage(const costmap::Costmap& costmap, const cv::Mat& foreground, const Frame& frame,
                   const std::string& path) {
  const int k = 3;
  const int w = static_cast<int>(costmap.width());
  const int h = static_cast<int>(costmap.height());
  const int gap = 6;
  cv::Mat img(h * k, 3 * w * k + 2 * gap, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto panel = [&](int i) { return img(cv::Rect(i * (w * k + gap), 0, w * k, h * k)); };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t c = costmap.cost(x, y);
      const cv::Vec3b grey = c == costmap::kNoInformation    ? cv::Vec3b(205, 205, 205)
                             : c >= costmap::kLethalObstacle ? cv::Vec3b(0, 0, 0)
                                                             : cv::Vec3b(254, 254, 254);
      const bool fg = foreground.at<std::uint8_t>(y, x) != 0;
      const cv::Rect cell(x * k, (h - 1 - y) * k, k, k);
      panel(0)(cell).setTo(grey);
      const cv::Vec3b lethal_grey = c == costmap::kLethalObstacle ? cv::Vec3b(150, 150, 150) : grey;
      panel(1)(cell).setTo(fg ? cv::Vec3b(0, 0, 255) : lethal_grey);
      panel(2)(cell).setTo(grey);
    }
  }
  const auto& g = costmap.geometry();
  const auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>((p.x() - g.origin_x_m) / g.resolution_m * k),
                     static_cast<int>((h - (p.y() - g.origin_y_m) / g.resolution_m) * k));
  };
  cv::Mat tracks = panel(2);
  for (const auto& t : frame.truth)
    cv::circle(tracks, px(t.position_m), 4, cv::Scalar(0, 160, 0), cv::FILLED);
  for (const auto& t : frame.tracks) {
    const cv::Scalar colour = t.moving ? cv::Scalar(0, 0, 220) : cv::Scalar(200, 120, 0);
    cv::circle(tracks, px(t.position_m), static_cast<int>(t.radius_m / g.resolution_m * k), colour,
               2);
    cv::arrowedLine(tracks, px(t.position_m), px(t.position_m + t.velocity_mps), colour, 2,
                    cv::LINE_AA, 0, 0.2);
  }
  cv::circle(tracks, px(frame.odom.translation()), 6, cv::Scalar(120, 0, 120), 2);
  for (int i = 0; i < 3; ++i)
    cv::circle(panel(i), px(frame.odom.translation()), 6, cv::Scalar(120, 0, 120), 2);
  cv::imwrite(path, img, {cv::IMWRITE_PNG_COMPRESSION, 9});
}

}  // namespace amr::perception_test
