// amr_bench_slam: one SLAM update as amr_mapping runs it per fused /scan: the 360-bin scan of
// both lidars merged into base_footprint (simulated cim_lab corridor), matched on the map built
// over 10 s of driving, fused with the odometry. First argument 1: also integrates the scan
// into the map (every update, as when the robot keeps moving past min_travel_m), 0: matches
// only. Second argument 1: with the merge's returns (/scan_points, what the acceptance tests
// use), 0: the 360 bins alone.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "amr/fusion/scan_merger.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/harness/harness.hpp"
#include "amr/robot_model/blocked_sectors.hpp"
#include "amr/slam/slam.hpp"

namespace {

struct Recorded {
  std::vector<amr::geometry::LaserScanData> scans;    // merged, base_footprint
  std::vector<std::vector<Eigen::Vector2d>> returns;  // the merges' points, base_footprint
  std::vector<amr::geometry::Pose2> odom;
  amr::geometry::Pose2 start;
};

Recorded& recorded() {
  static Recorded rec = [] {
    Recorded r;
    amr::harness::HarnessConfig c;
    c.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/corridor_static.yaml";
    c.world.camera.enabled = false;
    amr::harness::Harness h(c);
    r.start = h.world().truth().pose;
    amr::fusion::ScanMergerParams p;
    for (const char* frame : {"lidar_front", "lidar_rear"}) {
      p.lidars.push_back(
          {frame, amr::robot_model::lidarBlockedSectors(
                      h.robotModel(), *h.robotModel().fixedTransform("base_link", frame))});
    }
    amr::fusion::ScanMerger merger(p);
    h.setCommandSource([](double, const amr::harness::Harness&) {
      return amr::geometry::Twist2{0.4, 0.0, 0.0};
    });
    while (h.timeS() < 10.0) {
      h.step();
      for (const auto& s : h.lastOutput().scans)
        merger.addScan(s);
      amr::fusion::MergeOutput out;
      if (merger.merge(h.timeNs(), h.tf(), out) != amr::fusion::MergeStatus::kOk) continue;
      const auto t = h.tf().lookup("odom", "base_footprint", amr::tf::TimePoint{out.scan.stamp_ns});
      if (!t.ok()) continue;
      r.scans.push_back(out.scan);
      r.returns.emplace_back();
      for (const auto& q : out.points)
        r.returns.back().emplace_back(q.x, q.y);
      r.odom.push_back({t->transform.translation.x(), t->transform.translation.y(),
                        amr::geometry::yawFromQuaternion(t->transform.rotation)});
    }
    return r;
  }();
  return rec;
}

void BM_SlamUpdate(benchmark::State& state) {
  const Recorded& r = recorded();
  const bool update_map = state.range(0) != 0;
  const bool with_returns = state.range(1) != 0;
  amr::slam::SlamParams p;
  p.initial_pose = r.start;
  // Then the last scan again and again, from where it was taken.
  if (update_map) {
    p.min_travel_m = 0.0;
    p.min_rotation_rad = 0.0;
  }
  amr::slam::Slam slam(p);
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-4;
  const auto add = [&](std::size_t i, std::int64_t t_ns) {
    return with_returns ? slam.addScan(r.scans[i], r.returns[i], r.odom[i], cov, t_ns)
                        : slam.addScan(r.scans[i], r.odom[i], cov, t_ns);
  };
  std::int64_t t_ns = 0;
  for (std::size_t i = 0; i < r.scans.size(); ++i)
    add(i, t_ns += 100'000'000);
  std::size_t matched = 0;
  for (auto _ : state) {
    const auto res = add(r.scans.size() - 1, t_ns += 100'000'000);
    matched += res.status == amr::slam::UpdateStatus::kMatched ? 1 : 0;
    benchmark::DoNotOptimize(res);
  }
  state.counters["matched"] =
      static_cast<double>(matched) / static_cast<double>(state.iterations());
  state.counters["points"] =
      static_cast<double>(with_returns ? r.returns.back().size() : r.scans.back().ranges_m.size());
}
BENCHMARK(BM_SlamUpdate)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"map", "returns"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
