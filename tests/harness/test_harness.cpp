// The closed-loop harness: deterministic per seed, commands drive the World, tf follows the
// wheel odometry, stages run in order, metrics count collisions; and it runs far faster than
// real time (printed, not asserted).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "amr/harness/harness.hpp"

namespace {

using amr::harness::Harness;
using amr::harness::HarnessConfig;

HarnessConfig corridor(std::uint64_t seed = 3) {
  HarnessConfig c;
  c.scenario_file = std::string(AMR_SOURCE_DIR) + "/config/scenarios/corridor_static.yaml";
  c.seed = seed;
  return c;
}

amr::geometry::Twist2 forward(double, const Harness&) {
  return {0.3, 0.0, 0.0};
}

TEST(Harness, SameSeedSameRunOtherSeedOtherNoise) {
  Harness a(corridor(5));
  Harness b(corridor(5));
  Harness c(corridor(6));
  for (Harness* h : {&a, &b, &c})
    h->setCommandSource(forward);
  std::vector<float> ra;
  std::vector<float> rb;
  std::vector<float> rc;
  for (int i = 0; i < 300; ++i) {
    a.step();
    b.step();
    c.step();
    for (const auto& s : a.lastOutput().scans)
      ra.insert(ra.end(), s.ranges_m.begin(), s.ranges_m.end());
    for (const auto& s : b.lastOutput().scans)
      rb.insert(rb.end(), s.ranges_m.begin(), s.ranges_m.end());
    for (const auto& s : c.lastOutput().scans)
      rc.insert(rc.end(), s.ranges_m.begin(), s.ranges_m.end());
  }
  ASSERT_FALSE(ra.empty());
  ASSERT_EQ(ra.size(), rb.size());
  EXPECT_EQ(0, std::memcmp(ra.data(), rb.data(), ra.size() * sizeof(float)));  // bit-identical
  ASSERT_EQ(ra.size(), rc.size());
  EXPECT_NE(0, std::memcmp(ra.data(), rc.data(), ra.size() * sizeof(float)));  // other noise
  EXPECT_EQ(a.world().truth().pose.x, b.world().truth().pose.x);
}

TEST(Harness, CommandDrivesTheWorldAndTfFollowsTheWheelOdometry) {
  Harness h(corridor());
  const auto start = h.world().truth().pose;
  h.setCommandSource(forward);
  h.runFor(4.0);
  EXPECT_NEAR(h.timeS(), 4.0, 1e-9);
  EXPECT_EQ(h.steps(), 400u);
  const auto end = h.world().truth().pose;
  EXPECT_GT(end.x - start.x, 1.0);  // 0.3 m/s for 4 s, less the acceleration ramp
  EXPECT_LT(end.x - start.x, 1.21);
  EXPECT_NEAR(end.y, start.y, 0.05);
  EXPECT_NEAR(h.metrics().at("path_length_m"), end.x - start.x, 0.02);
  // odom -> base_footprint at the newest odometry equals that odometry's pose.
  const auto latest = h.tf().lookup("odom", "base_footprint", amr::tf::kLatestTime);
  ASSERT_TRUE(latest.ok());
  EXPECT_GT(latest.value().transform.translation.x(), 1.0);
  EXPECT_NEAR(latest.value().transform.translation.x(), end.x - start.x, 0.05);
  // Static mounts from the URDF are there.
  const auto lidar = h.tf().lookup("base_footprint", "lidar_front", amr::tf::kLatestTime);
  ASSERT_TRUE(lidar.ok());
  EXPECT_NEAR(lidar.value().transform.translation.x(), 0.336, 1e-6);
}

class Recorder : public amr::harness::Stage {
 public:
  Recorder(std::string name, std::vector<std::string>& log) : name_(std::move(name)), log_(log) {}
  std::string_view name() const override { return name_; }
  void onStep(const amr::harness::StepOutput& out, Harness& h) override {
    EXPECT_EQ(out.time_ns, h.timeNs());
    log_.push_back(name_);
    scans_ += out.scans.size();
    h.metrics()["scans_seen_" + name_] = static_cast<double>(scans_);
  }

 private:
  std::string name_;
  std::vector<std::string>& log_;
  std::size_t scans_ = 0;
};

TEST(Harness, StagesRunInOrderAfterEveryStepAndSeeEverySensorSample) {
  Harness h(corridor());
  std::vector<std::string> log;
  h.addStage(std::make_shared<Recorder>("fusion", log));
  h.addStage(std::make_shared<Recorder>("planner", log));
  h.runFor(1.0);
  ASSERT_EQ(log.size(), 200u);
  for (std::size_t i = 0; i < log.size(); i += 2) {
    EXPECT_EQ(log[i], "fusion");
    EXPECT_EQ(log[i + 1], "planner");
  }
  // Two lidars at lidar.rate_hz for 1 s (the second half a period early).
  const double expected = 2.0 * amr::simulation::WorldParams{}.lidar.rate_hz;
  EXPECT_NEAR(h.metrics().at("scans_seen_fusion"), expected, 2.0);
  EXPECT_THROW(h.addStage(nullptr), std::invalid_argument);
}

TEST(Harness, CollisionsAreCounted) {
  Harness h(corridor());
  h.setCommandSource([](double, const Harness&) { return amr::geometry::Twist2{0.0, 0.6, 0.0}; });
  h.runFor(8.0);  // sideways into the corridor wall
  EXPECT_EQ(h.metrics().at("collisions"), 1.0);
  EXPECT_TRUE(h.world().truth().in_collision);
}

TEST(Harness, BadConfigIsRefused) {
  HarnessConfig c = corridor();
  c.step_s = 0.0;
  EXPECT_THROW(Harness{c}, std::invalid_argument);
  c = corridor();
  c.scenario_file = "/nonexistent.yaml";
  EXPECT_ANY_THROW(Harness{c});
}

// Speed is a benchmark figure, printed here for the record; never asserted.
TEST(Harness, PrintsItsRealTimeFactor) {
  Harness h(corridor());
  h.setCommandSource(forward);
  const auto t0 = std::chrono::steady_clock::now();
  h.runFor(20.0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("harness: 20 s simulated (all sensors) in %.3f s: %.0fx real time\n", wall,
              20.0 / wall);
  EXPECT_EQ(h.steps(), 2000u);
}

}  // namespace
