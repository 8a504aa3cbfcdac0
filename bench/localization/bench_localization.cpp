// amr_bench_localization: one MonteCarloLocalizer::update() as the node runs it per fused scan:
// 500 particles about the true pose in the cim_lab corridor, a 360-beam scan in base_footprint
// (the simulator's front lidar, noise on), max_beams of them used (argument; 60 is the default);
// and the first update of a global localization.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "amr/harness/harness.hpp"
#include "amr/localization/monte_carlo_localizer.hpp"

namespace {

void BM_LocalizationUpdate500Particles360Beams(benchmark::State& state) {
  amr::harness::HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/tests/localization/cim_lab_empty.yaml";
  c.world.camera.enabled = false;
  amr::harness::Harness h(c);
  h.runFor(0.1);
  // The front lidar's scan as 360 end points in base_footprint (mount from the URDF).
  auto scan = h.world().renderLidar(0);
  const auto mount = h.robotModel().fixedTransform("base_footprint", scan.frame_id).value();
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const double rr = std::isfinite(r) ? r : 1e9;  // keep 360 entries: inf ones are skipped
    const Eigen::Vector3d p = mount * Eigen::Vector3d(rr * std::cos(a), rr * std::sin(a), 0.0);
    points.emplace_back(std::isfinite(r) ? p.x() : r, p.y());
  }
  amr::localization::LocalizerParams p;
  p.min_particles = p.max_particles = 500;
  p.max_beams = static_cast<int>(state.range(0));
  p.update_min_distance_m = 0.0;
  p.update_min_angle_rad = 0.0;
  amr::localization::MonteCarloLocalizer loc(p);
  loc.setMap(h.world().map());
  const auto truth = h.world().truth().pose;
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.01, 0.003).asDiagonal();
  std::int64_t t = 0;
  for (auto _ : state) {
    state.PauseTiming();
    loc.setInitialPose(truth, cov);  // 500 fresh particles, no skipped update
    loc.predict({}, t);
    state.ResumeTiming();
    const auto st = loc.update(points, ++t);
    benchmark::DoNotOptimize(st);
  }
  state.counters["particles"] = static_cast<double>(loc.particles().size());
  state.counters["scan_points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_LocalizationUpdate500Particles360Beams)
    ->Arg(60)
    ->Arg(360)
    ->Unit(benchmark::kMillisecond);

// The first update after setUniform() (global localization): max_particles (5000) uniform
// particles, each heading drawn from global_yaw_samples (36) scored ones, then the smoothed
// weighting and the hypothesis clustering. Once per global start.
void BM_LocalizationFirstUpdateAfterSetUniform(benchmark::State& state) {
  amr::harness::HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/tests/localization/cim_lab_empty.yaml";
  c.world.camera.enabled = false;
  amr::harness::Harness h(c);
  h.runFor(0.1);
  auto scan = h.world().renderLidar(0);
  const auto mount = h.robotModel().fixedTransform("base_footprint", scan.frame_id).value();
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r)) continue;
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const Eigen::Vector3d p = mount * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
    points.emplace_back(p.x(), p.y());
  }
  amr::localization::MonteCarloLocalizer loc{amr::localization::LocalizerParams{}};
  loc.setMap(h.world().map());
  std::int64_t t = 0;
  for (auto _ : state) {
    state.PauseTiming();
    loc.setUniform();
    loc.predict({}, t);
    state.ResumeTiming();
    const auto st = loc.update(points, ++t);
    benchmark::DoNotOptimize(st);
  }
  state.counters["particles_after"] = static_cast<double>(loc.particles().size());
}
BENCHMARK(BM_LocalizationFirstUpdateAfterSetUniform)->Unit(benchmark::kMillisecond);

}  // namespace
