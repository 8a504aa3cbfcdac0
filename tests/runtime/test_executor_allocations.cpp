// Node::spinOnce in steady state allocates nothing: counted with a replaced global operator new
// (any thread) and an interposed malloc/calloc/realloc (counted on the executor thread, which
// also catches allocations inside Cyclone DDS).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "node_test_util.hpp"

extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t n, std::size_t size);
extern "C" void* __libc_realloc(void* p, std::size_t size);

namespace {
std::atomic<bool> g_counting{false};
std::atomic<uint64_t> g_news{0};
thread_local bool t_count_malloc = false;
uint64_t g_mallocs = 0;  // executor (test) thread only
}  // namespace

// glibc's own entry points: the replacements count, then forward to the real allocator.
extern "C" void* malloc(std::size_t size) {
  if (t_count_malloc) ++g_mallocs;
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  if (t_count_malloc) ++g_mallocs;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  if (t_count_malloc) ++g_mallocs;
  return __libc_realloc(p, size);
}

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_news.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_news.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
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

namespace {

using namespace std::chrono_literals;

TEST(ExecutorAllocations, SteadyStateSpinOnceAllocatesNothing) {
  auto node = amr::test::makeNode("alloc");
  int ticks = 0;
  int64_t last_tick_ns = 0;
  int64_t ticks_total_ns = 0;
  // Three captures: larger than std::function's local buffer, so copying it would allocate.
  node->createTimer(1ms, [&ticks, &last_tick_ns, &ticks_total_ns] {
    ++ticks;
    ticks_total_ns += last_tick_ns;
  });
  int hooks = 0;
  node->addSpinHook([&] { ++hooks; });
  int received = 0;
  auto sub = node->createSubscription<amr::msg::Twist>(
      amr::test::unique("alloc_idle"), amr::dds::qos::state(),
      [&](const amr::msg::Twist&, const amr::dds::SampleInfo&) { ++received; });
  int posted = 0;
  const auto cycle = [&](int i) {
    // Small capture: fits std::function's local buffer, so posting does not allocate either.
    if (i % 10 == 0) {
      ASSERT_TRUE(node->post([&posted] { ++posted; }));
    }
    node->spinOnce(1ms);
  };
  for (int i = 0; i < 50; ++i)  // warm-up: vectors reach their working capacity
    cycle(i);
  const int ticks_before = ticks;
  const int posted_before = posted;

  g_counting = true;
  t_count_malloc = true;
  for (int i = 0; i < 1000; ++i)
    cycle(i);
  t_count_malloc = false;
  g_counting = false;

  // The counters do count: one vector allocates once through each.
  const uint64_t news = g_news.load();
  const uint64_t mallocs = g_mallocs;
  g_counting = true;
  t_count_malloc = true;
  auto* volatile probe = new std::vector<int>(100);
  t_count_malloc = false;
  g_counting = false;
  EXPECT_EQ(g_news.load() - news, 2u);
  EXPECT_EQ(g_mallocs - mallocs, 2u);
  delete probe;

  std::printf(
      "1000 cycles: %d timer firings, %d posted callables, %llu operator new, %llu "
      "malloc on the executor thread\n",
      ticks - ticks_before, posted - posted_before, static_cast<unsigned long long>(news),
      static_cast<unsigned long long>(mallocs));
  EXPECT_GT(ticks - ticks_before, 100);  // the timer really ran
  EXPECT_EQ(posted - posted_before, 100);
  EXPECT_EQ(hooks, 1050);
  EXPECT_EQ(received, 0);
  EXPECT_EQ(news, 0u);
  EXPECT_EQ(mallocs, 0u);
}

}  // namespace
