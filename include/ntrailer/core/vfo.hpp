// The outer loop: the VFO controller of the last trailer (Section 3.2, Eq. 23-32), for the
// set-point and the tracking task, plus the set-point stop rule (Eq. 43).
#pragma once

#include <ntrailer/core/reference_sample.hpp>
#include <ntrailer/core/types.hpp>

#include <cmath>
#include <limits>

namespace ntrailer {

/// The two motion tasks of Section 2.2.
enum class Task : unsigned char {
  set_point,  ///< drive q_N to a constant q_Nr (Eq. 13); v* = v_v* (Eq. 32)
  tracking,   ///< follow q_Nr(t) (Eq. 14); v* = v_r* (Eq. 31)
};

/// Design parameters of the VFO outer loop.
template <typename Scalar>
struct VfoParams {
  Task task{Task::set_point};
  Scalar k_a{2};            ///< orienting gain k_a > 0 [1/s] (Eq. 25)
  Scalar k_p{1};            ///< position gain k_p > 0 [1/s] (Eq. 25)
  Scalar eta{Scalar(0.8)};  ///< directing gain eta in (0, k_p) [1/s], set-point only (Eq. 32)
  Scalar sigma{-1};         ///< decision factor: -1 backward, +1 forward (Eq. 27)
  Scalar epsilon{0};        ///< envelope on ||h*|| [m/s], >= 0 (Remark 1, Eq. 33-34)
};

/// What the outer loop keeps between control instants: the last theta_a (Eq. 27, 29), and the
/// direction g(theta_Nr) of the last set-point, so that a constant set-point costs no sine or
/// cosine after its first instant.
template <typename Scalar>
struct VfoMemory {
  Scalar theta_a{0};
  bool has_theta_a{false};
  bool has_reference_direction{false};  ///< reference_direction is g(reference_theta)
  Scalar reference_theta{0};            ///< theta_Nr of reference_direction [rad]
  Vec2<Scalar> reference_direction{Vec2<Scalar>::Zero()};  ///< [cos theta_Nr, sin theta_Nr]
};

namespace detail {
// g(theta_Nr) = [cos theta_Nr, sin theta_Nr], recomputed only when theta_Nr changes.
template <typename Scalar>
inline const Vec2<Scalar>& reference_direction(Scalar theta_r, VfoMemory<Scalar>& memory) noexcept {
  using std::cos;
  using std::sin;
  if (!memory.has_reference_direction || !(memory.reference_theta == theta_r)) {
    memory.reference_direction = {cos(theta_r), sin(theta_r)};
    memory.reference_theta = theta_r;
    memory.has_reference_direction = true;
  }
  return memory.reference_direction;
}
}  // namespace detail

/// The outer loop's result at one instant.
template <typename Scalar>
struct VfoOutput {
  Velocity<Scalar> phi{Velocity<Scalar>::Zero()};  ///< Phi = [phi_omega, phi_v] (Eq. 23)
  Vec3<Scalar> error{Vec3<Scalar>::Zero()};        ///< e = [e_theta, e_x, e_y] (Eq. 16)
  Vec2<Scalar> h_star{Vec2<Scalar>::Zero()};       ///< h* = k_p e* + v* (Eq. 25) [m/s]
  Scalar h_a{0};                                   ///< h_a (Eq. 25) [rad/s]
  Scalar theta_a{0};                               ///< auxiliary orientation (Eq. 27) [rad]
  Scalar theta_a_dot{0};                           ///< Eq. 28 [rad/s]
  bool in_envelope{false};                         ///< ||h*|| <= epsilon: theta_a held
};

/// Eq. 16: e = [F(theta_r - theta_N), x_r - x_N, y_r - y_N].
template <typename Scalar>
Vec3<Scalar> posture_error(const Posture<Scalar>& reference, const Posture<Scalar>& q) noexcept {
  return {wrap_to_pi(reference.theta - q.theta), reference.x - q.x, reference.y - q.y};
}

/// ||W e|| with W = diag{w, 1, 1} (Eq. 17).
template <typename Scalar>
Scalar weighted_error_norm(const Vec3<Scalar>& e, Scalar w) noexcept {
  using std::sqrt;
  const Scalar we = w * e[0];
  return sqrt(we * we + e[1] * e[1] + e[2] * e[2]);
}

/// Eq. 43: the set-point task stops (Phi = 0) while ||W e|| <= delta.
template <typename Scalar>
bool within_precision(const Vec3<Scalar>& e, Scalar w, Scalar delta) noexcept {
  return weighted_error_norm(e, w) <= delta;
}

namespace detail {
// Eq. 23-32 with e = [e_theta, e_x, e_y] (Eq. 16) and g_2(q_N) = [c, s] = [cos theta_N,
// sin theta_N] computed by the caller: vfo_control() below, and the cascaded controller, which
// evaluates every sine and cosine of its step in one run of calls before this kernel so that
// only atan2 is called while the kernel's values are alive (a call clobbers every vector
// register).
template <typename Scalar>
NTRAILER_ALWAYS_INLINE VfoOutput<Scalar> vfo_kernel(const VfoParams<Scalar>& p,
                                                    const ReferenceSample<Scalar>& ref,
                                                    const Posture<Scalar>& q, Scalar e_theta,
                                                    Scalar e_x, Scalar e_y, Scalar c, Scalar s,
                                                    VfoMemory<Scalar>& memory) noexcept {
  using std::atan2;
  using std::sqrt;
  // The kernel works on scalars: 2-vectors assembled from separately computed parts (sincos
  // writes its two results apart) and read back as one would stall on store forwarding.
  VfoOutput<Scalar> out;
  out.error = {e_theta, e_x, e_y};

  // Eq. 30-32: the feed-forward velocity v*. Only the set-point task needs ||e*|| and
  // g(theta_Nr) (Eq. 32); tracking takes v_r* as given (Eq. 31).
  const bool set_point = p.task == Task::set_point;
  Scalar e_norm = 0, g_rx = 0, g_ry = 0, vx, vy;
  if (set_point) {
    e_norm = sqrt(e_x * e_x + e_y * e_y);
    const Vec2<Scalar>& g_r = detail::reference_direction(ref.posture.theta, memory);
    g_rx = g_r.x();
    g_ry = g_r.y();
    const Scalar gain = -p.eta * p.sigma * e_norm;  // (32)
    vx = gain * g_rx;
    vy = gain * g_ry;
  } else {
    vx = ref.velocity.x();  // (31)
    vy = ref.velocity.y();
  }

  // Eq. 25: h* and Eq. 23: the pushing control phi_v = h*^T g_2(q_N).
  const Scalar hx = p.k_p * e_x + vx, hy = p.k_p * e_y + vy;
  out.h_star = {hx, hy};
  const Scalar phi_v = hx * c + hy * s;
  const Scalar h2 = hx * hx + hy * hy;

  // ||h*|| > epsilon, compared squared (epsilon >= 0): no square root. Below ||h*||^2 = min
  // normal theta_a is as indeterminate as at 0 (Atan2c(0, 0), Remark 1) and Eq. 28's division by
  // ||h*||^2 would overflow: it is treated as inside the envelope.
  if (h2 > p.epsilon * p.epsilon && h2 >= std::numeric_limits<Scalar>::min()) {
    // Eq. 28 first: theta_a' does not depend on theta_a, and once it is computed only it and
    // phi_v stay alive across the call to atan2.
    // h*' in closed form with v_N = phi_v.
    Scalar hdx, hdy;
    if (set_point) {
      const Scalar edx = -phi_v * c, edy = -phi_v * s;  // e*' = -v_N g
      const Scalar e_norm_dot = e_norm > 0 ? (e_x * edx + e_y * edy) / e_norm : Scalar(0);
      const Scalar gain_dot = p.eta * p.sigma * e_norm_dot;
      hdx = p.k_p * edx - gain_dot * g_rx;
      hdy = p.k_p * edy - gain_dot * g_ry;
    } else {
      hdx = p.k_p * (ref.velocity.x() - phi_v * c) + ref.acceleration.x();
      hdy = p.k_p * (ref.velocity.y() - phi_v * s) + ref.acceleration.y();
    }
    // Eq. 28.
    out.theta_a_dot = (hdy * hx - hy * hdx) / h2;

    // Eq. 27: theta_a = Atan2c(sigma h_y, sigma h_x), discrete branch rule.
    // sigma is exactly -1 or +1 (check_controller): sigma h is h or -h, a sign flip instead of a
    // multiplication on the way into atan2.
    const bool backward = p.sigma < 0;
    const Scalar raw = atan2(backward ? -hy : hy, backward ? -hx : hx);
    out.theta_a = nearest_branch(raw, memory.has_theta_a ? memory.theta_a : q.theta);
    memory.theta_a = out.theta_a;
    memory.has_theta_a = true;
  } else {
    out.in_envelope = true;
    out.theta_a = memory.has_theta_a ? memory.theta_a : q.theta;
    out.theta_a_dot = 0;
  }

  // Eq. 25-26: h_a = k_a e_a + theta_a', e_a = theta_a - theta_N; Eq. 23: Phi = [h_a, phi_v].
  out.h_a = p.k_a * (out.theta_a - q.theta) + out.theta_a_dot;
  out.phi = {out.h_a, phi_v};
  return out;
}
}  // namespace detail

/// Eq. 23-32: the VFO control function Phi for the last trailer at posture q (its estimate).
/// Conventions:
/// - theta_a is a discrete Atan2c: the first value is on the branch nearest theta_N, each later
///   one on the branch nearest the previous theta_a; while ||h*|| <= epsilon it keeps its last
///   value (theta_N if none yet) and theta_a' = 0 (Eq. 27-29, Remark 1).
/// - theta_a' (Eq. 28) uses h*' in closed form with the nominal velocity v_N = phi_v:
///   tracking h*' = k_p (v_r* - phi_v g) + (v_r*)', set-point e*' = -phi_v g and
///   h*' = k_p e*' + (v_v*)' with d||e*||/dt = (e* . e*') / ||e*|| (0 at e* = 0),
///   g = [cos theta_N, sin theta_N].
template <typename Scalar>
inline VfoOutput<Scalar> vfo_control(const VfoParams<Scalar>& p, const ReferenceSample<Scalar>& ref,
                                     const Posture<Scalar>& q, VfoMemory<Scalar>& memory) noexcept {
  using std::cos;
  using std::sin;
  // Eq. 16, as posture_error().
  const Scalar e_x = ref.posture.x - q.x, e_y = ref.posture.y - q.y;
  const Scalar e_theta = wrap_to_pi(ref.posture.theta - q.theta);
  return detail::vfo_kernel(p, ref, q, e_theta, e_x, e_y, Scalar(cos(q.theta)),
                            Scalar(sin(q.theta)), memory);
}

}  // namespace ntrailer
