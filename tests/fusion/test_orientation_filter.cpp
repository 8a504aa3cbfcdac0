#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "amr/fusion/orientation_filter.hpp"

namespace amr::fusion {
namespace {

constexpr double kG = 9.80665;
constexpr std::int64_t kImuPeriodNs = 10'000'000;  // 100 Hz

struct Noise {
  std::mt19937_64 rng{42};
  std::normal_distribution<double> n{0.0, 1.0};
  Eigen::Vector3d vec(double std) { return {std * n(rng), std * n(rng), std * n(rng)}; }
};

TEST(OrientationFilter, LevelsFromTheFirstAccelerometerSample) {
  OrientationFilter f;
  const Eigen::Vector3d accel = Eigen::Vector3d(1.0, -2.0, 9.5);
  ASSERT_EQ(f.update(0, Eigen::Vector3d::Zero(), accel), ImuSampleResult::kAccepted);
  EXPECT_TRUE(f.initialized());
  EXPECT_LT((f.upInImu() - accel.normalized()).norm(), 1e-9);
}

TEST(OrientationFilter, LearnsTheGyroBiasOnlyWhileTheWheelsAndTheAccelerometerSayStill) {
  OrientationFilter f;
  Noise noise;
  const Eigen::Vector3d bias(0.004, -0.002, 0.003);
  std::int64_t t = 0;
  // 10 s still: odometry zero at 50 Hz, gyro = bias + noise, accelerometer = g + noise.
  for (int i = 0; i < 1000; ++i, t += kImuPeriodNs) {
    if (i % 2 == 0) f.setWheelMotion(t, 0.0, 0.0);
    f.update(t, bias + noise.vec(0.003), Eigen::Vector3d(0, 0, kG) + noise.vec(0.02));
  }
  EXPECT_TRUE(f.still());
  ASSERT_TRUE(f.biasValid());
  EXPECT_LT((f.gyroBias() - bias).norm(), 5e-4) << f.gyroBias().transpose();
  const Eigen::Vector3d learned = f.gyroBias();
  // Driving: the wheels report motion; a turning gyro must not be taken for bias.
  for (int i = 0; i < 300; ++i, t += kImuPeriodNs) {
    if (i % 2 == 0) f.setWheelMotion(t, 0.0, 0.5);
    f.update(t, bias + Eigen::Vector3d(0, 0, 0.5) + noise.vec(0.003),
             Eigen::Vector3d(0, 0, kG) + noise.vec(0.02));
  }
  EXPECT_FALSE(f.still());
  EXPECT_EQ(f.gyroBias(), learned);
  EXPECT_NEAR(f.verticalRateRadps(), 0.5, 0.02);
}

TEST(OrientationFilter, WithoutOdometryTheRobotIsNeverStill) {
  OrientationFilter f;
  std::int64_t t = 0;
  for (int i = 0; i < 300; ++i, t += kImuPeriodNs)
    f.update(t, Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d(0, 0, kG));
  EXPECT_FALSE(f.still());
  EXPECT_FALSE(f.biasValid());
}

TEST(OrientationFilter, AVibratingAccelerometerIsNotStill) {
  OrientationFilter f;
  Noise noise;
  std::int64_t t = 0;
  for (int i = 0; i < 300; ++i, t += kImuPeriodNs) {
    f.setWheelMotion(t, 0.0, 0.0);
    f.update(t, Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d(0, 0, kG) + noise.vec(0.5));
  }
  EXPECT_FALSE(f.biasValid());
}

TEST(OrientationFilter, VerticalRateDoesNotDependOnTheMounting) {
  // IMU rolled 90 degrees: its y axis points up, so the base's yaw rate appears on y.
  OrientationFilter f;
  std::int64_t t = 0;
  for (int i = 0; i < 200; ++i, t += kImuPeriodNs)
    f.update(t, Eigen::Vector3d(0, 0.3, 0), Eigen::Vector3d(0, kG, 0));
  EXPECT_NEAR(f.verticalRateRadps(), 0.3, 1e-6);
}

TEST(OrientationFilter, DropsSamplesFromThePastAndNonFiniteOnes) {
  OrientationFilter f;
  f.update(1'000'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, kG));
  EXPECT_EQ(f.update(900'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, kG)),
            ImuSampleResult::kOutOfOrder);
  EXPECT_EQ(f.update(1'010'000'000, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d(0, 0, kG)),
            ImuSampleResult::kNonFinite);
  EXPECT_EQ(f.counters().out_of_order, 1u);
  EXPECT_EQ(f.counters().non_finite, 1u);
  EXPECT_EQ(f.counters().accepted, 1u);
  EXPECT_EQ(f.timeNs(), 1'000'000'000);
}

TEST(OrientationFilter, RejectsInvalidParameters) {
  OrientationFilterParams p;
  p.gain = -1.0;
  p.still_window_s = 0.0;
  EXPECT_EQ(p.validate().size(), 2u);
  EXPECT_THROW(OrientationFilter{p}, std::invalid_argument);
}

}  // namespace
}  // namespace amr::fusion
