// Wheel-speed limits (Section 3.3): wheel speeds of a tractor input (Eq. 37), the scaling that
// keeps them within omega_w,max and keeps the tractor's curvature (Eq. 38-40).
#pragma once

#include <ntrailer/types.hpp>
#include <ntrailer/vehicle.hpp>

#include <algorithm>
#include <cmath>

namespace ntrailer {

/// Angular velocities of the tractor's wheels [rad/s].
template <typename Scalar>
struct WheelSpeeds {
  Scalar right{0};  ///< omega_R
  Scalar left{0};   ///< omega_L
};

/// Eq. 37: [omega_R, omega_L] = T^-1 u_0 with T = [[r/b, -r/b], [r/2, r/2]], i.e.
/// omega_R = (v_0 + b omega_0 / 2) / r and omega_L = (v_0 - b omega_0 / 2) / r.
template <typename Scalar>
WheelSpeeds<Scalar> wheel_speeds(const TractorParams<Scalar>& t,
                                 const Velocity<Scalar>& u0) noexcept {
  const Scalar turn = t.wheel_base * u0[0] / Scalar(2);
  return {(u0[1] + turn) / t.wheel_radius, (u0[1] - turn) / t.wheel_radius};
}

/// The inverse of Eq. 37: u_0 = T [omega_R, omega_L].
template <typename Scalar>
Velocity<Scalar> tractor_velocity(const TractorParams<Scalar>& t,
                                  const WheelSpeeds<Scalar>& w) noexcept {
  return {t.wheel_radius * (w.right - w.left) / t.wheel_base,
          t.wheel_radius * (w.right + w.left) / Scalar(2)};
}

/// The scaled command and its diagnostics.
template <typename Scalar>
struct ScaledCommand {
  Velocity<Scalar> command{Velocity<Scalar>::Zero()};  ///< u_0s = k_s u_0c (Eq. 40)
  WheelSpeeds<Scalar> wheels;                          ///< T^-1 u_0s, |.| <= omega_w,max
  Scalar scale{1};                                     ///< k_s in (0, 1] (Eq. 38)
  bool saturated{false};                               ///< k_s < 1
};

/// Eq. 38-40: s = max{1, |omega_R|/omega_w,max, |omega_L|/omega_w,max}, u_0s = u_0c / s,
/// k_s = 1/s. Direction and sense of u_0c, hence the curvature omega_0/v_0, are kept. Without a
/// wheel limit (max_wheel_speed = +inf) the command passes unchanged.
template <typename Scalar>
ScaledCommand<Scalar> scale_command(const TractorParams<Scalar>& t,
                                    const Velocity<Scalar>& u0c) noexcept {
  using std::abs;
  ScaledCommand<Scalar> out;
  const WheelSpeeds<Scalar> w = wheel_speeds(t, u0c);
  Scalar s = 1;
  if (t.has_wheel_limit())
    s = std::max({Scalar(1), abs(w.right) / t.max_wheel_speed, abs(w.left) / t.max_wheel_speed});
  out.command = u0c / s;
  out.wheels = {w.right / s, w.left / s};
  out.scale = Scalar(1) / s;
  out.saturated = s > 1;
  return out;
}

namespace detail {
/// scale_command() with 1/r and 1/omega_w,max given (0 for no limit): no division unless the
/// command is scaled, and then one.
template <typename Scalar>
inline ScaledCommand<Scalar> scale_command_folded(const TractorParams<Scalar>& t, Scalar inv_r,
                                                  Scalar inv_max_wheel_speed,
                                                  const Velocity<Scalar>& u0c) noexcept {
  using std::abs;
  ScaledCommand<Scalar> out;
  const Scalar turn = t.wheel_base * u0c[0] / Scalar(2);  // Eq. 37
  const Scalar right = (u0c[1] + turn) * inv_r, left = (u0c[1] - turn) * inv_r;
  const Scalar s = std::max(
      {Scalar(1), abs(right) * inv_max_wheel_speed, abs(left) * inv_max_wheel_speed});  // Eq. 38
  if (s > 1) {
    const Scalar k_s = Scalar(1) / s;  // Eq. 39-40
    out.command = u0c * k_s;
    out.wheels = {right * k_s, left * k_s};
    out.scale = k_s;
    out.saturated = true;
  } else {
    out.command = u0c;
    out.wheels = {right, left};
  }
  return out;
}
}  // namespace detail

}  // namespace ntrailer
