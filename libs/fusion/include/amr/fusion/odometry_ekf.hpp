// Planar odometry EKF for a Mecanum base: state [x, y, yaw, vx, vy, wz, gyro_bias] in the odom
// frame (velocities in the body frame), a constant-velocity model, and two measurements: the
// wheel-odometry body twist (vx, vy measured, not assumed 0: Mecanum) and the IMU yaw rate
// (wz + gyro_bias). gyro_bias is what is left of the IMU bias after the orientation filter's
// still-time estimate; only with use_wheel_yaw_rate does wheel wz observe it while moving.
//
// Every update passes a Mahalanobis gate (chi-square threshold per measurement); rejections are
// counted, and after max_consecutive_rejections in a row the measurement is taken anyway and the
// covariance widened, so a filter that became over-confident cannot lock itself out (a
// permanent-rejection failure robot_localization's users report). Measurements older than the
// filter time by more than max_measurement_age_s and non-finite ones are dropped and counted.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amr/geometry/se2.hpp"

namespace amr::fusion {

struct OdometryEkfParams {
  // Process noise: white accelerations driving the velocity random walks.
  double accel_noise_mps2 = 1.0;              // on vx and vy
  double angular_accel_noise_radps2 = 2.0;    // on wz
  double gyro_bias_walk_radps_sqrt_s = 2e-5;  // bias random walk; 0 freezes the bias state
  // Measurement noise (standard deviations; a reported covariance is added to these floors).
  double wheel_linear_std_mps = 0.01;
  double wheel_angular_std_radps = 0.03;
  // A Mecanum base's wheel yaw rate is systematically off (roller slip, effective radii), so by
  // default the yaw rate comes from the IMU, whose bias the orientation filter learns at every
  // stop; the bias state is then fixed at 0. true: fuse it, and the bias state learns from it.
  bool use_wheel_yaw_rate = false;
  double imu_yaw_rate_std_radps = 0.005;
  // Mahalanobis gates (squared distance; chi-square, p = 0.001: 3 dof 16.27, 1 dof 10.83).
  double wheel_gate_chi2 = 16.27;
  double imu_gate_chi2 = 10.83;
  int max_consecutive_rejections = 50;  // then accept and widen (0: never force)
  // Measurements older than the filter time by more than this are dropped; within it they are
  // applied at the filter time (at 50-100 Hz inputs the error is below the noise).
  double max_measurement_age_s = 0.05;
  double max_predict_step_s = 0.02;  // longer predictions are cut into steps of at most this
  // Initial standard deviations (the odom frame starts at the robot: the pose is known).
  double initial_pose_std_m = 1e-3;
  double initial_yaw_std_rad = 1e-3;
  double initial_velocity_std_mps = 0.1;
  double initial_yaw_rate_std_radps = 0.1;
  double initial_gyro_bias_std_radps = 0.005;

  std::vector<std::string> validate() const;
};

enum class MeasurementResult { kAccepted, kForced, kRejectedGate, kDroppedOld, kDroppedNonFinite };
const char* toString(MeasurementResult result);

struct MeasurementCounters {
  std::uint64_t accepted = 0;
  std::uint64_t forced = 0;         // taken after max_consecutive_rejections
  std::uint64_t rejected_gate = 0;  // Mahalanobis outliers (a slipping wheel)
  std::uint64_t dropped_old = 0;
  std::uint64_t dropped_non_finite = 0;
  double last_mahalanobis2 = 0.0;
};

class OdometryEkf {
 public:
  static constexpr int kN = 7;
  enum Index { kX = 0, kY, kYaw, kVx, kVy, kWz, kBias };
  using State = Eigen::Matrix<double, kN, 1>;
  using Covariance = Eigen::Matrix<double, kN, kN>;

  // Throws std::invalid_argument when params.validate() reports errors.
  explicit OdometryEkf(const OdometryEkfParams& params = {});

  // Back to the initial state; the next measurement starts the filter clock.
  void reset();
  // Predicts to t_ns; false (nothing done) when t_ns is older than the filter time. Before the
  // first measurement it only sets the filter time.
  bool predict(std::int64_t t_ns);
  // Body twist from the wheels; reported_covariance (vx, vy, wz), if given, adds to the floors.
  MeasurementResult updateWheelOdometry(std::int64_t t_ns, const geometry::Twist2& twist,
                                        const Eigen::Matrix3d* reported_covariance = nullptr);
  // IMU yaw rate (rad/s, already corrected by the orientation filter's bias); variance adds to
  // imu_yaw_rate_std_radps^2.
  MeasurementResult updateImuYawRate(std::int64_t t_ns, double yaw_rate_radps,
                                     double variance = 0.0);

  bool started() const { return started_; }
  std::int64_t timeNs() const { return time_ns_; }
  const State& state() const { return x_; }
  const Covariance& covariance() const { return P_; }
  geometry::Pose2 pose() const;
  geometry::Twist2 twist() const;
  Eigen::Matrix3d poseCovariance() const;   // x, y, yaw
  Eigen::Matrix3d twistCovariance() const;  // vx, vy, wz
  double gyroBias() const { return x_(kBias); }
  const MeasurementCounters& wheelCounters() const { return wheel_; }
  const MeasurementCounters& imuCounters() const { return imu_; }

 private:
  template <int M>
  MeasurementResult update(std::int64_t t_ns, const Eigen::Matrix<double, M, 1>& z,
                           const Eigen::Matrix<double, M, kN>& H,
                           const Eigen::Matrix<double, M, M>& R, double gate_chi2,
                           MeasurementCounters& counters, int& consecutive);
  void predictStep(double dt_s);
  MeasurementResult admit(std::int64_t t_ns, bool finite, MeasurementCounters& counters);

  OdometryEkfParams params_;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Zero();
  std::int64_t time_ns_ = 0;
  bool started_ = false;
  int wheel_consecutive_ = 0;
  int imu_consecutive_ = 0;
  MeasurementCounters wheel_;
  MeasurementCounters imu_;
};

}  // namespace amr::fusion
