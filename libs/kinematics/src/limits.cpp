#include "amr/kinematics/limits.hpp"

#include <algorithm>
#include <cmath>

namespace amr::kinematics {
namespace {

// Largest factor s <= current keeping |s * value| <= limit.
double shrink(double current, double value, double limit) {
  const double magnitude = std::abs(value);
  if (magnitude <= limit) return current;
  return std::min(current, limit / magnitude);
}

// Largest acceleration that steps of j * dt can bring to zero within the velocity error e:
// a^2 / (2 j) + a dt / 2 <= |e| (the continuous bound sqrt(2 j |e|) plus the discrete half step).
double brakingBound(double error, double jerk, double dt_s) {
  const double half = 0.5 * dt_s;
  return jerk * (std::sqrt(half * half + 2.0 * std::abs(error) / jerk) - half);
}

LimitResult nonFinite() {
  LimitResult result;
  result.scale = 0.0;
  result.non_finite_input = true;
  return result;
}

}  // namespace

std::vector<std::string> VelocityLimits::validate() const {
  std::vector<std::string> errors;
  const auto check = [&errors](double value, const char* name) {
    // +inf is allowed on purpose: it switches that limit off.
    if (std::isnan(value) || value <= 0.0) {
      errors.push_back(std::string(name) + " must be > 0 (got " + std::to_string(value) + ")");
    }
  };
  check(max_vx_mps, "max_vx_mps");
  check(max_vy_mps, "max_vy_mps");
  check(max_wz_radps, "max_wz_radps");
  check(max_wheel_speed_radps, "max_wheel_speed_radps");
  check(max_accel_x_mps2, "max_accel_x_mps2");
  check(max_accel_y_mps2, "max_accel_y_mps2");
  check(max_accel_wz_radps2, "max_accel_wz_radps2");
  return errors;
}

std::vector<std::string> JerkLimits::validate() const {
  std::vector<std::string> errors;
  const auto check = [&errors](double value, const char* name) {
    if (std::isnan(value) || value <= 0.0) {
      errors.push_back(std::string(name) + " must be > 0 (got " + std::to_string(value) + ")");
    }
  };
  check(max_jerk_x_mps3, "max_jerk_x_mps3");
  check(max_jerk_y_mps3, "max_jerk_y_mps3");
  check(max_jerk_wz_radps3, "max_jerk_wz_radps3");
  return errors;
}

LimitResult limitTwist(const Twist2& twist, const VelocityLimits& limits,
                       const MecanumKinematics& kinematics) {
  if (!twist.isFinite()) return nonFinite();
  double scale = 1.0;
  scale = shrink(scale, twist.vx, limits.max_vx_mps);
  scale = shrink(scale, twist.vy, limits.max_vy_mps);
  scale = shrink(scale, twist.wz, limits.max_wz_radps);
  // Wheel speeds are linear in the twist, so the same single factor bounds them.
  const WheelSpeeds wheels = kinematics.inverse(twist);
  scale = shrink(scale, wheels.cwiseAbs().maxCoeff(), limits.max_wheel_speed_radps);

  LimitResult result;
  result.scale = scale;
  result.limited = scale < 1.0;
  result.twist = result.limited ? twist * scale : twist;
  return result;
}

LimitResult limitAcceleration(const Twist2& previous, const Twist2& desired,
                              const VelocityLimits& limits, double dt_s) {
  if (!previous.isFinite() || !desired.isFinite() || !std::isfinite(dt_s)) return nonFinite();
  if (dt_s <= 0.0) {
    LimitResult result;
    result.twist = previous;
    result.scale = 0.0;
    result.invalid_dt = true;
    return result;
  }
  const Twist2 delta = desired - previous;
  double scale = 1.0;
  scale = shrink(scale, delta.vx, limits.max_accel_x_mps2 * dt_s);
  scale = shrink(scale, delta.vy, limits.max_accel_y_mps2 * dt_s);
  scale = shrink(scale, delta.wz, limits.max_accel_wz_radps2 * dt_s);

  LimitResult result;
  result.scale = scale;
  result.limited = scale < 1.0;
  // Return `desired` bit-exactly when unlimited so a settled command does not drift.
  result.twist = result.limited ? previous + delta * scale : desired;
  return result;
}

JerkLimitResult limitJerk(const Twist2& previous, const Twist2& previous_acceleration,
                          const Twist2& desired, const VelocityLimits& limits,
                          const JerkLimits& jerk, double dt_s) {
  JerkLimitResult result;
  if (!previous.isFinite() || !previous_acceleration.isFinite() || !desired.isFinite() ||
      !std::isfinite(dt_s)) {
    result.non_finite_input = true;
    return result;
  }
  if (dt_s <= 0.0) {
    result.twist = previous;
    result.invalid_dt = true;
    return result;
  }
  const Twist2 error = desired - previous;
  const Twist2 wanted = error * (1.0 / dt_s);
  // One factor for the wanted acceleration: the acceleration limits, and the braking bound
  // |a| <= sqrt(2 j |e|) so the acceleration can be ramped to zero by the time the error is.
  double scale = 1.0;
  scale = shrink(scale, wanted.vx, limits.max_accel_x_mps2);
  scale = shrink(scale, wanted.vy, limits.max_accel_y_mps2);
  scale = shrink(scale, wanted.wz, limits.max_accel_wz_radps2);
  scale = shrink(scale, wanted.vx, brakingBound(error.vx, jerk.max_jerk_x_mps3, dt_s));
  scale = shrink(scale, wanted.vy, brakingBound(error.vy, jerk.max_jerk_y_mps3, dt_s));
  scale = shrink(scale, wanted.wz, brakingBound(error.wz, jerk.max_jerk_wz_radps3, dt_s));
  const Twist2 target = wanted * scale;
  // One factor for the change of acceleration (its direction kept).
  const Twist2 change = target - previous_acceleration;
  double jerk_scale = 1.0;
  jerk_scale = shrink(jerk_scale, change.vx, jerk.max_jerk_x_mps3 * dt_s);
  jerk_scale = shrink(jerk_scale, change.vy, jerk.max_jerk_y_mps3 * dt_s);
  jerk_scale = shrink(jerk_scale, change.wz, jerk.max_jerk_wz_radps3 * dt_s);
  result.limited = scale < 1.0 || jerk_scale < 1.0;
  if (!result.limited) {
    result.twist = desired;
    result.acceleration = wanted;
    return result;
  }
  result.acceleration = previous_acceleration + change * jerk_scale;
  result.twist = previous + result.acceleration * dt_s;
  return result;
}

}  // namespace amr::kinematics
