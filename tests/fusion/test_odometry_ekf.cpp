#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "amr/fusion/odometry_ekf.hpp"
#include "amr/geometry/angles.hpp"

namespace amr::fusion {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// Constant body twist for `seconds`: wheels at 50 Hz (noisy), IMU yaw rate at 100 Hz with a bias.
struct Drive {
  OdometryEkf ekf;
  geometry::Twist2 truth{0.3, 0.1, 0.2};
  double gyro_bias = 0.003;
  std::mt19937_64 rng{3};
  std::normal_distribution<double> n{0.0, 1.0};
  std::int64_t t = 0;
  geometry::Pose2 true_pose;

  explicit Drive(const OdometryEkfParams& p = {}) : ekf(p) {}

  void run(double seconds) {
    const auto steps = static_cast<int>(seconds * 100.0);
    for (int i = 0; i < steps; ++i) {
      t += 10 * kMs;
      true_pose = true_pose * geometry::expSE2(truth, 0.01);
      ekf.updateImuYawRate(t, truth.wz + gyro_bias + 0.003 * n(rng));
      if (i % 2 == 0) {
        ekf.updateWheelOdometry(
            t, {truth.vx + 0.005 * n(rng), truth.vy + 0.005 * n(rng), truth.wz + 0.02 * n(rng)});
      }
    }
  }
};

OdometryEkfParams withWheelYawRate() {
  OdometryEkfParams p;
  p.use_wheel_yaw_rate = true;
  return p;
}

TEST(OdometryEkf, FollowsAnArcAndLearnsTheGyroBias) {
  Drive d(withWheelYawRate());
  d.run(30.0);
  const geometry::Pose2 p = d.ekf.pose();
  EXPECT_NEAR(p.x, d.true_pose.x, 0.05);
  EXPECT_NEAR(p.y, d.true_pose.y, 0.05);
  EXPECT_NEAR(geometry::angleDifference(p.yaw, d.true_pose.yaw), 0.0, 0.02);
  // Velocities follow the wheels (process noise of 1 m/s^2), within their noise.
  EXPECT_NEAR(d.ekf.twist().vx, 0.3, 0.02);
  EXPECT_NEAR(d.ekf.twist().vy, 0.1, 0.02);
  EXPECT_NEAR(d.ekf.twist().wz, 0.2, 0.01);
  EXPECT_NEAR(d.ekf.gyroBias(), 0.003, 0.001);
  EXPECT_EQ(d.ekf.wheelCounters().rejected_gate, 0u);
  // The covariance is the filter's own: symmetric, positive, grown in position.
  const Eigen::Matrix3d c = d.ekf.poseCovariance();
  EXPECT_LT((c - c.transpose()).norm(), 1e-12);
  EXPECT_GT(c(0, 0), 1e-6);
  EXPECT_GT(d.ekf.twistCovariance()(0, 0), 0.0);
}

TEST(OdometryEkf, GatesASlippingWheelAndCountsIt) {
  Drive d(withWheelYawRate());
  d.run(5.0);
  const auto before = d.ekf.state();
  // One wheel spins on a bump: the forward-kinematics twist jumps in vx and wz.
  d.t += 10 * kMs;
  const auto r = d.ekf.updateWheelOdometry(d.t, {0.3 + 0.4, 0.1 - 0.1, 0.2 + 0.6});
  EXPECT_EQ(r, MeasurementResult::kRejectedGate);
  EXPECT_EQ(d.ekf.wheelCounters().rejected_gate, 1u);
  EXPECT_GT(d.ekf.wheelCounters().last_mahalanobis2, 16.27);
  EXPECT_NEAR(d.ekf.state()(OdometryEkf::kVx), before(OdometryEkf::kVx), 0.01);
  EXPECT_NEAR(d.ekf.state()(OdometryEkf::kWz), before(OdometryEkf::kWz), 0.01);
  d.run(1.0);  // and the next normal samples are taken again
  EXPECT_EQ(d.ekf.wheelCounters().rejected_gate, 1u);
}

TEST(OdometryEkf, APersistentChangeIsTakenAfterMaxConsecutiveRejections) {
  OdometryEkfParams p;
  p.max_consecutive_rejections = 10;
  p.accel_noise_mps2 = 0.05;  // slow enough that the gate does not open by itself
  Drive d(p);
  d.run(5.0);
  // The robot really changed speed, but the IMU is off: the wheels alone must get through.
  OdometryEkf& ekf = d.ekf;
  for (int i = 0; i < 30; ++i) {
    d.t += 20 * kMs;
    ekf.updateWheelOdometry(d.t, {1.5, 0.1, 0.2});
  }
  EXPECT_EQ(ekf.wheelCounters().rejected_gate, 9u);
  EXPECT_GE(ekf.wheelCounters().forced, 1u);
  EXPECT_NEAR(ekf.twist().vx, 1.5, 0.05);
}

TEST(OdometryEkf, DropsMeasurementsFromThePastAndCountsThem) {
  Drive d;
  d.run(2.0);
  const auto before = d.ekf.state();
  const std::int64_t now = d.ekf.timeNs();
  EXPECT_EQ(d.ekf.updateImuYawRate(now - 200 * kMs, 5.0), MeasurementResult::kDroppedOld);
  EXPECT_EQ(d.ekf.updateWheelOdometry(now - 100 * kMs, {0.0, 0.0, 0.0}),
            MeasurementResult::kDroppedOld);
  EXPECT_EQ(d.ekf.imuCounters().dropped_old, 1u);
  EXPECT_EQ(d.ekf.wheelCounters().dropped_old, 1u);
  EXPECT_EQ(d.ekf.state(), before);
  EXPECT_EQ(d.ekf.timeNs(), now);
  // Slightly late (within max_measurement_age_s) is applied at the filter time.
  EXPECT_EQ(d.ekf.updateImuYawRate(now - 10 * kMs, 0.203), MeasurementResult::kAccepted);
  EXPECT_EQ(d.ekf.timeNs(), now);
  EXPECT_FALSE(d.ekf.predict(now - 1));
}

TEST(OdometryEkf, RejectsNonFiniteMeasurements) {
  Drive d;
  d.run(1.0);
  const auto before = d.ekf.state();
  d.t += 10 * kMs;
  EXPECT_EQ(d.ekf.updateImuYawRate(d.t, NAN), MeasurementResult::kDroppedNonFinite);
  EXPECT_EQ(d.ekf.updateWheelOdometry(d.t, {INFINITY, 0.0, 0.0}),
            MeasurementResult::kDroppedNonFinite);
  const Eigen::Matrix3d bad = Eigen::Matrix3d::Constant(NAN);
  EXPECT_EQ(d.ekf.updateWheelOdometry(d.t, {0.3, 0.1, 0.2}, &bad),
            MeasurementResult::kDroppedNonFinite);
  EXPECT_EQ(d.ekf.imuCounters().dropped_non_finite, 1u);
  EXPECT_EQ(d.ekf.wheelCounters().dropped_non_finite, 2u);
  EXPECT_EQ(d.ekf.state(), before);
  EXPECT_TRUE(d.ekf.state().allFinite());
}

TEST(OdometryEkf, WithoutWheelYawRateTheGyroAloneTurns) {
  Drive d;  // the default
  d.gyro_bias = 0.0;
  d.run(10.0);
  EXPECT_NEAR(geometry::angleDifference(d.ekf.pose().yaw, d.true_pose.yaw), 0.0, 0.01);
  EXPECT_EQ(d.ekf.gyroBias(), 0.0);
}

TEST(OdometryEkf, RejectsInvalidParameters) {
  OdometryEkfParams p;
  p.accel_noise_mps2 = 0.0;
  p.wheel_gate_chi2 = NAN;
  p.max_consecutive_rejections = -1;
  EXPECT_EQ(p.validate().size(), 3u);
  EXPECT_THROW(OdometryEkf{p}, std::invalid_argument);
}

}  // namespace
}  // namespace amr::fusion
