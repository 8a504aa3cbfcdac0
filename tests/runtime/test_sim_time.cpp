// use_sim_time: now() and timers follow /clock, and a jump back in time re-arms timers and is
// reported.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "sim_clock.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::kMs;
using amr::test::kS;

TEST(SimTime, NowFollowsClockAndIsZeroBeforeTheFirstClock) {
  auto sim = amr::test::makeNode("sim_now", true);
  ASSERT_TRUE(sim->usesSimTime());
  sim->spinOnce(100ms);
  EXPECT_EQ(sim->nowNs(), 0);
  EXPECT_EQ(sim->now().sec, 0);
  EXPECT_EQ(sim->now().nanosec, 0u);

  auto clock_node = amr::test::makeNode("clock_now");
  amr::test::SimClock clock(*clock_node, *sim);
  ASSERT_TRUE(clock.waitForReader());
  ASSERT_TRUE(clock.set(5 * kS + 250 * kMs));
  EXPECT_EQ(sim->now().sec, 5);
  EXPECT_EQ(sim->now().nanosec, 250'000'000u);
  // Wall time passing does not move it.
  std::this_thread::sleep_for(50ms);
  sim->spinOnce(50ms);
  EXPECT_EQ(sim->nowNs(), 5 * kS + 250 * kMs);
}

TEST(SimTime, TimersFireOnSimulatedTimeWhateverTheWallTime) {
  auto sim = amr::test::makeNode("sim_timer", true);
  auto clock_node = amr::test::makeNode("clock_timer");
  amr::test::SimClock clock(*clock_node, *sim);
  int firings = 0;
  sim->createTimer(100ms, [&] { ++firings; });
  ASSERT_TRUE(clock.waitForReader());
  ASSERT_TRUE(clock.set(10 * kS));
  sim->spinOnce(0ms);
  firings = 0;

  // Stopped sim time: 300 ms of wall time, no firing.
  amr::test::spinUntil(
      {sim.get()}, [] { return false; }, 300ms);
  EXPECT_EQ(firings, 0);

  // 1 s of sim time in 10 ms steps, as fast as they arrive.
  const auto start = std::chrono::steady_clock::now();
  for (int step = 1; step <= 100; ++step)
    ASSERT_TRUE(clock.set(10 * kS + step * 10 * kMs));
  sim->spinOnce(0ms);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("1 s of sim time took %.3f s of wall time: %d firings\n", wall_s, firings);
  EXPECT_GE(firings, 9);
  EXPECT_LE(firings, 11);
}

TEST(SimTime, JumpBackReArmsTimersAndIsReportedOnTheExecutorThread) {
  auto sim = amr::test::makeNode("sim_jump", true);
  auto clock_node = amr::test::makeNode("clock_jump");
  amr::test::SimClock clock(*clock_node, *sim);
  int firings = 0;
  sim->createTimer(100ms, [&] { ++firings; });
  std::vector<amr::TimeJump> jumps;
  std::vector<std::thread::id> jump_threads;
  sim->onTimeJump([&](const amr::TimeJump& j) {
    jumps.push_back(j);
    jump_threads.push_back(std::this_thread::get_id());
    EXPECT_EQ(sim->nowNs(), j.current_ns);  // now() already reads the new time
  });
  ASSERT_TRUE(clock.waitForReader());
  ASSERT_TRUE(clock.set(10 * kS));
  ASSERT_TRUE(clock.set(10 * kS + 500 * kMs));
  EXPECT_TRUE(jumps.empty());  // forward steps are not jumps

  ASSERT_TRUE(clock.set(2 * kS));  // simulator restart
  ASSERT_EQ(jumps.size(), 1u);
  EXPECT_EQ(jumps[0].previous_ns, 10 * kS + 500 * kMs);
  EXPECT_EQ(jumps[0].current_ns, 2 * kS);
  EXPECT_EQ(jump_threads[0], std::this_thread::get_id());

  // Re-armed at the new time: due at 2.1 s (not at 10.6 s).
  firings = 0;
  ASSERT_TRUE(clock.set(2 * kS + 50 * kMs));
  sim->spinOnce(0ms);
  EXPECT_EQ(firings, 0);
  ASSERT_TRUE(clock.set(2 * kS + 100 * kMs));
  sim->spinOnce(0ms);
  EXPECT_EQ(firings, 1);
  for (int step = 1; step <= 9; ++step)
    ASSERT_TRUE(clock.set(2 * kS + 100 * kMs + step * 100 * kMs));
  sim->spinOnce(0ms);
  EXPECT_EQ(firings, 10);
  EXPECT_EQ(jumps.size(), 1u);
}

}  // namespace
