// amr_bench_odom_fusion: cost of one odometry EKF update (wheel twist, IMU yaw rate, each with
// its prediction) and of one IMU sample through the orientation filter and the EKF.
// Target (issue 11): one EKF update <= 20 us on this machine.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "amr/fusion/odom_fusion.hpp"

namespace {

constexpr std::int64_t kPeriodNs = 10'000'000;

void BM_EkfWheelUpdate(benchmark::State& state) {
  amr::fusion::OdometryEkf ekf;
  std::int64_t t = 0;
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-4;
  for (auto _ : state) {
    t += kPeriodNs;
    benchmark::DoNotOptimize(ekf.updateWheelOdometry(t, {0.3, 0.1, 0.2}, &cov));
  }
}
BENCHMARK(BM_EkfWheelUpdate);

void BM_EkfImuUpdate(benchmark::State& state) {
  amr::fusion::OdometryEkf ekf;
  std::int64_t t = 0;
  for (auto _ : state) {
    t += kPeriodNs;
    benchmark::DoNotOptimize(ekf.updateImuYawRate(t, 0.2));
  }
}
BENCHMARK(BM_EkfImuUpdate);

void BM_FusionImuSample(benchmark::State& state) {
  amr::fusion::OdomFusion fusion;
  std::int64_t t = 0;
  const Eigen::Vector3d gyro(0.001, -0.002, 0.2);
  const Eigen::Vector3d accel(0.1, 0.05, 9.8);
  for (auto _ : state) {
    t += kPeriodNs;
    benchmark::DoNotOptimize(fusion.addImu(t, gyro, accel));
  }
}
BENCHMARK(BM_FusionImuSample);

}  // namespace
