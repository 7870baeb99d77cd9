// Basic types shared by the whole library.
//
// Frames and angles: every posture is in one fixed world frame, x right, y up, angles
// counter-clockwise in rad. Orientation angles (theta_i) are continuous: they are integrated
// and never wrapped. Only errors are wrapped, by wrap_to_pi() onto [-pi, pi) (the paper's F,
// Eq. 16). Joint angles beta_i = theta_(i-1) - theta_i (Eq. 6) are not wrapped either.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <limits>

/// The control step's kernels are inlined into it even where a translation unit instantiates many
/// steps (N = 1..100 in the benchmark) and GCC's unit-growth limit would keep them out of line: a
/// call there costs the result struct through memory and a spill of every live value.
#if defined(__GNUC__)
#define NTRAILER_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define NTRAILER_ALWAYS_INLINE inline
#endif

namespace ntrailer {

/// Number of trailers given at run time instead of at compile time (Eigen's convention).
inline constexpr int kDynamic = Eigen::Dynamic;

template <typename Scalar>
using Vec2 = Eigen::Matrix<Scalar, 2, 1>;
template <typename Scalar>
using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar>
using Mat2 = Eigen::Matrix<Scalar, 2, 2>;

/// Joint angles beta_1..beta_N [rad] (dim N).
template <typename Scalar, int N>
using JointVector = Eigen::Matrix<Scalar, N, 1>;

/// Size of the configuration q = [beta_1..beta_N, theta_N, x_N, y_N] (Eq. 1): N + 3.
template <int N>
inline constexpr int kStateSize = (N == kDynamic) ? kDynamic : N + 3;

/// Configuration q = [beta_1..beta_N, theta_N, x_N, y_N] (Eq. 1-2) (dim N + 3).
template <typename Scalar, int N>
using StateVector = Eigen::Matrix<Scalar, kStateSize<N>, 1>;

/// Tractor input u_0 = [omega_0, v_0] (Eq. 3), or the velocity u_i of any segment (Eq. 5).
/// omega [rad/s] first, v [m/s] second.
template <typename Scalar>
using Velocity = Vec2<Scalar>;

/// Posture of one segment: orientation theta [rad] and axle midpoint (x, y) [m] (Eq. 5).
template <typename Scalar>
struct Posture {
  Scalar theta{0};  ///< [rad], continuous
  Scalar x{0};      ///< [m]
  Scalar y{0};      ///< [m]
};

/// Tolerances derived from the scalar type, never written as literals in the code.
template <typename Scalar>
struct Constants {
  static constexpr Scalar epsilon() { return std::numeric_limits<Scalar>::epsilon(); }
  static constexpr Scalar pi() { return Scalar(3.141592653589793238462643383279502884L); }
  static constexpr Scalar two_pi() { return Scalar(2) * pi(); }
  static constexpr Scalar infinity() { return std::numeric_limits<Scalar>::infinity(); }
};

namespace detail {
// wrap_to_pi() for an angle outside [-pi, pi): out of line, so that the in-range test inlines.
template <typename Scalar>
Scalar wrap_to_pi_outside(Scalar angle) noexcept {
  using std::floor;
  const Scalar pi = Constants<Scalar>::pi();
  const Scalar two_pi = Constants<Scalar>::two_pi();
  Scalar wrapped = angle - two_pi * floor((angle + pi) / two_pi);
  // Rounding can land exactly on +pi; the range is half-open.
  if (wrapped >= pi) wrapped -= two_pi;
  // For |angle| far beyond 2 pi (e.g. 1e300) the product above loses every digit; the exact
  // remainder keeps the promise of [-pi, pi) (NaN stays NaN).
  if (!(wrapped >= -pi && wrapped < pi) && std::isfinite(angle)) {
    using std::remainder;
    wrapped = remainder(angle, two_pi);
    if (wrapped >= pi) wrapped -= two_pi;
    if (wrapped < -pi) wrapped += two_pi;
  }
  return wrapped;
}
}  // namespace detail

/// The paper's F: wraps an angle onto [-pi, pi) (Eq. 16).
template <typename Scalar>
NTRAILER_ALWAYS_INLINE Scalar wrap_to_pi(Scalar angle) noexcept {
  const Scalar pi = Constants<Scalar>::pi();
  // Already in range (the usual case for errors and branch steps): the formula would return it
  // unchanged, without its division and floor.
  if (angle >= -pi && angle < pi) return angle;
  return detail::wrap_to_pi_outside(angle);
}

/// The branch of `angle` (any representative) nearest to `previous`: previous + F(angle -
/// previous). This is the discrete Atan2c of the paper (Eq. 27) once `angle` is an atan2 value.
template <typename Scalar>
inline Scalar nearest_branch(Scalar angle, Scalar previous) noexcept {
  return previous + wrap_to_pi(angle - previous);
}

}  // namespace ntrailer
