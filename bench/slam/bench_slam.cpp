// amr_bench_slam: one SLAM update as amr_mapping runs it per fused /scan: the 360-bin scan of
// both lidars merged into base_footprint (simulated cim_lab corridor), matched on the map built
// over 10 s of driving, fused with the odometry; /1 also integrates the scan into the map
// (every update, as when the robot keeps moving past min_travel_m), /0 matches only.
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
  std::vector<amr::geometry::LaserScanData> scans;  // merged, base_footprint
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
      r.odom.push_back({t->transform.translation.x(), t->transform.translation.y(),
                        amr::geometry::yawFromQuaternion(t->transform.rotation)});
    }
    return r;
  }();
  return rec;
}

void BM_SlamUpdate(benchmark::State& state) {
  const Recorded& r = recorded();
  amr::slam::SlamParams p;
  p.initial_pose = r.start;
  amr::slam::Slam slam(p);
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-4;
  std::int64_t t_ns = 0;
  for (std::size_t i = 0; i < r.scans.size(); ++i)
    slam.addScan(r.scans[i], r.odom[i], cov, t_ns += 100'000'000);
  // Then the last scan again and again, from where it was taken.
  amr::slam::SlamParams every = p;
  const bool update_map = state.range(0) != 0;
  if (update_map) {
    every.min_travel_m = 0.0;
    every.min_rotation_rad = 0.0;
  }
  amr::slam::Slam s2(every);
  t_ns = 0;
  for (std::size_t i = 0; i < r.scans.size(); ++i)
    s2.addScan(r.scans[i], r.odom[i], cov, t_ns += 100'000'000);
  std::size_t matched = 0;
  for (auto _ : state) {
    const auto res = s2.addScan(r.scans.back(), r.odom.back(), cov, t_ns += 100'000'000);
    matched += res.status == amr::slam::UpdateStatus::kMatched ? 1 : 0;
    benchmark::DoNotOptimize(res);
  }
  state.counters["matched"] =
      static_cast<double>(matched) / static_cast<double>(state.iterations());
  state.counters["map_updates"] = static_cast<double>(s2.counters().map_updates);
}
BENCHMARK(BM_SlamUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
