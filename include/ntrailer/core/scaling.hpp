// Wheel-speed limits (Section 3.3): wheel speeds of a tractor input (Eq. 37), the scaling that
// keeps them within omega_w,max and keeps the tractor's curvature (Eq. 38-40).
#pragma once

#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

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
  /// T^-1 u_0s computed from `command` itself (Eq. 37): |.| <= omega_w,max holds exactly in
  /// floating point whenever `bounded`.
  WheelSpeeds<Scalar> wheels;
  Scalar scale{1};        ///< k_s in [0, 1] (Eq. 38); 0 only when 1/s underflows
  bool saturated{false};  ///< k_s < 1
  bool bounded{true};     ///< command and wheels finite and within omega_w,max
};

namespace detail {
template <typename Scalar>
inline bool within_wheel_limit(const WheelSpeeds<Scalar>& w, Scalar limit) noexcept {
  using std::abs;
  // Also false for NaN.
  return abs(w.right) <= limit && abs(w.left) <= limit;
}

// Number of 2-ulp shrink steps allowed to absorb the rounding of u_0c / s and of Eq. 37; a
// handful of ulps is the worst seen, the bound is for safety.
inline constexpr int kMaxShrinkSteps = 16;
// |exponent| beyond which ldexp of a normalised value is 0 or infinity for every scalar type.
inline constexpr long kExponentClamp = 1L << 20;
}  // namespace detail

namespace detail {
// Eq. 38-40 in every case, the overflowing and the non-finite ones included (see scale_command).
template <typename Scalar>
ScaledCommand<Scalar> scale_command_general(const TractorParams<Scalar>& t,
                                            const Velocity<Scalar>& u, int exponent) noexcept {
  using std::abs;
  using std::ilogb;
  using std::isfinite;
  using std::ldexp;
  ScaledCommand<Scalar> out;
  const Scalar limit = t.max_wheel_speed;
  Velocity<Scalar> cmd = u;
  if (!t.has_wheel_limit()) {
    if (exponent != 0) cmd = {ldexp(u[0], exponent), ldexp(u[1], exponent)};
  } else {
    const WheelSpeeds<Scalar> w = exponent == 0 ? wheel_speeds(t, u) : WheelSpeeds<Scalar>{};
    const Scalar s = exponent == 0
                         ? std::max({Scalar(1), abs(w.right) / limit, abs(w.left) / limit})
                         : Constants<Scalar>::infinity();
    if (isfinite(s)) {
      // The common case, u_0c finite and its wheel speeds representable.
      cmd = u / s;
      out.scale = Scalar(1) / s;
      out.saturated = s > 1;
    } else if (u.allFinite() && (u[0] != 0 || u[1] != 0)) {
      // Work on d = u_0c 2^-E with max(|d_i|) in [1, 2): s = s_d 2^E, u_0s = d / s_d.
      const int e = ilogb(std::max(abs(u[0]), abs(u[1])));
      const Velocity<Scalar> d{ldexp(u[0], -e), ldexp(u[1], -e)};
      const WheelSpeeds<Scalar> wd = wheel_speeds(t, d);
      const Scalar s_d = std::max(abs(wd.right), abs(wd.left)) / limit;
      // 2^-E with E = exponent + e, clamped far beyond the range where ldexp saturates.
      const int minus_E =
          int(std::clamp(-(long(exponent) + long(e)), -kExponentClamp, kExponentClamp));
      // s = s_d 2^E <= 1 means no scaling: the plain u_0c, representable in that case.
      if (!(s_d <= ldexp(Scalar(1), minus_E))) {
        cmd = d / s_d;
        out.scale = ldexp(Scalar(1) / s_d, minus_E);
        out.saturated = true;
      } else {
        cmd = {ldexp(u[0], exponent), ldexp(u[1], exponent)};
      }
    } else {
      cmd = u;  // non-finite: reported through `bounded`
    }
  }
  WheelSpeeds<Scalar> wheels = wheel_speeds(t, cmd);
  if (t.has_wheel_limit()) {
    const Scalar shrink = Scalar(1) - Scalar(2) * Constants<Scalar>::epsilon();
    for (int i = 0; i < kMaxShrinkSteps && cmd.allFinite() && !within_wheel_limit(wheels, limit);
         ++i) {
      cmd *= shrink;
      wheels = wheel_speeds(t, cmd);
    }
  }
  out.command = cmd;
  out.wheels = wheels;
  out.bounded = cmd.allFinite() && isfinite(wheels.right) && isfinite(wheels.left) &&
                (!t.has_wheel_limit() || within_wheel_limit(wheels, limit));
  return out;
}

}  // namespace detail

namespace detail {
// scale_command() for a u_0c known to be finite, exponent 0: the common cases without their
// finiteness check (the controller has just made it), the rest by scale_command_general.
template <typename Scalar>
NTRAILER_ALWAYS_INLINE ScaledCommand<Scalar> scale_finite_command(
    const TractorParams<Scalar>& t, const Velocity<Scalar>& u) noexcept {
  using std::abs;
  const Scalar limit = t.max_wheel_speed;
  if (t.has_wheel_limit()) {
    const WheelSpeeds<Scalar> w = wheel_speeds(t, u);
    const Scalar a_r = abs(w.right), a_l = abs(w.left);
    // The common case, a command already within the limit: s = 1 and u_0s = u_0c exactly, the
    // wheel speeds are the ones just computed. (u finite makes w NaN-free: only +-inf.)
    if (a_r <= limit && a_l <= limit) {
      ScaledCommand<Scalar> out;
      out.command = u;
      out.wheels = w;
      return out;
    }
    // Saturated, wheel speeds finite: s = max(|omega_R|, |omega_L|) / omega_w,max in one
    // division, the same number as the general path's max{1, |omega_R|/.., |omega_L|/..}
    // (correctly rounded division by a positive number is monotone), u_0s = u_0c / s and
    // k_s = 1/s as there (Eq. 38-40), bit for bit. The exact bound is then checked on T^-1 u_0s
    // itself; an s that is not finite (a huge u_0c or a tiny limit) takes the general path.
    // m > omega_w,max > 0 here, so m / omega_w,max >= 1 once rounded (rounding is monotone and 1
    // is representable): max{1, .} of the general path is that quotient itself.
    const Scalar m = a_r > a_l ? a_r : a_l;
    const Scalar s = m / limit;
    if (s < Constants<Scalar>::infinity()) {
      Velocity<Scalar> cmd = u / s;
      WheelSpeeds<Scalar> ws = wheel_speeds(t, cmd);
      bool within = within_wheel_limit(ws, limit);
      // A rounding excess of a few ulps: shrink by 2 ulps at a time, as the general path does.
      const Scalar shrink = Scalar(1) - Scalar(2) * Constants<Scalar>::epsilon();
      for (int i = 0; i < kMaxShrinkSteps && !within; ++i) {
        cmd *= shrink;
        ws = wheel_speeds(t, cmd);
        within = within_wheel_limit(ws, limit);
      }
      if (within) {
        ScaledCommand<Scalar> out;
        out.command = cmd;
        out.wheels = ws;
        out.scale = Scalar(1) / s;
        out.saturated = s > 1;
        return out;
      }
    }
  }
  return scale_command_general(t, u, 0);
}
}  // namespace detail

/// Eq. 38-40 for u_0c = u * 2^exponent (the form in which an inner loop that overflowed the
/// floating-point range delivers it, see propagate_from_last_trailer_normalized; exponent 0 for a
/// plain vector): s = max{1, |omega_R|/omega_w,max, |omega_L|/omega_w,max}, u_0s = u_0c / s,
/// k_s = 1/s. Direction and sense of u_0c, hence the curvature omega_0/v_0, are kept.
/// Numerical contract: for any finite u, `wheels` = T^-1 `command` as evaluated by
/// wheel_speeds() satisfies |omega_R|, |omega_L| <= omega_w,max exactly (a rounding excess of a
/// few ulps is removed by shrinking the command by 2 ulps at a time), and no intermediate
/// overflows (the wheel speeds of a huge u_0c are computed on its power-of-two normalised
/// direction). Without a wheel limit (max_wheel_speed = +inf) the command is u_0c unchanged;
/// `bounded` is false when that, or anything else, is not finite. noexcept, no allocation.
template <typename Scalar>
inline ScaledCommand<Scalar> scale_command(const TractorParams<Scalar>& t,
                                           const Velocity<Scalar>& u, int exponent) noexcept {
  // x * 0 is 0 for a finite x and NaN otherwise (IEEE-754, no -ffinite-math-only).
  if (exponent == 0 && u[0] * 0 + u[1] * 0 == 0) return detail::scale_finite_command(t, u);
  return detail::scale_command_general(t, u, exponent);
}

/// Eq. 38-40 for a plain u_0c (see the overload above).
template <typename Scalar>
ScaledCommand<Scalar> scale_command(const TractorParams<Scalar>& t,
                                    const Velocity<Scalar>& u0c) noexcept {
  return scale_command(t, u0c, 0);
}

}  // namespace ntrailer
