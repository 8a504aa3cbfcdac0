#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "amr/kinematics/limits.hpp"

namespace amr::kinematics {
namespace {

constexpr double kRel = 1e-12;  // tolerance on "within limit" after a floating-point scale

MecanumKinematics kinematics() {
  return MecanumKinematics(MecanumGeometry{.wheel_radius_m = 0.08,
                                           .half_length_m = 0.2315,
                                           .half_width_m = 0.208,
                                           .roller_angle_rad = 0.78539816339744830962});
}

VelocityLimits limits() {
  return {.max_vx_mps = 2.0,
          .max_vy_mps = 1.5,
          .max_wz_radps = 3.0,
          .max_wheel_speed_radps = 10.0,
          .max_accel_x_mps2 = 1.0,
          .max_accel_y_mps2 = 0.5,
          .max_accel_wz_radps2 = 2.0};
}

void expectWithinLimits(const Twist2& t, const VelocityLimits& l, const MecanumKinematics& kin) {
  EXPECT_LE(std::abs(t.vx), l.max_vx_mps * (1 + kRel));
  EXPECT_LE(std::abs(t.vy), l.max_vy_mps * (1 + kRel));
  EXPECT_LE(std::abs(t.wz), l.max_wz_radps * (1 + kRel));
  EXPECT_LE(kin.inverse(t).cwiseAbs().maxCoeff(), l.max_wheel_speed_radps * (1 + kRel));
}

void expectSameDirection(const Twist2& out, const Twist2& in) {
  // Parallel vectors: every cross ratio vanishes, and they point the same way.
  EXPECT_NEAR(out.vx * in.vy - out.vy * in.vx, 0.0, 1e-12);
  EXPECT_NEAR(out.vx * in.wz - out.wz * in.vx, 0.0, 1e-12);
  EXPECT_NEAR(out.vy * in.wz - out.wz * in.vy, 0.0, 1e-12);
  EXPECT_GE(out.vx * in.vx + out.vy * in.vy + out.wz * in.wz, 0.0);
}

TEST(VelocityLimits, Validate) {
  EXPECT_TRUE(VelocityLimits{}.validate().empty());
  VelocityLimits unlimited;
  unlimited.max_wheel_speed_radps = INFINITY;
  EXPECT_TRUE(unlimited.validate().empty());
  VelocityLimits bad;
  bad.max_vx_mps = 0.0;
  bad.max_accel_wz_radps2 = NAN;
  bad.max_wheel_speed_radps = -1.0;
  EXPECT_EQ(bad.validate().size(), 3u);
}

TEST(LimitTwist, WithinLimitsIsUntouched) {
  const MecanumKinematics kin = kinematics();
  const Twist2 twist{0.3, -0.2, 0.5};
  const LimitResult result = limitTwist(twist, limits(), kin);
  EXPECT_EQ(result.twist, twist);
  EXPECT_DOUBLE_EQ(result.scale, 1.0);
  EXPECT_FALSE(result.limited);
  EXPECT_FALSE(result.non_finite_input);
}

TEST(LimitTwist, WheelLimitScalesTheWholeTwist) {
  const MecanumKinematics kin = kinematics();
  // Every axis is within its own limit but the front-right wheel needs
  // (0.6 + 0.5 + 0.4395) / 0.08 = 19.24375 rad/s > 10.
  const Twist2 twist{0.6, 0.5, 1.0};
  ASSERT_GT(kin.inverse(twist)[kFrontRight], 19.0);
  const LimitResult result = limitTwist(twist, limits(), kin);
  EXPECT_TRUE(result.limited);
  EXPECT_NEAR(result.scale, 10.0 / 19.24375, 1e-12);
  expectWithinLimits(result.twist, limits(), kin);
  expectSameDirection(result.twist, twist);
  EXPECT_NEAR(result.twist.vx / result.twist.vy, 0.6 / 0.5, 1e-12);
  EXPECT_NEAR(result.twist.vx / result.twist.wz, 0.6 / 1.0, 1e-12);
  // The binding wheel ends exactly at its limit: the factor is as large as allowed.
  EXPECT_NEAR(kin.inverse(result.twist).cwiseAbs().maxCoeff(), 10.0, 1e-12);
}

TEST(LimitTwist, AxisLimitScalesTheOtherAxesToo) {
  const MecanumKinematics kin = kinematics();
  VelocityLimits l = limits();
  l.max_wheel_speed_radps = INFINITY;
  const Twist2 twist{4.0, 0.5, -1.0};  // vx is twice its limit
  const LimitResult result = limitTwist(twist, l, kin);
  EXPECT_NEAR(result.scale, 0.5, 1e-15);
  EXPECT_NEAR(result.twist.vx, 2.0, 1e-15);
  EXPECT_NEAR(result.twist.vy, 0.25, 1e-15);  // not clipped per axis: scaled with vx
  EXPECT_NEAR(result.twist.wz, -0.5, 1e-15);
}

TEST(LimitTwist, RandomTwistsRespectEveryLimitAndKeepDirection) {
  const MecanumKinematics kin = kinematics();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> v(-5.0, 5.0);
  for (int i = 0; i < 1000; ++i) {
    const Twist2 twist{v(rng), v(rng), v(rng)};
    const LimitResult result = limitTwist(twist, limits(), kin);
    expectWithinLimits(result.twist, limits(), kin);
    expectSameDirection(result.twist, twist);
    EXPECT_GT(result.scale, 0.0);
    EXPECT_LE(result.scale, 1.0);
  }
}

TEST(LimitTwist, NonFiniteInputGivesZeroAndAFlag) {
  const MecanumKinematics kin = kinematics();
  for (const Twist2& bad :
       {Twist2{NAN, 0.0, 0.0}, Twist2{0.0, INFINITY, 0.0}, Twist2{0.1, 0.1, -INFINITY}}) {
    const LimitResult result = limitTwist(bad, limits(), kin);
    EXPECT_TRUE(result.non_finite_input);
    EXPECT_EQ(result.twist, Twist2{});
    EXPECT_TRUE(result.twist.isFinite());
  }
}

TEST(LimitAcceleration, ScalesTheChangeByOneFactor) {
  const Twist2 previous{0.2, 0.0, 0.0};
  const Twist2 desired{1.2, 0.5, -1.0};
  const double dt_s = 0.1;
  const LimitResult result = limitAcceleration(previous, desired, limits(), dt_s);
  // Allowed changes: 0.1 m/s, 0.05 m/s, 0.2 rad/s. Requested: 1.0, 0.5, -1.0. Both x and y need
  // a factor of 0.1, wz only 0.2, so 0.1 wins.
  EXPECT_TRUE(result.limited);
  EXPECT_NEAR(result.scale, 0.1, 1e-15);
  EXPECT_NEAR(result.twist.vx, 0.3, 1e-15);
  EXPECT_NEAR(result.twist.vy, 0.05, 1e-15);
  EXPECT_NEAR(result.twist.wz, -0.1, 1e-15);
  expectSameDirection(result.twist - previous, desired - previous);
}

TEST(LimitAcceleration, ReachesTheTargetExactlyAndStaysThere) {
  Twist2 current{};
  const Twist2 desired{0.5, -0.3, 0.8};
  const double dt_s = 0.02;
  int steps = 0;
  while (!(current == desired) && steps < 1000) {
    const LimitResult result = limitAcceleration(current, desired, limits(), dt_s);
    const Twist2 change = result.twist - current;
    EXPECT_LE(std::abs(change.vx), limits().max_accel_x_mps2 * dt_s * (1 + kRel));
    EXPECT_LE(std::abs(change.vy), limits().max_accel_y_mps2 * dt_s * (1 + kRel));
    EXPECT_LE(std::abs(change.wz), limits().max_accel_wz_radps2 * dt_s * (1 + kRel));
    current = result.twist;
    ++steps;
  }
  EXPECT_EQ(current, desired);
  // vy is the slowest axis: 0.3 m/s at 0.5 m/s^2 takes 0.6 s = 30 steps (+1 for rounding).
  EXPECT_GE(steps, 30);
  EXPECT_LE(steps, 31);
  EXPECT_FALSE(limitAcceleration(desired, desired, limits(), dt_s).limited);
}

TEST(LimitAcceleration, ChainedWithLimitTwistRespectsBoth) {
  const MecanumKinematics kin = kinematics();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> v(-4.0, 4.0);
  Twist2 previous{};
  for (int i = 0; i < 500; ++i) {
    const Twist2 target = limitTwist({v(rng), v(rng), v(rng)}, limits(), kin).twist;
    const Twist2 next = limitAcceleration(previous, target, limits(), 0.05).twist;
    expectWithinLimits(next, limits(), kin);
    previous = next;
  }
}

TEST(LimitAcceleration, BadInputIsFlagged) {
  const Twist2 previous{0.5, 0.0, 0.0};
  const LimitResult nan_desired = limitAcceleration(previous, {NAN, 0.0, 0.0}, limits(), 0.1);
  EXPECT_TRUE(nan_desired.non_finite_input);
  EXPECT_EQ(nan_desired.twist, Twist2{});
  const LimitResult nan_previous = limitAcceleration({0.0, NAN, 0.0}, previous, limits(), 0.1);
  EXPECT_TRUE(nan_previous.non_finite_input);
  EXPECT_EQ(nan_previous.twist, Twist2{});
  const LimitResult nan_dt = limitAcceleration(previous, previous, limits(), NAN);
  EXPECT_TRUE(nan_dt.non_finite_input);
  EXPECT_TRUE(nan_dt.twist.isFinite());
  for (const double dt_s : {0.0, -0.1}) {
    const LimitResult result = limitAcceleration(previous, {1.0, 1.0, 1.0}, limits(), dt_s);
    EXPECT_TRUE(result.invalid_dt);
    EXPECT_EQ(result.twist, previous);
  }
}

TEST(LimitJerk, RampsTheAccelerationAndArrivesWithoutRinging) {
  // Step from rest to (0.8, 0.4, 0): accel <= (1.0, 0.5) m/s^2, jerk <= 5 m/s^3, dt 0.05 s.
  // Every step changes the acceleration by at most j * dt = 0.25 per axis, the acceleration
  // never exceeds its limits, vx:vy stays 2:1 (previous and desired are parallel), and the
  // command settles on the target: the braking bound keeps the overshoot below j * dt^2.
  const VelocityLimits l = limits();
  const JerkLimits j{.max_jerk_x_mps3 = 5.0, .max_jerk_y_mps3 = 5.0, .max_jerk_wz_radps3 = 5.0};
  const Twist2 desired{0.8, 0.4, 0.0};
  Twist2 v;
  Twist2 a;
  constexpr double kDt = 0.05;
  for (int i = 0; i < 200; ++i) {
    const JerkLimitResult r = limitJerk(v, a, desired, l, j, kDt);
    EXPECT_LE(std::abs(r.acceleration.vx - a.vx), 5.0 * kDt + 1e-12) << i;
    EXPECT_LE(std::abs(r.acceleration.vy - a.vy), 5.0 * kDt + 1e-12) << i;
    EXPECT_LE(std::abs(r.acceleration.vx), l.max_accel_x_mps2 + 1e-12) << i;
    EXPECT_LE(std::abs(r.acceleration.vy), l.max_accel_y_mps2 + 1e-12) << i;
    EXPECT_NEAR(r.twist.vx, 2.0 * r.twist.vy, 1e-12) << i;
    EXPECT_LE(r.twist.vx, desired.vx + 5.0 * kDt * kDt) << i;
    v = r.twist;
    a = r.acceleration;
  }
  EXPECT_EQ(v, desired);  // bit-exact once unlimited
  // The first step moves the acceleration by exactly j * dt on the binding axis (y: the wanted
  // 8 m/s^2 on vy is cut to 0.5 by the acceleration limit, vx's to 1.0; jerk 0.25 / dt on both
  // then binds x and y alike, one factor): a = (0.25, 0.125).
  const JerkLimitResult first = limitJerk({}, {}, desired, l, j, kDt);
  EXPECT_NEAR(first.acceleration.vx, 0.25, 1e-12);
  EXPECT_NEAR(first.acceleration.vy, 0.125, 1e-12);
  EXPECT_TRUE(first.limited);
}

TEST(LimitJerk, BadInputIsFlagged) {
  const JerkLimits j;
  EXPECT_TRUE(j.validate().empty());
  EXPECT_EQ(JerkLimits{.max_jerk_x_mps3 = 0.0}.validate().size(), 1U);
  const JerkLimitResult nan = limitJerk({}, {}, {std::nan(""), 0, 0}, limits(), j, 0.05);
  EXPECT_TRUE(nan.non_finite_input);
  EXPECT_EQ(nan.twist, Twist2{});
  const JerkLimitResult bad_dt = limitJerk({0.1, 0, 0}, {}, {1, 0, 0}, limits(), j, 0.0);
  EXPECT_TRUE(bad_dt.invalid_dt);
  EXPECT_EQ(bad_dt.twist, (Twist2{0.1, 0, 0}));
}

}  // namespace
}  // namespace amr::kinematics
