#include "slam_acceptance.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "amr/geometry/angles.hpp"
#include "amr/grid/raycast.hpp"

namespace amr::slam_test {

using geometry::Pose2;
using maps::OccupancyGrid;

Pose2 toPose2(const geometry::Transform3& t) {
  return {t.translation.x(), t.translation.y(), geometry::yawFromQuaternion(t.rotation)};
}

SlamStage::SlamStage(const harness::Harness& h, slam::SlamParams slam_params)
    : merger([&h] {
        fusion::ScanMergerParams mp;
        for (const auto& l : h.world().robot().lidars)
          mp.lidars.push_back({l.frame_id, l.blocked_sectors_rad});
        return mp;
      }()),
      slam(slam_params) {
  for (const auto& l : h.world().robot().lidars) {
    const Eigen::Matrix3d r = l.base_to_sensor.rotation();
    LidarGeometry g;
    g.frame = l.frame_id;
    g.mount = {l.base_to_sensor.translation().x(), l.base_to_sensor.translation().y(),
               std::atan2(r(1, 0), r(0, 0))};
    g.blocked = l.blocked_sectors_rad;
    g.angle_increment_rad = h.world().params().lidar.angle_increment_rad;
    g.range_max_m = h.world().params().lidar.range_max_m;
    lidars.push_back(g);
  }
  last_scan_pose_.resize(lidars.size());
  have_last_.assign(lidars.size(), false);
}

void SlamStage::onStep(const harness::StepOutput& step, harness::Harness& h) {
  const Pose2 now = h.world().truth().pose;
  for (const auto& s : step.scans) {
    merger.addScan(s);
    for (std::size_t k = 0; k < lidars.size(); ++k) {
      if (lidars[k].frame != s.frame_id) continue;
      true_scans.push_back({k, have_last_[k] ? last_scan_pose_[k] : now, now});
      last_scan_pose_[k] = now;
      have_last_[k] = true;
    }
  }
  if (!step.odometry.empty()) odom_cov_ = step.odometry.back().pose_covariance_xyyaw;
  fusion::MergeOutput out;
  if (merger.merge(h.timeNs(), h.tf(), out) != fusion::MergeStatus::kOk) return;
  const auto odom = h.tf().lookup("odom", "base_footprint", tf::TimePoint{out.scan.stamp_ns});
  if (!odom.ok()) return;
  Eigen::Matrix3d cov;
  for (int i = 0; i < 9; ++i)
    cov(i / 3, i % 3) = odom_cov_[static_cast<std::size_t>(i)];
  returns_.clear();
  for (const auto& p : out.points)
    returns_.emplace_back(p.x, p.y);
  const auto r = slam.addScan(out.scan, returns_, toPose2(odom->transform), cov, out.scan.stamp_ns);
  if (r.status == slam::UpdateStatus::kMatched) ++matched;
  if (r.status == slam::UpdateStatus::kOdometryOnly) ++odometry_only;
  estimate.push_back(r.pose);
  truth.push_back(now);
}

OccupancyGrid truthWithObstacles(const harness::Harness& h) {
  OccupancyGrid g = h.world().map();
  for (const auto& o : h.world().obstacles()) {
    for (std::uint32_t y = 0; y < g.height; ++y) {
      for (std::uint32_t x = 0; x < g.width; ++x) {
        const auto c = g.cellToWorld(x, y);
        const double dx = c.x - o.pose.x;
        const double dy = c.y - o.pose.y;
        bool inside = false;
        if (o.shape.kind == simulation::ShapeKind::kBox) {
          const double lx = std::cos(o.pose.yaw) * dx + std::sin(o.pose.yaw) * dy;
          const double ly = -std::sin(o.pose.yaw) * dx + std::cos(o.pose.yaw) * dy;
          inside = std::abs(lx) <= 0.5 * o.shape.size_x_m && std::abs(ly) <= 0.5 * o.shape.size_y_m;
        } else {
          inside = std::hypot(dx, dy) <= o.shape.radius_m;
        }
        if (inside) g.at(x, y) = OccupancyGrid::kOccupied;
      }
    }
  }
  return g;
}

std::vector<std::uint8_t> visibleOccupied(const OccupancyGrid& truth,
                                          const std::vector<LidarGeometry>& lidars,
                                          const std::vector<TrueScan>& scans) {
  grid::GridGeometry tg;
  tg.resolution_m = truth.resolution_m;
  tg.origin_x_m = truth.origin.x;
  tg.origin_y_m = truth.origin.y;
  tg.size = {truth.width, truth.height};
  const auto occupied = [&](const grid::Cell& c) {
    return truth.at(static_cast<std::uint32_t>(c.x), static_cast<std::uint32_t>(c.y)) >= 50;
  };
  std::vector<std::uint8_t> seen(truth.data.size(), 0);
  for (const TrueScan& s : scans) {
    const LidarGeometry& l = lidars[s.lidar];
    const auto beams = static_cast<std::size_t>(std::llround(2.0 * kPi / l.angle_increment_rad));
    const double dyaw = geometry::angleDifference(s.end.yaw, s.start.yaw);
    for (std::size_t i = 0; i < beams; ++i) {
      const double a = -kPi + static_cast<double>(i) * l.angle_increment_rad;
      const double wrapped = geometry::normalizeAngle(a);
      const bool blocked = std::any_of(l.blocked.begin(), l.blocked.end(), [&](const auto& b) {
        return (a >= b.first && a <= b.second) || (wrapped >= b.first && wrapped <= b.second);
      });
      if (blocked) continue;
      const double f = static_cast<double>(i) / static_cast<double>(beams);
      const Pose2 base{s.start.x + f * (s.end.x - s.start.x), s.start.y + f * (s.end.y - s.start.y),
                       s.start.yaw + f * dyaw};
      const Pose2 sensor = base * l.mount;
      const double yaw = sensor.yaw + a;
      const auto hit = grid::firstHitRay(tg, {sensor.x, sensor.y}, {std::cos(yaw), std::sin(yaw)},
                                         l.range_max_m, occupied);
      if (hit)
        seen[truth.index(static_cast<std::uint32_t>(hit->cell.x),
                         static_cast<std::uint32_t>(hit->cell.y))] = 1;
    }
  }
  return seen;
}

bool occupiedNear(const OccupancyGrid& g, double wx, double wy, int cells) {
  const auto c = g.worldToCell(wx, wy);
  if (!c) return false;
  for (int dy = -cells; dy <= cells; ++dy) {
    for (int dx = -cells; dx <= cells; ++dx) {
      const std::int64_t x = static_cast<std::int64_t>(c->x) + dx;
      const std::int64_t y = static_cast<std::int64_t>(c->y) + dy;
      if (g.inBounds(x, y) && g.at(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)) ==
                                  OccupancyGrid::kOccupied)
        return true;
    }
  }
  return false;
}

MapFigures compareMaps(const OccupancyGrid& truth, const std::vector<std::uint8_t>& visible,
                       const OccupancyGrid& mapped) {
  MapFigures f;
  for (std::uint32_t y = 0; y < truth.height; ++y) {
    for (std::uint32_t x = 0; x < truth.width; ++x) {
      if (truth.at(x, y) == OccupancyGrid::kOccupied) ++f.true_occupied;
      if (visible[truth.index(x, y)] == 0) continue;
      ++f.visible;
      const auto wc = truth.cellToWorld(x, y);
      if (occupiedNear(mapped, wc.x, wc.y, 1)) ++f.visible_found;
    }
  }
  for (std::uint32_t y = 0; y < mapped.height; ++y) {
    for (std::uint32_t x = 0; x < mapped.width; ++x) {
      if (mapped.at(x, y) != OccupancyGrid::kOccupied) continue;
      ++f.mapped_occupied;
      const auto wc = mapped.cellToWorld(x, y);
      if (!occupiedNear(truth, wc.x, wc.y, 2)) ++f.mapped_far;
    }
  }
  return f;
}

namespace {
std::uint8_t grey(std::int8_t v) {
  return v == OccupancyGrid::kOccupied ? 0 : v == OccupancyGrid::kFree ? 254 : 205;
}
}  // namespace

void writeDocImage(const OccupancyGrid& truth, const OccupancyGrid& mapped,
                   const std::vector<Pose2>& truth_poses, const std::vector<Pose2>& estimate,
                   const std::string& path) {
  const int w = static_cast<int>(truth.width);
  const int h = static_cast<int>(truth.height);
  const int gap = 10;
  cv::Mat img(2 * h + gap, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t t =
          grey(truth.at(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)));
      img.at<cv::Vec3b>(h - 1 - y, x) = {t, t, t};
      const auto wc = truth.cellToWorld(x, y);
      const auto mc = mapped.worldToCell(wc.x, wc.y);
      const std::uint8_t m = mc ? grey(mapped.at(mc->x, mc->y)) : 205;
      img.at<cv::Vec3b>(2 * h + gap - 1 - y, x) = {m, m, m};
    }
  }
  const auto draw = [&](const std::vector<Pose2>& poses, const cv::Vec3b& colour) {
    for (const auto& p : poses) {
      const auto c = truth.worldToCell(p.x, p.y);
      if (c)
        img.at<cv::Vec3b>(2 * h + gap - 1 - static_cast<int>(c->y), static_cast<int>(c->x)) =
            colour;
    }
  };
  draw(truth_poses, {0, 170, 0});
  draw(estimate, {0, 0, 220});
  cv::imwrite(path, img, {cv::IMWRITE_PNG_COMPRESSION, 9});
}

}  // namespace amr::slam_test
