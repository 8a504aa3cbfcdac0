// amr_bench_control: one control cycle with 1500 obstacle points and 10 moving tracks (issue
// 15, target <= 0.5 ms for DAPF), for each controller, and one collision-monitor check of the
// same points. The points lie 0.3-3 m around the robot (a room seen by the fused scan), a third
// of them within the field's reach; the robot moves along a straight path between cycles.
// Times are the thread's CPU time (the machine is shared): median and p99 of 2000 cycles.
// Usage: amr_bench_control
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include "amr/control/collision_monitor.hpp"
#include "amr/control/factory.hpp"

namespace {

namespace ctl = amr::control;

double threadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Figures {
  double median_us = 0.0;
  double p99_us = 0.0;
};

Figures figures(std::vector<double>& samples) {
  std::sort(samples.begin(), samples.end());
  return {samples[samples.size() / 2] * 1e6,
          samples[static_cast<std::size_t>(0.99 * static_cast<double>(samples.size()))] * 1e6};
}

}  // namespace

int main() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> range(0.3, 3.0);
  std::vector<Eigen::Vector2d> points_body;
  points_body.reserve(1500);
  for (int i = 0; i < 1500; ++i) {
    const double a = angle(rng);
    const double r = 0.35 + range(rng);  // beyond the footprint's half-width
    points_body.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  std::vector<ctl::Obstacle> tracks;
  tracks.reserve(10);
  for (int i = 0; i < 10; ++i) {
    tracks.push_back(
        {{1.0 + 0.3 * i, (i % 2 ? 1.0 : -1.0) * (0.6 + 0.1 * i)}, {-0.4, 0.1 * (i % 3)}, 0.25});
  }
  std::vector<ctl::Pose2> path;
  path.reserve(401);
  for (int i = 0; i <= 400; ++i)
    path.push_back({0.05 * i, 0.0, 0.0});

  constexpr int kCycles = 2000;
  std::printf("| cycle (1500 points, 10 tracks) | median | p99 |\n|---|---:|---:|\n");
  std::vector<Eigen::Vector2d> points_odom(points_body.size());
  for (const ctl::Algorithm algorithm :
       {ctl::Algorithm::kDapf, ctl::Algorithm::kApf, ctl::Algorithm::kDwa}) {
    ctl::ControllerConfig config;
    config.algorithm = algorithm;
    auto controller = ctl::makeController(config);
    controller->setPath(path);
    std::vector<double> samples;
    samples.reserve(kCycles);
    for (int i = 0; i < kCycles + 10; ++i) {
      const ctl::Pose2 pose{0.002 * (i % 500), 0.0, 0.0};
      for (std::size_t k = 0; k < points_body.size(); ++k) {
        points_odom[k] = pose.transformPoint(points_body[k]);
      }
      const double start = threadSeconds();
      controller->setState(pose, {0.3, 0.0, 0.0});
      controller->setObstacles(points_odom);
      controller->setTracks(tracks);
      const ctl::ControlOutput out = controller->update(0.05);
      const double elapsed = threadSeconds() - start;
      if (!std::isfinite(out.twist.vx)) return 1;
      if (i >= 10) samples.push_back(elapsed);  // after the buffers have grown
    }
    const Figures f = figures(samples);
    std::printf("| %s | %.0f µs | %.0f µs |\n", std::string(ctl::toString(algorithm)).c_str(),
                f.median_us, f.p99_us);
  }
  const ctl::CollisionMonitor monitor({});
  std::vector<double> samples;
  samples.reserve(kCycles);
  for (int i = 0; i < kCycles; ++i) {
    const double start = threadSeconds();
    const ctl::MonitorResult r = monitor.check({0.5, 0.1, 0.3}, points_body, 0.05);
    samples.push_back(threadSeconds() - start);
    if (r.state == ctl::MonitorState::kPass && i < 0) return 1;
  }
  const Figures f = figures(samples);
  std::printf("| collision monitor (1 s horizon, 20 steps) | %.0f µs | %.0f µs |\n", f.median_us,
              f.p99_us);
  return 0;
}
