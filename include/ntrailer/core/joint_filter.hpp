// A joint-limit safety filter on the tractor's command (beyond the paper; derivation and
// certificate in docs/joint-guard.md, "The filter"). The joint rates are affine in the tractor's
// input, beta' = A(beta) u_0 (Eq. 8-11), so a discrete control barrier condition on every
// h_i = beta_i,max -+ beta_i is a pair of half-planes in the (omega_0, v_0) plane. The filter
// returns the command nearest the cascade's (after the wheel scaling of Eq. 37-40) in the
// weighted norm (l d omega)^2 + (d v)^2 inside those half-planes and the wheel limits: a
// projection onto a convex polygon with 2 N + 4 edges, found exactly in O(N^2) without
// iteration. The manoeuvre keeps its speed: the filter turns the tractor away from a limit instead
// of stopping it, as the guard's factor k_g (core/joint_bound.hpp) does. That bound is applied
// to the result too, so the filter keeps the guard's guarantee whatever it computes.
// noexcept, no allocation after construction, bounded time.
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/joint_bound.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ntrailer {

/// Tuning of the joint-limit filter.
template <typename Scalar>
struct JointFilterParams {
  /// alpha [1/s]: the barrier lets each joint approach its limit no faster than alpha times the
  /// distance left, beta_i' <= alpha (beta_i,max - b_i - beta_i); > 0 with alpha T < 1
  Scalar rate{Scalar(4)};
  /// l [m]: the filter's cost is (l (omega_0 - omega_0c))^2 + (v_0 - v_0c)^2, so a small l makes
  /// turning cheap against slowing down; > 0
  Scalar turn_length{Scalar(0.05)};
};

/// Checks the filter's parameters for the control period T [s].
template <typename Scalar>
CheckResult check_joint_filter(const JointFilterParams<Scalar>& p, Scalar period) noexcept {
  using std::isfinite;
  if (!isfinite(p.rate) || !(p.rate > 0) || !(p.rate * period < 1))
    return CheckResult::fail("joint_guard", -1, "filter_rate", double(p.rate),
                             "must be > 0 and below 1 / control_period");
  if (!isfinite(p.turn_length) || !(p.turn_length > 0))
    return CheckResult::fail("joint_guard", -1, "filter_turn_length", double(p.turn_length),
                             "must be > 0");
  return CheckResult::pass();
}

/// The filter's verdict on one command.
template <typename Scalar>
struct FilteredCommand {
  Velocity<Scalar> command{Velocity<Scalar>::Zero()};  ///< u_0 to hold over the next period
  /// <u_0, u_0c> / ||u_0c||^2 in the wheels' metric v^2 + (b omega / 2)^2, clamped to [0, 1]:
  /// how much of the cascade's command survives (1 when the filter is inactive or u_0c = 0);
  /// what the recovery watches for a deadlock, as it watches k_g in the guard
  Scalar progress{1};
  Scalar factor{1};        ///< k_g of the final bound applied to the filtered command
  int limiting_joint{-1};  ///< 0-based joint whose barrier (or bound) the result touches, or -1
  bool active{false};      ///< the command differs from u_0c
  bool feasible{true};     ///< the barrier polygon had a point; else k_g u_0c (the guard's law)
};

/// The joint-limit filter for one vehicle: its workspace (the rows of A and the barriers' right
/// sides, dim N each), sized once by the constructor.
///
/// The certificate (docs/joint-guard.md): with the result held over [t_k, t_k + T], every
/// |beta_i| <= beta_i,max - reserve on the whole period, for the true continuous nSNT motion, if
/// it holds at t_k; the final bound (joint_guard_factor) makes this so for any command. The
/// barrier is what keeps that bound at k_g = 1: a command inside the polygon has
/// +-beta_i' <= alpha (c_i -+ ... - b_i) with the buffer b_i = D_i T^2, D_i >= |beta_i''| for the
/// cascade's command, so the joint settles b_i inside the guard's slack c_i, where the guard's
/// quadratic k^2 D_i T^2 / 2 + k r_i T <= c_i holds at k = 1.
template <typename Scalar, int N = kDynamic>
class JointFilter {
 public:
  using Joints = JointVector<Scalar, N>;

  /// Allocates the workspace (filter() does not).
  explicit JointFilter(int trailer_count)
      : a_omega_(trailer_count),
        a_v_(trailer_count),
        h_plus_(trailer_count),
        h_minus_(trailer_count),
        rows_(2 * trailer_count + 4, 3) {}

  /// The filtered command for the (wheel-scaled) cascade command u at joints beta, held over
  /// `period` T [s], with every limit tightened by `reserve` [rad] (see joint_guard_factor).
  /// noexcept, no allocation; O(N) when far from every limit (a trig-free test), O(N) with N
  /// sine-cosine pairs when u already meets every barrier, else O(N^2).
  template <typename Derived>
  FilteredCommand<Scalar> filter(const Vehicle<Scalar, N>& model,
                                 const Eigen::MatrixBase<Derived>& beta, const Velocity<Scalar>& u,
                                 const JointFilterParams<Scalar>& p, Scalar period,
                                 Scalar reserve = 0) noexcept {
    using std::abs;
    using std::cos;
    using std::sin;
    FilteredCommand<Scalar> out;
    out.command = u;
    const int n = model.trailer_count();
    const Scalar T = period, alpha = p.rate, inf = Constants<Scalar>::infinity();
    // Pass 1, trig-free: B_i >= |beta_i'| and D_i >= |beta_i''| for u held (joint_guard_inactive's
    // sums for the guard's hypot), each barrier's right side, and whether u already meets every
    // barrier (|beta_i'| <= B_i <= both sides) with the guard's bound at k_g = 1 (its test).
    bool pass = true;
    {
      Scalar Om = abs(u[0]), V = abs(u[1]), dOm = 0, dV = 0;
      for (int i = 0; i < n; ++i) {
        const Scalar L = model.lengths()[i], Lh = abs(model.hitch_offsets()[i]);
        const Scalar V_i = Lh * Om + V, Om_i = V_i / L;
        const Scalar B = Om + Om_i;
        const Scalar num = Lh * (dOm + B * Om) + dV + B * V;
        const Scalar dOm_i = num / L;
        const Scalar D = dOm + dOm_i;
        Om = Om_i, V = V_i, dOm = dOm_i, dV = num;
        const Scalar limit = model.joint_limits()[i] - reserve;
        if (!(limit < inf)) {
          h_plus_[i] = h_minus_[i] = inf;
          continue;
        }
        const Scalar margin = kJointGuardNumericMargin<Scalar> * (Scalar(1) + limit);
        // The buffer b_i = D_i T^2: twice what the curvature of the held motion adds in a period.
        const Scalar slack = limit - margin - D * T * T;
        h_plus_[i] = alpha * (slack - beta[i]);   // beta_i' <= h+_i
        h_minus_[i] = alpha * (slack + beta[i]);  // -beta_i' <= h-_i
        const Scalar c = limit - margin - abs(beta[i]);
        pass &= abs(beta[i]) <= std::numeric_limits<Scalar>::max() && B <= h_plus_[i] &&
                B <= h_minus_[i] && c > 0 && Scalar(2) * (D * T * T / Scalar(2) + B * T) <= c;
      }
    }
    if (pass) return out;

    // Pass 2: the rows a_i = d beta_i' / d u_0 (Eq. 8-10 on the unit inputs), and the map
    // F = J_N ... J_1 (Eq. 11) from u_0 to the last trailer's velocity u_N, column by column.
    Velocity<Scalar> w_omega{Scalar(1), Scalar(0)}, w_v{Scalar(0), Scalar(1)};
    bool inside = true;
    for (int i = 0; i < n; ++i) {
      const Scalar L = model.lengths()[i], Lh = model.hitch_offsets()[i];
      const Scalar c = cos(beta[i]), s = sin(beta[i]);
      const Velocity<Scalar> next_omega = detail::apply_joint(L, Lh, c, s, w_omega);
      const Velocity<Scalar> next_v = detail::apply_joint(L, Lh, c, s, w_v);
      a_omega_[i] = w_omega[0] - next_omega[0];
      a_v_[i] = w_v[0] - next_v[0];
      w_omega = next_omega, w_v = next_v;
      const Scalar r = a_omega_[i] * u[0] + a_v_[i] * u[1];
      inside &= r <= h_plus_[i] && -r <= h_minus_[i];
    }
    // u within every barrier (and, as given, the wheel limits): kept if the guard's bound holds
    // at k_g = 1 with the exact rates.
    if (inside && holds_at_full_command(model, beta, u, T, reserve)) return out;

    // The filter works on x = u_N = F u_0, the VFO's own command (Eq. 20: u_0 = F^-1 u_N): the
    // joint rates are affine in it as well, a_i F^-1 x, and far better conditioned, since the
    // backward propagation (Eq. 12) amplifies a change of omega_N at every joint (by about
    // prod L_j / L_hj), where a change of omega_0 reaches the last joints attenuated by the same
    // factor. det F = prod(-L_hi / L_i) != 0 (Eq. 8).
    const Scalar det = w_omega[0] * w_v[1] - w_v[0] * w_omega[1];
    Mat2<Scalar> M;  // F^-1: u_0 = M x
    M << w_v[1] / det, -w_v[0] / det, -w_omega[1] / det, w_omega[0] / det;
    const Scalar l = p.turn_length;
    // The polygon in z = (l omega_N, v_N), where the cost is Euclidean: rows k = 2 i (+) and
    // 2 i + 1 (-) for the joints, 2 N .. 2 N + 3 for the wheels (Eq. 37: |v_0 +- b omega_0 / 2|
    // <= r omega_w,max), each a row of u_0 times M, stored as [a_z, h].
    const TractorParams<Scalar>& tr = model.tractor();
    const int rows = 2 * n + (tr.has_wheel_limit() ? 4 : 0);
    const Scalar half_b = tr.wheel_base / Scalar(2);
    auto put = [&](int k, Scalar r0, Scalar r1, Scalar h) {
      rows_(k, 0) = (r0 * M(0, 0) + r1 * M(1, 0)) / l;
      rows_(k, 1) = r0 * M(0, 1) + r1 * M(1, 1);
      rows_(k, 2) = h;
    };
    for (int i = 0; i < n; ++i) {
      put(2 * i, a_omega_[i], a_v_[i], h_plus_[i]);
      put(2 * i + 1, -a_omega_[i], -a_v_[i], h_minus_[i]);
    }
    if (tr.has_wheel_limit()) {
      const Scalar wheel_v = tr.wheel_radius * tr.max_wheel_speed;
      put(2 * n, half_b, Scalar(1), wheel_v);
      put(2 * n + 1, -half_b, Scalar(-1), wheel_v);
      put(2 * n + 2, -half_b, Scalar(1), wheel_v);
      put(2 * n + 3, half_b, Scalar(-1), wheel_v);
    }
    const Vec2<Scalar> zc{l * (w_omega[0] * u[0] + w_v[0] * u[1]),
                          w_omega[1] * u[0] + w_v[1] * u[1]};
    Vec2<Scalar> best = zc;
    int best_row = -1;
    if (!inside) {
      // The projection of z_c lies on an edge: on each line a_k z = h_k, the part inside every
      // other half-plane is an interval [lo, hi] of t in z = p0 + t d; the nearest point of the
      // line's interval to z_c is z_c's projection clamped to it. The nearest over all edges is
      // the projection onto the polygon (convex). 2 N + 4 lines of 2 N + 3 tests each.
      Scalar best_d2 = inf;
      for (int k = 0; k < rows; ++k) {
        const Scalar a0 = rows_(k, 0), a1 = rows_(k, 1), h = rows_(k, 2);
        const Scalar n2 = a0 * a0 + a1 * a1;
        if (!(h < inf) || !(n2 > 0)) continue;
        const Scalar p0x = a0 * (h / n2), p0y = a1 * (h / n2);
        const Scalar inv = Scalar(1) / std::sqrt(n2), dx = -a1 * inv, dy = a0 * inv;
        Scalar lo = -inf, hi = inf;
        bool empty = false;
        for (int j = 0; j < rows && !empty; ++j) {
          const Scalar b0 = rows_(j, 0), b1 = rows_(j, 1), g = rows_(j, 2);
          if (j == k || !(g < inf)) continue;
          const Scalar gd = b0 * dx + b1 * dy, r = g - (b0 * p0x + b1 * p0y);
          if (abs(gd) <= Constants<Scalar>::epsilon() * (abs(b0) + abs(b1)))
            empty = r < 0;  // parallel: the whole line is inside half-plane j or outside it
          else if (gd > 0)
            hi = std::min(hi, r / gd);
          else
            lo = std::max(lo, r / gd);
        }
        if (empty || !(lo <= hi)) continue;
        const Scalar t = std::clamp(Scalar((zc[0] - p0x) * dx + (zc[1] - p0y) * dy), lo, hi);
        const Vec2<Scalar> z{p0x + t * dx, p0y + t * dy};
        const Scalar d2 = (z - zc).squaredNorm();
        if (d2 < best_d2) best_d2 = d2, best = z, best_row = k;
      }
      if (!(best_d2 < inf)) {
        // No edge has a point: the barriers exclude each other (joints pushed inside their
        // buffers). The guard's law: u_0c scaled by k_g.
        const JointGuardFactor<Scalar> g = joint_guard_factor(model, beta, u, T, reserve);
        out.command = g.factor * u;
        out.factor = out.progress = g.factor;
        out.limiting_joint = g.limiting_joint;
        out.active = g.factor < 1;
        out.feasible = false;
        return out;
      }
    }
    // Back to u_0; the wheel scaling (Eq. 38-40) removes a rounding excess of the wheel rows
    // (k_s <= 1 keeps a point of the polygon in it: every half-plane contains u_0 = 0 or the
    // guard's bound below takes over), and the guard's bound certifies the period.
    const Velocity<Scalar> x{best[0] / l, best[1]};
    const ScaledCommand<Scalar> s = scale_command(tr, best_row < 0 ? u : Velocity<Scalar>(M * x));
    JointGuardFactor<Scalar> g;
    if (!holds_at_full_command(model, beta, s.command, T, reserve))
      g = joint_guard_factor(model, beta, s.command, T, reserve);
    out.command = g.factor * s.command;
    out.factor = g.factor;
    out.active = true;
    out.limiting_joint = g.factor < 1                          ? g.limiting_joint
                         : (best_row >= 0 && best_row < 2 * n) ? best_row / 2
                                                               : -1;
    // Progress in the wheels' metric (Eq. 37: omega_R^2 + omega_L^2 is proportional to
    // v_0^2 + (b omega_0 / 2)^2), on u_0 rather than on x: a small change of omega_N can cost the
    // tractor most of its motion.
    const Scalar nc = half_b * half_b * u[0] * u[0] + u[1] * u[1];
    if (nc > 0) {
      const Scalar along = half_b * half_b * out.command[0] * u[0] + out.command[1] * u[1];
      out.progress = std::clamp(along / nc, Scalar(0), Scalar(1));
    }
    return out;
  }

 private:
  // Whether joint_guard_factor(model, beta, u, T, reserve) is 1 by its first exit, a_i + |b_i| <=
  // c_i on both sides of every limited joint: with the exact rates r_i = a_i u (the rows of the
  // last call's pass 2, at this beta) and D_i from the trig-free sums (>= the guard's hypot
  // bound, as in joint_guard_inactive). The rates differ from the guard's own evaluation by
  // rounding only (a few ulps of |r_i| T), which its margin m covers as it covers its own.
  template <typename Derived>
  bool holds_at_full_command(const Vehicle<Scalar, N>& model,
                             const Eigen::MatrixBase<Derived>& beta, const Velocity<Scalar>& u,
                             Scalar T, Scalar reserve) const noexcept {
    using std::abs;
    Scalar Om = abs(u[0]), V = abs(u[1]), dOm = 0, dV = 0;
    bool holds = true;
    for (int i = 0; i < model.trailer_count(); ++i) {
      const Scalar L = model.lengths()[i], Lh = abs(model.hitch_offsets()[i]);
      const Scalar V_i = Lh * Om + V, Om_i = V_i / L;
      const Scalar B = Om + Om_i;
      const Scalar num = Lh * (dOm + B * Om) + dV + B * V;
      const Scalar dOm_i = num / L;
      const Scalar D = dOm + dOm_i;
      Om = Om_i, V = V_i, dOm = dOm_i, dV = num;
      const Scalar limit = model.joint_limits()[i] - reserve;
      if (!(limit < Constants<Scalar>::infinity())) continue;
      const Scalar margin = kJointGuardNumericMargin<Scalar> * (Scalar(1) + limit);
      const Scalar a = D * T * T / Scalar(2), b = abs(a_omega_[i] * u[0] + a_v_[i] * u[1]) * T;
      const Scalar c = limit - margin - abs(beta[i]);
      holds &= c > 0 && a + b <= c;
    }
    return holds;
  }

  using Rows = Eigen::Matrix<Scalar, N == kDynamic ? kDynamic : 2 * N + 4, 3>;
  Joints a_omega_;  ///< d beta_i' / d omega_0 (dim N)
  Joints a_v_;      ///< d beta_i' / d v_0 [1/m] (dim N)
  Joints h_plus_;   ///< alpha (beta_i,max - margin - b_i - beta_i) [rad/s] (dim N)
  Joints h_minus_;  ///< alpha (beta_i,max - margin - b_i + beta_i) [rad/s] (dim N)
  Rows rows_;       ///< the polygon's rows in z, [a_z, h] (2 N + 4 x 3)
};

}  // namespace ntrailer
