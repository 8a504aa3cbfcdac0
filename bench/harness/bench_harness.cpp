// Speed of the closed-loop harness with the sensors alone (no stages): simulated seconds per
// CPU second, i.e. the multiple of real time a test or a trial runs at before any navigation
// library is added. Prints figures; never a test.
#include <benchmark/benchmark.h>

#include <string>

#include "amr/harness/harness.hpp"

namespace {

amr::harness::HarnessConfig config(bool cameras) {
  amr::harness::HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/moving_headon.yaml";
  c.seed = 1;
  c.world.camera.enabled = cameras;
  return c;
}

// 10 simulated seconds per iteration, driving forward (lidars, IMU, odometry and, with the
// argument 1, both depth cameras at their default rates).
void BM_HarnessTenSimulatedSeconds(benchmark::State& state) {
  const bool cameras = state.range(0) != 0;
  double simulated_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    amr::harness::Harness h(config(cameras));
    h.setCommandSource([](double, const amr::harness::Harness&) {
      return amr::geometry::Twist2{0.3, 0.0, 0.0};
    });
    state.ResumeTiming();
    h.runFor(10.0);
    simulated_s += h.timeS();
    benchmark::DoNotOptimize(h.lastOutput().time_ns);
  }
  // Simulated seconds per CPU second: the real-time factor.
  state.counters["x_real_time"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HarnessTenSimulatedSeconds)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
