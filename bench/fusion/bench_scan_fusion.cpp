// amr_bench_fusion: one scan-fusion merge, as amr_scan_fusion runs it per completed revolution:
// two 360-beam lidar scans and two 160x120 depth images (the simulator's, in the low_obstacle
// corridor) added, then merged into one scan and point list, with per-ray de-skew. The
// decimation argument is the depth decimation (1 = every pixel, 2 = the default).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "amr/fusion/scan_merger.hpp"
#include "amr/harness/harness.hpp"
#include "amr/robot_model/blocked_sectors.hpp"

namespace {

struct Inputs {
  std::unique_ptr<amr::harness::Harness> harness;
  std::vector<amr::geometry::LaserScanData> scans;      // front, rear
  std::vector<amr::simulation::DepthImageData> images;  // front, rear
};

Inputs& inputs() {
  static Inputs in = [] {
    Inputs i;
    amr::harness::HarnessConfig c;
    c.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/low_obstacle.yaml";
    i.harness = std::make_unique<amr::harness::Harness>(c);
    i.harness->setCommandSource([](double, const amr::harness::Harness&) {
      return amr::geometry::Twist2{0.3, 0.0, 0.5};
    });
    while (i.scans.size() < 2 || i.images.size() < 2) {
      i.harness->step();
      for (const auto& s : i.harness->lastOutput().scans)
        if (i.scans.size() < 2 && (i.scans.empty() || i.scans[0].frame_id != s.frame_id))
          i.scans.push_back(s);
      for (const auto& d : i.harness->lastOutput().depth)
        if (i.images.size() < 2 && (i.images.empty() || i.images[0].frame_id != d.frame_id))
          i.images.push_back(d);
    }
    i.harness->runFor(0.1);  // odometry beyond the newest scan
    return i;
  }();
  return in;
}

void BM_MergeTwoScansTwoDepthImages(benchmark::State& state) {
  Inputs& in = inputs();
  const auto& model = in.harness->robotModel();
  amr::fusion::ScanMergerParams p;
  for (const char* frame : {"lidar_front", "lidar_rear"}) {
    p.lidars.push_back({frame, amr::robot_model::lidarBlockedSectors(
                                   model, *model.fixedTransform("base_link", frame))});
  }
  p.camera_frames = {"camera_front_depth_optical_frame", "camera_rear_depth_optical_frame"};
  p.depth_decimation = static_cast<int>(state.range(0));
  amr::fusion::ScanMerger merger(p);
  amr::fusion::MergeOutput out;
  std::size_t points = 0;
  for (auto _ : state) {
    for (const auto& s : in.scans)
      merger.addScan(s);
    for (const auto& d : in.images) {
      merger.addDepth({d.frame_id, d.stamp_ns, d.width, d.height, d.depth_mm},
                      {d.width, d.height, d.fx, d.fy, d.cx, d.cy});
    }
    const auto status = merger.merge(in.harness->timeNs(), in.harness->tf(), out);
    if (status != amr::fusion::MergeStatus::kOk)
      state.SkipWithError("merge did not produce output");
    points = out.points.size();
    benchmark::DoNotOptimize(out.scan.ranges_m.data());
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_MergeTwoScansTwoDepthImages)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMicrosecond);

}  // namespace
