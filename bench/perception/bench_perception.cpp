// amr_bench_perception: one cycle of amr_obstacle_tracker per fused cloud (docs/perception.md,
// The amr_obstacle_tracker node): the cloud's returns into the tracker's 6 m x 6 m rolling window
// at 0.05 m (obstacle layer holding the latest cloud only, 4.5 m marking and clearing, unknown
// tracked), then ObstacleTracker::update. The scene: an 8 m x 6 m room with three 0.4 m boxes
// going to and fro at 0.3, 0.5 and 1.0 m/s and a static one; the robot drives to and fro at
// 0.5 m/s; 720 rays cast at 10 Hz. Every motion repeats every 20 s, so the precomputed 200 frames
// are replayed with time always going forward (the tracks live on).
//  - BM_LocalWindow: the window alone (reset, ray tracing and marking of 720 returns, the move).
//  - BM_LocalWindowPlusTracking: the window and the tracker (background models resampled,
//    foreground, blobs, association, Kalman updates): the issue's <= 3 ms target.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/perception/obstacle_tracker.hpp"

namespace {

namespace cm = amr::costmap;
using amr::geometry::Pose2;

constexpr int kFrames = 200;  // 20 s at 10 Hz: the period of every motion
constexpr double kDtS = 0.1;
constexpr double kX0 = -1.0, kX1 = 7.0, kY0 = -3.0, kY1 = 3.0;  // the room

// 0 -> 1 -> 0 over the period.
double triangle(int frame) {
  const double u = static_cast<double>(frame % kFrames) / kFrames;
  return u < 0.5 ? 2.0 * u : 2.0 - 2.0 * u;
}

struct Box {
  double cx, cy, half;
};

double hitBox(const Box& b, double ox, double oy, double dx, double dy) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  const double o[2] = {ox, oy}, d[2] = {dx, dy}, lo[2] = {b.cx - b.half, b.cy - b.half},
               hi[2] = {b.cx + b.half, b.cy + b.half};
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < lo[i] || o[i] > hi[i]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], c = (hi[i] - o[i]) / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 && t0 > 0.0 ? t0 : std::numeric_limits<double>::infinity();
}

double hitRoom(double ox, double oy, double dx, double dy) {
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (kX1 - ox) / dx);
  if (dx < -1e-12) t = std::min(t, (kX0 - ox) / dx);
  if (dy > 1e-12) t = std::min(t, (kY1 - oy) / dy);
  if (dy < -1e-12) t = std::min(t, (kY0 - oy) / dy);
  return t;
}

struct Frame {
  Pose2 robot;
  cm::Observation observation;
};

const std::vector<Frame>& frames() {
  static const std::vector<Frame> all = [] {
    std::vector<Frame> out;
    for (int i = 0; i < kFrames; ++i) {
      Frame f;
      // The robot: 0.5 m/s over 5 m and back. Boxes: 0.3 m/s across (3 m and back), 0.5 m/s
      // along (5 m and back), 1.0 m/s across (2 m and back, five times a period), one static.
      f.robot = {0.5 + 5.0 * triangle(i), 0.0, 0.0};
      const double fast = std::fmod(kDtS * i, 4.0);
      const Box boxes[4] = {{2.0, -1.5 + 3.0 * triangle(i), 0.2},
                            {1.0 + 5.0 * triangle(i + kFrames / 2), 1.6, 0.2},
                            {5.5, -2.4 + (fast < 2.0 ? fast : 4.0 - fast), 0.2},
                            {3.5, -2.5, 0.2}};
      f.observation.origin_m = f.robot.translation();
      for (int k = 0; k < 720; ++k) {
        const double a = -std::numbers::pi + (k + 0.5) * (2.0 * std::numbers::pi / 720.0);
        const double dx = std::cos(a), dy = std::sin(a);
        double d = hitRoom(f.robot.x, f.robot.y, dx, dy);
        for (const auto& b : boxes)
          d = std::min(d, hitBox(b, f.robot.x, f.robot.y, dx, dy));
        f.observation.points.emplace_back(static_cast<float>(f.robot.x + d * dx),
                                          static_cast<float>(f.robot.y + d * dy), 0.2F);
      }
      out.push_back(std::move(f));
    }
    return out;
  }();
  return all;
}

// The node's window: 6 m x 6 m at 0.05 m with 4.5 m ranges (the nodes/obstacle_tracker
// defaults), or 12 m x 12 m with 6 m (config/params/obstacle_tracker.yaml since the refuge).
struct Window {
  cm::LayeredCostmap costmap;
  std::shared_ptr<cm::ObstacleLayer> layer;
  explicit Window(double size_m = 6.0)
      : costmap([size_m] {
          cm::LayeredCostmapParams p;
          p.rolling_window = true;
          p.width_m = size_m;
          p.height_m = size_m;
          p.track_unknown_space = true;
          return p;
        }()),
        layer(std::make_shared<cm::ObstacleLayer>([size_m] {
          cm::ObstacleLayerParams p;
          p.obstacle_max_range_m = size_m > 6.0 ? 6.0 : 4.5;
          p.raytrace_max_range_m = p.obstacle_max_range_m;
          p.track_unknown_space = true;
          return p;
        }())) {
    costmap.addLayer(layer);
  }
  void update(const Frame& f) {
    layer->reset();
    layer->addObservation(f.observation);
    costmap.update(f.robot.x, f.robot.y);
  }
};

void BM_LocalWindow(benchmark::State& state) {
  const auto& all = frames();
  Window w;
  std::size_t i = 0;
  while (state.KeepRunning()) {
    w.update(all[i % all.size()]);
    benchmark::DoNotOptimize(w.costmap.costmap().data().data());
    ++i;
  }
  state.counters["window_cells"] = static_cast<double>(w.costmap.costmap().data().size());
}
BENCHMARK(BM_LocalWindow)->Unit(benchmark::kMicrosecond);

void BM_LocalWindowPlusTracking(benchmark::State& state) {
  const auto& all = frames();
  Window w(static_cast<double>(state.range(0)));
  amr::perception::ObstacleTracker tracker;
  // Warm up one period: background models settled, tracks confirmed.
  std::int64_t t_ns = 1'000'000'000;
  std::size_t i = 0;
  for (; i < all.size(); ++i, t_ns += static_cast<std::int64_t>(kDtS * 1e9)) {
    w.update(all[i]);
    tracker.update(w.costmap.costmap(), all[i].robot, t_ns);
  }
  double tracks = 0.0, moving = 0.0, n = 0.0;
  while (state.KeepRunning()) {
    const Frame& f = all[i % all.size()];
    w.update(f);
    const auto out = tracker.update(w.costmap.costmap(), f.robot, t_ns);
    benchmark::DoNotOptimize(out.data());
    tracks += static_cast<double>(out.size());
    moving += static_cast<double>(
        std::count_if(out.begin(), out.end(), [](const auto& t) { return t.moving; }));
    n += 1.0;
    ++i;
    t_ns += static_cast<std::int64_t>(kDtS * 1e9);
  }
  state.counters["confirmed_tracks"] = n > 0.0 ? tracks / n : 0.0;
  state.counters["moving_tracks"] = n > 0.0 ? moving / n : 0.0;
  state.counters["restarts"] = static_cast<double>(tracker.counters().restarts);
}
BENCHMARK(BM_LocalWindowPlusTracking)->Arg(6)->Arg(12)->Unit(benchmark::kMicrosecond);

}  // namespace
