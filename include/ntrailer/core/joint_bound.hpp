// The joint-limit bound over one held period (beyond the paper, docs/joint-guard.md): the largest
// factor k_g in [0, 1] such that k_g u_0, held over the control period (zero-order hold), keeps
// every joint of the nSNT kinematics (Eq. 8-11) inside its limit, and its trig-free sufficient
// test. Used by the joint guard (guard/joint_guard.hpp) and by the joint-limit filter
// (core/joint_filter.hpp). Free functions, noexcept, no allocation.
#pragma once

#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ntrailer {

/// Slack [rad, relative to 1 + beta_max] the guard keeps from each limit so that a discrete
/// integration of the motion and rounding cannot cross it: 1e-9 in double, 1e-5 in float.
template <typename Scalar>
inline constexpr Scalar kJointGuardNumericMargin = std::numeric_limits<Scalar>::digits > 30
                                                       ? Scalar(1e-9)
                                                       : Scalar(1e-5);

/// The guard's verdict on one command.
template <typename Scalar>
struct JointGuardFactor {
  Scalar factor{1};        ///< k_g in [0, 1]: the command to apply is k_g u_0
  int limiting_joint{-1};  ///< 0-based joint that sets k_g < 1, or -1
};

namespace detail {
// Largest k in [0, 1] with a k^2 + b k <= c (a >= 0): the joint's excursion over one period,
// bounded above by k r T + k^2 D T^2 / 2, must not exceed the slack c to its limit.
template <typename Scalar>
Scalar largest_admissible_factor(Scalar a, Scalar b, Scalar c) noexcept {
  using std::sqrt;
  if (!(c > 0)) {
    // At (or, through rounding, past) the limit: only a motion away from it is admissible, as
    // long as the net excursion a k^2 + b k stays <= 0.
    if (!(b < 0)) return Scalar(0);
    return a > 0 ? std::min(Scalar(1), -b / a) : Scalar(1);
  }
  if (a + b <= c) return Scalar(1);
  const Scalar disc = sqrt(b * b + Scalar(4) * a * c);
  // Both forms are the positive root; each avoids cancellation on its side of b = 0.
  const Scalar k = b > 0 ? Scalar(2) * c / (b + disc) : (disc - b) / (Scalar(2) * a);
  return std::min(Scalar(1), std::max(Scalar(0), k));
}
}  // namespace detail

/// The joint-limit guard: the largest k_g in [0, 1] such that, with u_0 = k_g u held over the
/// next period T (zero-order hold), no joint of the true continuous motion leaves
/// |beta_i| <= beta_i,max, provided the model is the vehicle and the joints start inside.
///
/// Eq. 10-11 give beta' = A(beta) u_0, linear in u_0. At the current beta the rate r_i is exact;
/// over the period the rate changes by at most D_i tau, where D_i >= |beta_i''| for *any* beta is
/// propagated along the chain from |omega_0|, |v_0| (bounds on |omega_i|, |v_i| and their time
/// derivatives, docs/joint-guard.md). With k_g u both scale: r_i by k_g and D_i by k_g^2, so
///   beta_i(t_k + tau) <= beta_i + k_g r_i tau + k_g^2 D_i tau^2 / 2  for tau in [0, T],
/// convex in tau: the bound holds on the whole period iff it holds at tau = T. Each side of each
/// joint gives a k_g^2 (D_i T^2 / 2) +- k_g r_i T <= beta_i,max -+ beta_i; the guard takes the
/// smallest largest root. The margin D_i T^2 / 2 is what the zero-order hold and the motion's
/// curvature within the period can add; no integration scheme enters the bound.
/// Direction and sense of u are kept, so the tractor's curvature is too. `reserve` [rad, >= 0,
/// below every limit] tightens every limit to beta_i,max - reserve, for what the model does not
/// see (a drive's lag, encoder errors). noexcept, no allocation.
template <typename Scalar, int N, typename Derived>
JointGuardFactor<Scalar> joint_guard_factor(const Vehicle<Scalar, N>& model,
                                            const Eigen::MatrixBase<Derived>& beta,
                                            const Velocity<Scalar>& u, Scalar period,
                                            Scalar reserve = 0) noexcept {
  using std::abs;
  using std::cos;
  using std::hypot;
  using std::sin;
  JointGuardFactor<Scalar> out;
  // Exact velocities at the current beta (Eq. 8), and bounds valid for every beta.
  Velocity<Scalar> w = u;
  Scalar Om = abs(u[0]), V = abs(u[1]);  // >= |omega_(i-1)|, |v_(i-1)|
  Scalar dOm = 0, dV = 0;                // >= |omega_(i-1)'|, |v_(i-1)'| (u_0 is held)
  const Scalar half_T2 = period * period / Scalar(2);
  for (int i = 0; i < model.trailer_count(); ++i) {
    const Scalar L = model.lengths()[i], Lh = abs(model.hitch_offsets()[i]);
    const Velocity<Scalar> next = detail::apply_joint(
        L, model.hitch_offsets()[i], Scalar(cos(beta[i])), Scalar(sin(beta[i])), w);
    const Scalar rate = w[0] - next[0];  // beta_i' = omega_(i-1) - omega_i (Eq. 10)
    w = next;
    // |omega_i| = |-L_h c omega + s v| / L <= hypot(L_h omega, v) / L, |v_i| <= hypot(L_h omega,
    // v).
    const Scalar Om_i = hypot(Lh * Om, V) / L, V_i = hypot(Lh * Om, V);
    const Scalar B = Om + Om_i;  // >= |beta_i'|
    // Differentiating Eq. 8 in time with beta_i' bounded by B:
    // |omega_i'| <= (L_h (|omega'| + B |omega|) + |v'| + B |v|) / L, |v_i'| <= L (that numerator).
    const Scalar num = Lh * (dOm + B * Om) + dV + B * V;
    const Scalar dOm_i = num / L, dV_i = num;
    const Scalar D = dOm + dOm_i;  // >= |beta_i''|
    Om = Om_i, V = V_i, dOm = dOm_i, dV = dV_i;

    const Scalar limit = model.joint_limits()[i] - reserve;
    if (!(limit < Constants<Scalar>::infinity())) continue;
    // The bound is for the continuous motion; kNumericMargin keeps a discrete integration of it
    // (RK4 at these step sizes errs by < 1e-12 rad per period) and rounding inside too.
    const Scalar margin = kJointGuardNumericMargin<Scalar> * (Scalar(1) + limit);
    const Scalar a = D * half_T2, b = rate * period;
    const Scalar k = std::min(detail::largest_admissible_factor(a, b, limit - margin - beta[i]),
                              detail::largest_admissible_factor(a, -b, limit - margin + beta[i]));
    if (k < out.factor) {
      out.factor = k;
      out.limiting_joint = i;
    }
  }
  return out;
}

/// A sufficient test, without trigonometry, that joint_guard_factor(model, beta, u, period,
/// reserve) returns k_g = 1 (and no limiting joint): every joint is so far from its limit that
/// the whole command is admissible. false says nothing (the guard must then be evaluated).
/// Derivation: joint_guard_factor returns 1 for joint i when, on both sides, the slack
/// c_i = beta_i,max - reserve - margin_i -+ beta_i is > 0 and a_i + |b_i| <= c_i, with
/// a_i = D_i T^2 / 2 and b_i = beta_i' T (largest_admissible_factor's first exit). Its bounds
/// use hypot(L_h Om, V) for |omega_i| L and |v_i|; hypot(x, y) <= |x| + |y|, so replacing every
/// hypot by the sum gives bounds Om', V', dOm', dV', B' >= Om, V, dOm, dV, B along the whole
/// chain (every other operation is +, * or / of non-negative numbers, monotone in each
/// argument), and |beta_i'| = |omega_(i-1) - omega_i| <= Om_(i-1) + Om_i = B <= B'. Hence
/// a_i + |b_i| <= a'_i + b'_i. Rounding: the guard's and this test's values are each within a
/// relative (1 + eps)^(12 N) of the exact ones (at most twelve roundings per joint, hypot
/// within one ulp); requiring 2 (a'_i + b'_i) <= c'_i, with c'_i = beta_i,max - reserve - margin_i
/// - |beta_i| (<= both c_i, rounding being monotone), covers that as long as
/// (1 + eps)^(24 N) < 2: N < 1.4e6 in float and far more in double. noexcept, no allocation.
template <typename Scalar, int N, typename Derived>
bool joint_guard_inactive(const Vehicle<Scalar, N>& model, const Eigen::MatrixBase<Derived>& beta,
                          const Velocity<Scalar>& u, Scalar period, Scalar reserve = 0) noexcept {
  using std::abs;
  Scalar Om = abs(u[0]), V = abs(u[1]), dOm = 0, dV = 0;
  const Scalar half_T2 = period * period / Scalar(2);
  bool inactive = true;  // no early exit: the loop is short and branch-free
  for (int i = 0; i < model.trailer_count(); ++i) {
    const Scalar L = model.lengths()[i], Lh = abs(model.hitch_offsets()[i]);
    const Scalar V_i = Lh * Om + V, Om_i = V_i / L;  // hypot replaced by the sum
    const Scalar B = Om + Om_i;
    const Scalar num = Lh * (dOm + B * Om) + dV + B * V;
    const Scalar dOm_i = num / L;
    const Scalar D = dOm + dOm_i;
    Om = Om_i, V = V_i, dOm = dOm_i, dV = num;
    const Scalar limit = model.joint_limits()[i] - reserve;
    const Scalar margin = kJointGuardNumericMargin<Scalar> * (Scalar(1) + limit);
    const Scalar c = limit - margin - abs(beta[i]);
    // A joint without a limit is skipped, as by the guard; a non-finite beta_i never passes.
    const bool unlimited = !(limit < Constants<Scalar>::infinity());
    inactive &= abs(beta[i]) <= std::numeric_limits<Scalar>::max() &&
                (unlimited || (c > 0 && Scalar(2) * (D * half_T2 + B * period) <= c));
  }
  return inactive;
}

}  // namespace ntrailer
