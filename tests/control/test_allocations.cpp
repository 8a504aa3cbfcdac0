// A control cycle allocates nothing once its buffers have grown: counted with a replaced global
// operator new over 100 cycles of each controller (1500 points, 10 tracks) and of the monitor.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "amr/control/collision_monitor.hpp"
#include "amr/control/factory.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_news{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_news.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace amr::control {
namespace {

std::vector<Eigen::Vector2d> cloud(double shift) {
  // 1500 points on a ring of radius 1-2.5 m around the origin.
  std::vector<Eigen::Vector2d> points;
  points.reserve(1500);
  for (int i = 0; i < 1500; ++i) {
    const double a = 0.0042 * i;
    const double r = 1.0 + 1.5 * ((i * 37) % 100) / 100.0 + shift;
    points.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return points;
}

TEST(Allocations, ControlCycleAllocatesNothing) {
  // The counter sees an allocation (so a zero below means something).
  g_news = 0;
  g_counting = true;
  std::vector<int> probe(3);
  g_counting = false;
  ASSERT_EQ(g_news.load(), 1U);
  std::vector<Pose2> path;
  path.reserve(201);
  for (int i = 0; i <= 200; ++i)
    path.push_back({0.05 * i, 0.0, 0.0});
  std::vector<Obstacle> tracks;
  tracks.reserve(10);
  for (int i = 0; i < 10; ++i)
    tracks.push_back({{1.0 + 0.2 * i, 0.5}, {-0.3, 0.0}, 0.25});
  const auto a = cloud(0.0);
  const auto b = cloud(0.05);
  for (const Algorithm algorithm : {Algorithm::kDapf, Algorithm::kApf, Algorithm::kDwa}) {
    ControllerConfig config;
    config.algorithm = algorithm;
    auto controller = makeController(config);
    controller->setPath(path);
    for (int i = 0; i < 3; ++i) {  // warm-up: the buffers grow
      controller->setState({0.01 * i, 0.0, 0.0}, {0.2, 0.0, 0.0});
      controller->setObstacles(i % 2 ? a : b);
      controller->setTracks(tracks);
      controller->update(0.05);
    }
    g_news = 0;
    g_counting = true;
    for (int i = 0; i < 100; ++i) {
      controller->setState({0.01 * i, 0.001 * i, 0.01 * i}, {0.2, 0.0, 0.0});
      controller->setObstacles(i % 2 ? a : b);
      controller->setTracks(tracks);
      controller->update(0.05);
    }
    g_counting = false;
    EXPECT_EQ(g_news.load(), 0U) << toString(algorithm);
  }
  const CollisionMonitor monitor({});
  g_news = 0;
  g_counting = true;
  for (int i = 0; i < 100; ++i)
    monitor.check({0.3, 0.1, 0.2}, a, 0.1);
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0U);
}

}  // namespace
}  // namespace amr::control
