// Node::post: work handed from another thread runs on the executor thread, in order, and wakes
// an executor that would otherwise block.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "node_test_util.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(NodePost, WorkerResultsRunOnTheSpinThreadInOrderAndWakeTheExecutor) {
  auto node = amr::test::makeNode("post");
  constexpr int kResults = 20;
  struct Run {
    int index;
    std::thread::id thread;
    Clock::duration latency;
  };
  std::vector<Run> runs;
  std::atomic<bool> all_posted{false};

  std::thread worker([&] {
    for (int i = 0; i < kResults; ++i) {
      std::this_thread::sleep_for(10ms);  // a result every 10 ms, like a planner's replans
      const auto posted_at = Clock::now();
      EXPECT_TRUE(node->post([&runs, i, posted_at] {
        runs.push_back({i, std::this_thread::get_id(), Clock::now() - posted_at});
      }));
    }
    all_posted = true;
  });
  // No timers and a long timeout: only the wake-up lets spinOnce return early.
  const auto give_up = Clock::now() + 15s;
  while (runs.size() < static_cast<std::size_t>(kResults) && Clock::now() < give_up)
    node->spinOnce(3s);
  worker.join();

  ASSERT_EQ(runs.size(), static_cast<std::size_t>(kResults));
  Clock::duration max_latency{};
  std::vector<Clock::duration> latencies;
  for (int i = 0; i < kResults; ++i) {
    EXPECT_EQ(runs[static_cast<std::size_t>(i)].index, i);
    EXPECT_EQ(runs[static_cast<std::size_t>(i)].thread, std::this_thread::get_id());
    latencies.push_back(runs[static_cast<std::size_t>(i)].latency);
    max_latency = std::max(max_latency, runs[static_cast<std::size_t>(i)].latency);
  }
  std::sort(latencies.begin(), latencies.end());
  const auto us = [](Clock::duration d) {
    return std::chrono::duration_cast<std::chrono::microseconds>(d).count();
  };
  std::printf("post -> run latency: median %lld us, max %lld us\n",
              static_cast<long long>(us(latencies[latencies.size() / 2])),
              static_cast<long long>(us(max_latency)));
  EXPECT_LT(max_latency, 1s);  // acceptance bound only; the executor would block 3 s
}

TEST(NodePost, ACallablePostedFromACallableRunsInALaterCycle) {
  auto node = amr::test::makeNode("post_nested");
  std::vector<int> order;
  ASSERT_TRUE(node->post([&] {
    order.push_back(1);
    node->post([&] { order.push_back(3); });
    order.push_back(2);
  }));
  node->spinOnce(3s);
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
  const auto start = Clock::now();
  node->spinOnce(3s);  // woken at once by the nested post
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));
  EXPECT_LT(Clock::now() - start, 1s);
}

TEST(NodePost, PostsAfterShutdownAreDropped) {
  auto node = amr::test::makeNode("post_shutdown");
  int ran = 0;
  ASSERT_TRUE(node->post([&] { ++ran; }));  // queued before shutdown: never runs either
  node->requestShutdown();
  EXPECT_FALSE(node->post([&] { ++ran; }));
  EXPECT_FALSE(node->spinOnce(100ms));
  EXPECT_EQ(ran, 0);
}

// Shutdown requested by another thread while spinOnce waits: that cycle runs nothing more
// (no posted callable, timer or hook), and returns false at once.
TEST(NodePost, ShutdownDuringAWaitRunsNothingMore) {
  auto node = amr::test::makeNode("post_shutdown_wait");
  std::atomic<int> hooks{0};
  std::atomic<int> ran{0};
  node->addSpinHook([&] { ++hooks; });
  std::thread worker([&] {
    std::this_thread::sleep_for(200ms);
    node->requestShutdown();
    EXPECT_FALSE(node->post([&] { ++ran; }));
  });
  const auto start = Clock::now();
  EXPECT_FALSE(node->spinOnce(5s));
  EXPECT_LT(Clock::now() - start, 3s);  // woken by the shutdown, not the 5 s timeout
  worker.join();
  EXPECT_EQ(hooks.load(), 0);
  EXPECT_EQ(ran.load(), 0);
}

}  // namespace
