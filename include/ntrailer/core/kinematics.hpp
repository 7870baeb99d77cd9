// nSNT kinematics as a cascade of unicycles (Section 2.1): joint matrices (Eq. 8-9), velocity
// propagation along the chain (Eq. 11-12), the state derivative q' = S(q) u_0 (Eq. 10) and the
// geometry of every segment. Free functions, noexcept, no allocation.
#pragma once

#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ntrailer {

/// Eq. 8: J_i(beta_i), u_i = J_i u_(i-1).
template <typename Scalar>
Mat2<Scalar> joint_matrix(const TrailerParams<Scalar>& p, Scalar beta) noexcept {
  using std::cos;
  using std::sin;
  const Scalar c = cos(beta), s = sin(beta);
  Mat2<Scalar> J;
  J << -p.hitch_offset / p.length * c, s / p.length,  //
      p.hitch_offset * s, c;
  return J;
}

/// Eq. 9: J_i^-1(beta_i), u_(i-1) = J_i^-1 u_i. Well defined since L_hi != 0.
template <typename Scalar>
Mat2<Scalar> inverse_joint_matrix(const TrailerParams<Scalar>& p, Scalar beta) noexcept {
  using std::cos;
  using std::sin;
  const Scalar c = cos(beta), s = sin(beta);
  Mat2<Scalar> Ji;
  Ji << -p.length / p.hitch_offset * c, s / p.hitch_offset,  //
      p.length * s, c;
  return Ji;
}

namespace detail {
// Eq. 8 applied to a vector, with the sine and cosine of beta_i given.
template <typename Scalar>
inline Velocity<Scalar> apply_joint(Scalar L, Scalar L_h, Scalar c, Scalar s,
                                    const Velocity<Scalar>& u) noexcept {
  return {(-L_h * c * u[0] + s * u[1]) / L, L_h * s * u[0] + c * u[1]};
}
// Eq. 9 applied to a vector, with the sine and cosine of beta_i given.
template <typename Scalar>
inline Velocity<Scalar> apply_inverse_joint(Scalar L, Scalar L_h, Scalar c, Scalar s,
                                            const Velocity<Scalar>& u) noexcept {
  return {(-L * c * u[0] + s * u[1]) / L_h, L * s * u[0] + c * u[1]};
}

// Eq. 9 applied to a vector with the division by L_hi folded into the constants
// a = -L_i / L_hi and b = 1 / L_hi: u_(i-1) = [a c u_0 + b s u_1, L_i s u_0 + c u_1].
template <typename Scalar>
inline Velocity<Scalar> apply_inverse_joint_folded(Scalar L, Scalar a, Scalar b, Scalar c, Scalar s,
                                                   const Velocity<Scalar>& u) noexcept {
  return {a * c * u[0] + b * s * u[1], L * s * u[0] + c * u[1]};
}
}  // namespace detail

/// Eq. 11: the velocity u_N = J_N ... J_1 u_0 of the last trailer for tractor input u_0.
/// `beta` has N entries (a vector or a segment of a state vector).
template <typename Scalar, int N, typename Derived>
Velocity<Scalar> propagate_from_tractor(const Vehicle<Scalar, N>& v,
                                        const Eigen::MatrixBase<Derived>& beta,
                                        const Velocity<Scalar>& u0) noexcept {
  using std::cos;
  using std::sin;
  Velocity<Scalar> u = u0;
  for (int i = 0; i < v.trailer_count(); ++i)
    u = detail::apply_joint(v.lengths()[i], v.hitch_offsets()[i], Scalar(cos(beta[i])),
                            Scalar(sin(beta[i])), u);
  return u;
}

/// Eq. 12 (and 18, 20): the tractor input u_0 = J_1^-1 ... J_N^-1 u_N that gives the last trailer
/// the velocity u_N.
template <typename Scalar, int N, typename Derived>
Velocity<Scalar> propagate_from_last_trailer(const Vehicle<Scalar, N>& v,
                                             const Eigen::MatrixBase<Derived>& beta,
                                             const Velocity<Scalar>& uN) noexcept {
  using std::cos;
  using std::sin;
  Velocity<Scalar> u = uN;
  for (int i = v.trailer_count() - 1; i >= 0; --i)
    u = detail::apply_inverse_joint(v.lengths()[i], v.hitch_offsets()[i], Scalar(cos(beta[i])),
                                    Scalar(sin(beta[i])), u);
  return u;
}

/// A velocity held as `direction` * 2^exponent, with max(|direction_i|) in [1, 2) (or zero), so
/// that chains whose product of J_i^-1 leaves the floating-point range keep their direction.
template <typename Scalar>
struct NormalizedVelocity {
  Velocity<Scalar> direction{Velocity<Scalar>::Zero()};
  int exponent{0};
};

namespace detail {
// (a 2^-k, b) normalised, for a and b finite and any k: exact up to the final rounding of ldexp.
template <typename Scalar>
inline NormalizedVelocity<Scalar> normalize_pair(Scalar a, int k, Scalar b) noexcept {
  using std::ilogb;
  using std::ldexp;
  // A non-finite component (e.g. L_i ~ 1e308 times a direction of 2) stays non-finite, for the
  // caller to report; ilogb of it would be INT_MAX.
  if (!(std::isfinite(a) && std::isfinite(b))) {
    const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
    return {{nan, nan}, 0};
  }
  constexpr int kZero = std::numeric_limits<int>::min();
  const int ea = a != 0 ? ilogb(a) - k : kZero;
  const int eb = b != 0 ? ilogb(b) : kZero;
  const int e = std::max(ea, eb);
  if (e == kZero) return {};
  return {{ldexp(a, -k - e), ldexp(b, -e)}, e};
}
}  // namespace detail

/// Eq. 12 like propagate_from_last_trailer(), but renormalising after every joint so that no
/// intermediate overflows or underflows: u_0 = result.direction * 2^result.exponent, for chains
/// where the product of the J_i^-1 (gain ~ prod L_i / |L_hi|) exceeds the range of Scalar (e.g.
/// N = 500 with L_i / L_hi = 5, or offsets of 1e-300 m). Slower (ilogb/ldexp per joint): the
/// controller calls it only when the plain product is not finite. noexcept, no allocation.
template <typename Scalar, int N, typename Derived>
NormalizedVelocity<Scalar> propagate_from_last_trailer_normalized(
    const Vehicle<Scalar, N>& v, const Eigen::MatrixBase<Derived>& beta,
    const Velocity<Scalar>& uN) noexcept {
  using std::cos;
  using std::frexp;
  using std::sin;
  NormalizedVelocity<Scalar> u = detail::normalize_pair(uN[0], 0, uN[1]);
  for (int i = v.trailer_count() - 1; i >= 0 && (u.direction[0] != 0 || u.direction[1] != 0); --i) {
    const Scalar L = v.lengths()[i], c = Scalar(cos(beta[i])), s = Scalar(sin(beta[i]));
    const Velocity<Scalar>& d = u.direction;
    // Eq. 9 on the direction: [(-L c d_0 + s d_1) / L_h, L s d_0 + c d_1], with L_h = m 2^k,
    // m in [0.5, 1), so that the division by a tiny L_h cannot overflow.
    int k = 0;
    const Scalar m = frexp(v.hitch_offsets()[i], &k);
    const NormalizedVelocity<Scalar> next =
        detail::normalize_pair((-L * c * d[0] + s * d[1]) / m, k, L * s * d[0] + c * d[1]);
    u.direction = next.direction;
    // Clamped far outside any representable magnitude, so that even 10^6 joints cannot wrap it.
    constexpr int kClamp = 1 << 24;
    u.exponent = next.direction[0] != 0 || next.direction[1] != 0
                     ? std::clamp(u.exponent + next.exponent, -kClamp, kClamp)
                     : 0;
  }
  return u;
}

namespace detail {
// Eq. 10 (see state_derivative), and u_N into *last when last is not null.
template <typename Scalar, int N, typename Derived, typename OutDerived>
inline void state_derivative_impl(const Vehicle<Scalar, N>& v, const Eigen::MatrixBase<Derived>& q,
                                  const Velocity<Scalar>& u0,
                                  const Eigen::MatrixBase<OutDerived>& qdot_out,
                                  Velocity<Scalar>* last) noexcept {
  using std::cos;
  using std::sin;
  auto& qdot = const_cast<Eigen::MatrixBase<OutDerived>&>(qdot_out);
  const int n = v.trailer_count();
  Velocity<Scalar> u = u0;
  for (int i = 0; i < n; ++i) {
    const Velocity<Scalar> next =
        apply_joint(v.lengths()[i], v.hitch_offsets()[i], Scalar(cos(q[i])), Scalar(sin(q[i])), u);
    qdot[i] = u[0] - next[0];
    u = next;
  }
  const Scalar theta = q[n];
  qdot[n] = u[0];
  qdot[n + 1] = u[1] * cos(theta);
  qdot[n + 2] = u[1] * sin(theta);
  if (last != nullptr) *last = u;
}
}  // namespace detail

/// Eq. 10: q' = S(q) u_0 with q = [beta_1..beta_N, theta_N, x_N, y_N]:
/// beta_i' = omega_(i-1) - omega_i, theta_N' = omega_N, x_N' = v_N cos theta_N,
/// y_N' = v_N sin theta_N, where u_i follows from u_0 by Eq. 7-8.
template <typename Scalar, int N, typename Derived, typename OutDerived>
void state_derivative(const Vehicle<Scalar, N>& v, const Eigen::MatrixBase<Derived>& q,
                      const Velocity<Scalar>& u0,
                      const Eigen::MatrixBase<OutDerived>& qdot_out) noexcept {
  detail::state_derivative_impl(v, q, u0, qdot_out, static_cast<Velocity<Scalar>*>(nullptr));
}

/// Eq. 10 as state_derivative(), returning the last trailer's velocity u_N = J_N ... J_1 u_0
/// (Eq. 11) that it computes on the way: the same number propagate_from_tractor() gives for the
/// joint angles of q, bit for bit (the same joints in the same order), without its sines and
/// cosines a second time.
template <typename Scalar, int N, typename Derived, typename OutDerived>
Velocity<Scalar> state_derivative_and_last_velocity(
    const Vehicle<Scalar, N>& v, const Eigen::MatrixBase<Derived>& q, const Velocity<Scalar>& u0,
    const Eigen::MatrixBase<OutDerived>& qdot_out) noexcept {
  Velocity<Scalar> u_N;
  detail::state_derivative_impl(v, q, u0, qdot_out, &u_N);
  return u_N;
}

/// Eq. 10 returning a new vector.
template <typename Scalar, int N>
StateVector<Scalar, N> state_derivative(const Vehicle<Scalar, N>& v,
                                        const StateVector<Scalar, N>& q,
                                        const Velocity<Scalar>& u0) noexcept {
  StateVector<Scalar, N> qdot(q.size());
  state_derivative(v, q, u0, qdot);
  return qdot;
}

/// Workspace for rk4_step: the four stages, sized once for the vehicle.
template <typename Scalar, int N>
struct Rk4Workspace {
  explicit Rk4Workspace(int trailer_count)
      : k1(trailer_count + 3),
        k2(trailer_count + 3),
        k3(trailer_count + 3),
        k4(trailer_count + 3),
        tmp(trailer_count + 3) {}
  StateVector<Scalar, N> k1, k2, k3, k4, tmp;
};

/// rk4_step() with its first stage already in w.k1: w.k1 = S(q) u_0 for this q and u_0 (e.g. from
/// state_derivative_and_last_velocity()). In place on q; no allocation.
template <typename Scalar, int N>
void rk4_step_from_first_stage(const Vehicle<Scalar, N>& v, StateVector<Scalar, N>& q,
                               const Velocity<Scalar>& u0, Scalar h,
                               Rk4Workspace<Scalar, N>& w) noexcept {
  const Scalar half = h / Scalar(2);
  w.tmp = q + half * w.k1;
  state_derivative(v, w.tmp, u0, w.k2);
  w.tmp = q + half * w.k2;
  state_derivative(v, w.tmp, u0, w.k3);
  w.tmp = q + h * w.k3;
  state_derivative(v, w.tmp, u0, w.k4);
  q += (h / Scalar(6)) * (w.k1 + Scalar(2) * w.k2 + Scalar(2) * w.k3 + w.k4);
}

/// One classical Runge-Kutta (RK4) step of Eq. 10 with u_0 held constant over h [s].
/// In place on q; no allocation (the workspace is sized by its constructor).
template <typename Scalar, int N>
void rk4_step(const Vehicle<Scalar, N>& v, StateVector<Scalar, N>& q, const Velocity<Scalar>& u0,
              Scalar h, Rk4Workspace<Scalar, N>& w) noexcept {
  state_derivative(v, q, u0, w.k1);
  rk4_step_from_first_stage(v, q, u0, h, w);
}

/// Geometry of one segment: its posture and, for a trailer, its hitch point.
template <typename Scalar>
struct SegmentPose {
  Posture<Scalar> posture;  ///< theta_i [rad] and axle midpoint P_i [m]
  Vec2<Scalar> hitch;       ///< trailer i: the joint H_i that pulls it [m] (tractor: P_0)
};

/// Postures of all segments from q, tractor first: out[0] is the tractor, out[i] trailer i
/// (i = 1..N); `out` needs N + 1 entries (any container with operator[]).
/// Geometry (Fig. 1, footnote 1): H_i = P_i + L_i g(theta_i) and P_(i-1) = H_i + L_hi
/// g(theta_(i-1)) with g(theta) = [cos theta, sin theta] and theta_(i-1) = theta_i + beta_i (Eq.
/// 6).
template <typename Scalar, int N, typename Derived, typename Out>
void segment_poses(const Vehicle<Scalar, N>& v, const Eigen::MatrixBase<Derived>& q,
                   Out& out) noexcept {
  using std::cos;
  using std::sin;
  const int n = v.trailer_count();
  Posture<Scalar> p{q[n], q[n + 1], q[n + 2]};
  for (int i = n; i >= 1; --i) {
    const Scalar L = v.lengths()[i - 1], L_h = v.hitch_offsets()[i - 1];
    const Vec2<Scalar> hitch{p.x + L * cos(p.theta), p.y + L * sin(p.theta)};
    out[i] = SegmentPose<Scalar>{p, hitch};
    const Scalar theta_prev = p.theta + q[i - 1];
    p = Posture<Scalar>{theta_prev, hitch.x() + L_h * cos(theta_prev),
                        hitch.y() + L_h * sin(theta_prev)};
  }
  out[0] = SegmentPose<Scalar>{p, Vec2<Scalar>{p.x, p.y}};
}

/// The last trailer's posture q_N from the tractor's posture and the joint angles beta (dim N),
/// the inverse of segment_poses: from the tractor back, theta_i = theta_(i-1) - beta_i (Eq. 6),
/// H_i = P_(i-1) - L_hi g(theta_(i-1)), P_i = H_i - L_i g(theta_i) (Fig. 1). What a ROS adapter
/// needs when only the tractor (base_link) is localised and the joints are measured. theta_N is
/// continuous (not wrapped). noexcept, no allocation.
template <typename Scalar, int N, typename Derived>
Posture<Scalar> last_trailer_posture(const Vehicle<Scalar, N>& v, const Posture<Scalar>& tractor,
                                     const Eigen::MatrixBase<Derived>& beta) noexcept {
  using std::cos;
  using std::sin;
  Posture<Scalar> p = tractor;
  for (int i = 1; i <= v.trailer_count(); ++i) {
    const Scalar L = v.lengths()[i - 1], L_h = v.hitch_offsets()[i - 1];
    const Scalar hx = p.x - L_h * cos(p.theta), hy = p.y - L_h * sin(p.theta);
    const Scalar theta = p.theta - beta[i - 1];
    p = Posture<Scalar>{theta, hx - L * cos(theta), hy - L * sin(theta)};
  }
  return p;
}

/// The vehicle in a steady turn, per unit path speed s' = 1 m/s of the last trailer.
template <typename Scalar, int N>
struct SteadyTurn {
  bool feasible{false};         ///< a solution exists with every |beta_i| <= the limit asked for
  JointVector<Scalar, N> beta;  ///< constant joint angles [rad] (dim N)
  Velocity<Scalar> tractor{Velocity<Scalar>::Zero()};  ///< u_0 [rad/s, m/s] per unit s'
  Scalar wheel_speed{0};  ///< max(|omega_R|, |omega_L|) [rad/s] per unit s' (Eq. 37)
};

/// The steady turn on signed curvature kappa [1/m] (left turn > 0 in the direction of travel) with
/// motion strategy sigma (u_N = [kappa, sigma] per unit s'); see the header comment.
template <typename Scalar, int N>
SteadyTurn<Scalar, N> steady_turn(const Vehicle<Scalar, N>& v, Scalar kappa, Scalar sigma,
                                  Scalar max_joint_angle) {
  using std::abs;
  using std::asin;
  using std::atan2;
  using std::cos;
  using std::hypot;
  using std::sin;
  const int n = v.trailer_count();
  SteadyTurn<Scalar, N> out;
  out.beta.setZero(n);
  const Scalar omega = kappa;
  Scalar v_i = sigma;
  for (int i = n - 1; i >= 0; --i) {
    const Scalar L = v.lengths()[i], L_h = v.hitch_offsets()[i];
    const Scalar sgn = v_i >= 0 ? Scalar(1) : Scalar(-1);
    const Scalar R = hypot(v_i, omega * L);
    if (!(R > 0)) return out;
    const Scalar ratio = sgn * omega * L_h / R;
    if (abs(ratio) > 1) return out;
    // |v_i| sin beta - sgn omega L cos beta = sgn omega L_h, on the branch through beta = 0.
    const Scalar beta = atan2(sgn * omega * L, abs(v_i)) + asin(ratio);
    if (!(abs(beta) <= max_joint_angle)) return out;
    out.beta[i] = beta;
    v_i = omega * L * sin(beta) + v_i * cos(beta);
  }
  out.tractor = {omega, v_i};
  const Scalar turn = v.tractor().wheel_base * omega / Scalar(2);
  out.wheel_speed = std::max(abs(v_i + turn), abs(v_i - turn)) / v.tractor().wheel_radius;
  out.feasible = true;
  return out;
}

/// The largest |kappa| [1/m] of a steady turn (to 1e-4 relative), for either turning direction.
template <typename Scalar, int N>
Scalar max_steady_curvature(const Vehicle<Scalar, N>& v, Scalar sigma, Scalar max_joint_angle) {
  Scalar result = Constants<Scalar>::infinity();
  for (const Scalar side : {Scalar(1), Scalar(-1)}) {
    Scalar lo = 0, hi = 1;
    while (steady_turn(v, side * hi, sigma, max_joint_angle).feasible && hi < Scalar(1e6)) hi *= 2;
    for (int it = 0; it < 60 && hi - lo > Scalar(1e-4) * hi; ++it) {
      const Scalar mid = (lo + hi) / 2;
      (steady_turn(v, side * mid, sigma, max_joint_angle).feasible ? lo : hi) = mid;
    }
    result = std::min(result, lo);
  }
  return result;
}

}  // namespace ntrailer
