#pragma once

#include <string>
#include <vector>

#include "amr/geometry/se2.hpp"
#include "amr/kinematics/mecanum.hpp"

namespace amr::kinematics {

/// Magnitude limits (all > 0; +inf disables one). Conservative defaults for indoor use.
struct VelocityLimits {
  double max_vx_mps = 1.0;
  double max_vy_mps = 1.0;
  double max_wz_radps = 1.5;
  double max_wheel_speed_radps = 20.0;
  double max_accel_x_mps2 = 1.0;
  double max_accel_y_mps2 = 1.0;
  double max_accel_wz_radps2 = 2.0;

  std::vector<std::string> validate() const;
};

/// Jerk limits (all > 0; +inf disables one), for limitJerk.
struct JerkLimits {
  double max_jerk_x_mps3 = 5.0;
  double max_jerk_y_mps3 = 5.0;
  double max_jerk_wz_radps3 = 10.0;

  std::vector<std::string> validate() const;
};

struct LimitResult {
  Twist2 twist;
  double scale = 1.0;             // factor applied to the twist (limitTwist) or to the change
                                  // (limitAcceleration); 1 when nothing was limited
  bool limited = false;           // scale < 1
  bool non_finite_input = false;  // NaN/inf anywhere in the input: output is a zero twist
  bool invalid_dt = false;        // dt_s <= 0: output holds `previous`
};

/// Scales the whole twist by one factor so every axis and every wheel speed is within limits;
/// the direction in (vx, vy, wz) space is preserved (no per-axis clipping). The limits are assumed
/// validated.
LimitResult limitTwist(const Twist2& twist, const VelocityLimits& limits,
                       const MecanumKinematics& kinematics);

/// Moves from `previous` towards `desired` by at most max_accel * dt_s on each axis, scaling the
/// change by one factor so its direction is preserved. If both inputs satisfy limitTwist's
/// limits, so does the output (it lies on the segment between them and the limits are convex).
LimitResult limitAcceleration(const Twist2& previous, const Twist2& desired,
                              const VelocityLimits& limits, double dt_s);

struct JerkLimitResult {
  Twist2 twist;  // the command for this step
  Twist2
      acceleration;  // the acceleration it implies ((twist - previous) / dt_s), for the next step
  bool limited = false;           // the acceleration or its change was scaled
  bool non_finite_input = false;  // output: zero twist and zero acceleration
  bool invalid_dt = false;        // dt_s <= 0: output holds `previous`, acceleration zero
};

/// One step from `previous` (with `previous_acceleration`) towards `desired` with every axis'
/// acceleration within max_accel and its change within max_jerk * dt_s. The wanted acceleration
/// is (desired - previous) / dt_s, scaled by one factor (its direction kept) to the acceleration
/// limits and to the largest acceleration per axis that the jerk limit can still bring to zero
/// within |desired - previous| (a^2 / 2j + a dt / 2 <= |e|: no overshoot ringing); the change from
/// `previous_acceleration` is then scaled by one factor to the jerk limits. Unlimited, the
/// output is `desired` bit-exactly.
JerkLimitResult limitJerk(const Twist2& previous, const Twist2& previous_acceleration,
                          const Twist2& desired, const VelocityLimits& limits,
                          const JerkLimits& jerk, double dt_s);

}  // namespace amr::kinematics
