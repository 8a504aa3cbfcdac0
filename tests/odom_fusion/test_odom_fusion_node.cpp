// amr_odom_fusion as a process next to amr_simulator (its odom tf off): /odometry/filtered with a
// positive-definite covariance that grows over a drive, odom -> base_footprint on /tf from the
// fusion node and equal to /odometry/filtered, and bad input (an IMU sample from the past, NaN,
// a wrong frame) dropped and counted on /diagnostics while the node keeps running.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using Clock = std::chrono::steady_clock;

const std::string kImuFrame = "camera_front_imu_frame";  // the simulator's

std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

double yawOf(const amr::msg::Quaternion& q) {
  return 2.0 * std::atan2(q.z, q.w);
}

struct Filtered {
  std::int64_t stamp_ns;
  double x, y, yaw;
  Eigen::Matrix<double, 6, 6> pose_cov;
};

struct OdomTf {
  std::int64_t stamp_ns;
  double x, y, yaw;
};

// Everything the test node sees of the graph.
class Probe {
 public:
  Probe() {
    amr::NodeOptions o;
    o.name = amr::test::unique("odom_fusion_probe");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<amr::Node>(o);
    clock_sub_ = node->createSubscription(
        amr::topics::kClock, [this](const amr::msg::Clock& c, const amr::dds::SampleInfo&) {
          clock_ns = amr::toNanoseconds(c.clock);
        });
    filtered_sub_ = node->createSubscription(
        amr::topics::kOdometryFiltered,
        [this](const amr::msg::Odometry& m, const amr::dds::SampleInfo&) {
          Filtered f{};
          f.stamp_ns = amr::toNanoseconds(m.header.stamp);
          f.x = m.pose.pose.position.x;
          f.y = m.pose.pose.position.y;
          f.yaw = yawOf(m.pose.pose.orientation);
          for (int r = 0; r < 6; ++r)
            for (int c = 0; c < 6; ++c)
              f.pose_cov(r, c) = m.pose.covariance[6 * r + c];
          filtered_frames = std::string(amr::dds::view(m.header.frame_id)) + " -> " +
                            std::string(amr::dds::view(m.child_frame_id));
          filtered.push_back(f);
        });
    tf_sub_ = node->createSubscription(
        amr::topics::kTf, [this](const amr::msg::TFMessage& m, const amr::dds::SampleInfo&) {
          for (const auto& t : amr::dds::view(m.transforms)) {
            if (std::string(amr::dds::view(t.header.frame_id)) != "odom" ||
                std::string(amr::dds::view(t.child_frame_id)) != "base_footprint")
              continue;
            odom_tf.push_back({amr::toNanoseconds(t.header.stamp), t.transform.translation.x,
                               t.transform.translation.y, yawOf(t.transform.rotation)});
          }
        });
    diag_sub_ = node->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          amr::test::forEachStatus(
              a, "odom_fusion: ", [this](const std::string& task, amr::test::DiagnosticCopy s) {
                diagnostics[task] = std::move(s.values);
              });
        });
    cmd_pub_ = node->createPublisher(amr::topics::kCmdVel);
    imu_pub_ = node->createPublisher(amr::topics::kImu);
    odom_pub_ = node->createPublisher(amr::topics::kOdom);
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil(*node, done, timeout, each);
  }

  void sendCmd(double vx) {
    amr::msg::Twist t{};
    t.linear.x = vx;
    cmd_pub_->publish(t);
  }

  void sendImu(std::int64_t stamp_ns, double gyro_z, const std::string& frame) {
    amr::msg::Imu m{};
    m.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(m.header.frame_id, frame);
    m.orientation.w = 1.0;
    m.orientation_covariance[0] = -1.0;
    m.angular_velocity.z = gyro_z;
    m.linear_acceleration.z = 9.80665;
    imu_pub_->publish(m);
  }

  void sendOdom(std::int64_t stamp_ns, const std::string& frame, const std::string& child) {
    amr::msg::Odometry m{};
    m.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(m.header.frame_id, frame);
    amr::dds::borrow(m.child_frame_id, child);
    m.pose.pose.orientation.w = 1.0;
    odom_pub_->publish(m);
  }

  // A counter of status "odom_fusion: <status>", or -1 while not seen.
  long long counter(const std::string& status, const std::string& key) const {
    const auto s = diagnostics.find(status);
    if (s == diagnostics.end()) return -1;
    const auto v = s->second.find(key);
    return v == s->second.end() ? -1 : std::stoll(v->second);
  }

  std::unique_ptr<amr::Node> node;
  std::int64_t clock_ns = -1;
  std::vector<Filtered> filtered;
  std::string filtered_frames;
  std::vector<OdomTf> odom_tf;
  std::map<std::string, std::map<std::string, std::string>> diagnostics;

 private:
  std::shared_ptr<amr::dds::Subscription<amr::msg::Clock>> clock_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Odometry>> filtered_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::TFMessage>> tf_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Twist>> cmd_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Imu>> imu_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Odometry>> odom_pub_;
};

// The simulator without cameras and lidars (this test needs the IMU and the encoders) and with
// its odom tf off, as in a launch file that runs the fusion.
std::unique_ptr<ChildProcess> startSimulator() {
  return std::make_unique<ChildProcess>(
      amr::test::binDir() + "/amr_simulator",
      std::vector<std::string>{"--name", "simulator", "--params-file",
                               source("config/params/sim.yaml"), "--param", "camera.enabled:=false",
                               "--param", "lidar.enabled:=false", "--param",
                               "publish_odom_tf:=false", "--rate", "4"});
}

std::unique_ptr<ChildProcess> startFusion() {
  return std::make_unique<ChildProcess>(
      amr::test::binDir() + "/amr_odom_fusion",
      std::vector<std::string>{"--name", "odom_fusion", "--param", "use_sim_time:=true", "--param",
                               "diagnostics_period_s:=0.5"});
}

bool positiveDefinite(const Eigen::Matrix<double, 6, 6>& m) {
  if (!m.allFinite() || !m.isApprox(m.transpose(), 1e-9)) return false;
  return Eigen::LLT<Eigen::Matrix<double, 6, 6>>(m).info() == Eigen::Success;
}

TEST(OdomFusionNode, FilteredOdometryHasAGrowingCovarianceAndTheTfMatchesIt) {
  Probe probe;
  auto sim = startSimulator();
  auto fusion = startFusion();
  ASSERT_TRUE(probe.spinUntil([&] { return probe.filtered.size() >= 20; }, 15s))
      << sim->output() << fusion->output();
  EXPECT_EQ(probe.filtered_frames, "odom -> base_footprint");
  const Filtered at_rest = probe.filtered.back();
  EXPECT_TRUE(positiveDefinite(at_rest.pose_cov)) << at_rest.pose_cov;
  EXPECT_NEAR(at_rest.x, 0.0, 0.01);

  // 0.3 m/s forward for 2 s of sim time.
  const std::int64_t t0 = probe.clock_ns;
  auto last_send = Clock::now() - 1s;
  probe.spinUntil([&] { return probe.clock_ns - t0 > 2'000'000'000; }, 15s,
                  [&] {
                    if (Clock::now() - last_send > 20ms) {
                      probe.sendCmd(0.3);
                      last_send = Clock::now();
                    }
                  });
  probe.spinUntil([] { return false; }, 200ms);
  const Filtered driven = probe.filtered.back();
  EXPECT_GT(driven.x, 0.3) << "the fused pose follows the drive";
  EXPECT_LT(driven.x, 0.7);
  EXPECT_NEAR(driven.y, 0.0, 0.05);
  EXPECT_TRUE(positiveDefinite(driven.pose_cov)) << driven.pose_cov;
  std::printf(
      "pose std at rest x %.4f m y %.4f m yaw %.4f rad; after 2 s at 0.3 m/s x %.4f m y "
      "%.4f m yaw %.4f rad\n",
      std::sqrt(at_rest.pose_cov(0, 0)), std::sqrt(at_rest.pose_cov(1, 1)),
      std::sqrt(at_rest.pose_cov(5, 5)), std::sqrt(driven.pose_cov(0, 0)),
      std::sqrt(driven.pose_cov(1, 1)), std::sqrt(driven.pose_cov(5, 5)));
  // Dead reckoning in odom: nothing observes the position, so its variance never shrinks and
  // grows over the drive (with time, as much standing as driving: the velocity noise is
  // integrated either way).
  EXPECT_GT(driven.pose_cov(0, 0), 2.0 * at_rest.pose_cov(0, 0));
  EXPECT_GT(driven.pose_cov(1, 1), 2.0 * at_rest.pose_cov(1, 1));
  for (std::size_t i = 1; i < probe.filtered.size(); ++i) {
    const auto& a = probe.filtered[i - 1].pose_cov;
    const auto& b = probe.filtered[i].pose_cov;
    ASSERT_GE(b(0, 0), a(0, 0) * (1.0 - 1e-9)) << "sample " << i;
    ASSERT_GE(b(1, 1), a(1, 1) * (1.0 - 1e-9)) << "sample " << i;
  }

  // Every odom -> base_footprint on /tf is a /odometry/filtered pose at the same stamp.
  std::map<std::int64_t, const Filtered*> by_stamp;
  for (const auto& f : probe.filtered)
    by_stamp[f.stamp_ns] = &f;
  ASSERT_GE(probe.odom_tf.size(), 50U);
  std::size_t matched = 0;
  for (const auto& t : probe.odom_tf) {
    const auto it = by_stamp.find(t.stamp_ns);
    if (it == by_stamp.end()) continue;  // its /odometry/filtered sample may have been lost
    ++matched;
    EXPECT_NEAR(t.x, it->second->x, 1e-9);
    EXPECT_NEAR(t.y, it->second->y, 1e-9);
    EXPECT_NEAR(t.yaw, it->second->yaw, 1e-9);
  }
  EXPECT_GE(matched, probe.odom_tf.size() * 9 / 10);

  // The transform is the fusion node's: with it stopped (cleanly), no odom tf comes any more.
  fusion->signal(SIGTERM);
  EXPECT_EQ(fusion->wait(10s), 0) << fusion->output();
  probe.spinUntil([] { return false; }, 300ms);
  const std::size_t after_stop = probe.odom_tf.size();
  probe.spinUntil([] { return false; }, 1000ms);
  EXPECT_EQ(probe.odom_tf.size(), after_stop) << "someone else publishes odom -> base_footprint";
}

TEST(OdomFusionNode, BadInputIsDroppedAndCountedAndTheNodeKeepsRunning) {
  Probe probe;
  auto sim = startSimulator();
  auto fusion = startFusion();
  ASSERT_TRUE(probe.spinUntil(
      [&] { return probe.counter("/imu", "received") > 50 && probe.clock_ns > 0; }, 15s))
      << sim->output() << fusion->output();
  ASSERT_EQ(probe.counter("/imu", "dropped_old"), 0);
  ASSERT_EQ(probe.counter("/imu", "dropped_non_finite"), 0);
  ASSERT_EQ(probe.counter("/odom", "dropped_wrong_frame"), 0);

  // An IMU sample from 5 s ago, one with NaN, an /odom sample in the wrong child frame.
  probe.sendImu(probe.clock_ns - 5'000'000'000, 0.0, kImuFrame);
  probe.sendImu(probe.clock_ns, NAN, kImuFrame);
  probe.sendOdom(probe.clock_ns, "odom", "base_link");
  ASSERT_TRUE(probe.spinUntil(
      [&] {
        return probe.counter("/imu", "dropped_old") >= 1 &&
               probe.counter("/imu", "dropped_non_finite") >= 1 &&
               probe.counter("/odom", "dropped_wrong_frame") >= 1;
      },
      10s))
      << fusion->output();
  EXPECT_EQ(probe.counter("/imu", "dropped_old"), 1);
  EXPECT_EQ(probe.counter("/imu", "dropped_non_finite"), 1);
  EXPECT_EQ(probe.counter("/odom", "dropped_wrong_frame"), 1);

  // Still running and still publishing.
  EXPECT_FALSE(fusion->wait(0ms).has_value()) << fusion->output();
  const std::size_t before = probe.filtered.size();
  ASSERT_TRUE(probe.spinUntil([&] { return probe.filtered.size() >= before + 20; }, 10s))
      << fusion->output();
  EXPECT_TRUE(positiveDefinite(probe.filtered.back().pose_cov));
  EXPECT_TRUE(std::isfinite(probe.filtered.back().x));
}

}  // namespace
