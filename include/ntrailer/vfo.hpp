// The outer loop: the VFO controller of the last trailer (Section 3.2, Eq. 23-32), for the
// set-point and the tracking task, plus the set-point stop rule (Eq. 43).
#pragma once

#include <ntrailer/reference.hpp>
#include <ntrailer/types.hpp>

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

/// What the outer loop keeps between control instants: the last theta_a (Eq. 27, 29).
template <typename Scalar>
struct VfoMemory {
  Scalar theta_a{0};
  bool has_theta_a{false};
};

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
VfoOutput<Scalar> vfo_control(const VfoParams<Scalar>& p, const ReferenceSample<Scalar>& ref,
                              const Posture<Scalar>& q, VfoMemory<Scalar>& memory) noexcept {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  VfoOutput<Scalar> out;
  out.error = posture_error(ref.posture, q);
  const Vec2<Scalar> e_star = out.error.template tail<2>();
  const Vec2<Scalar> g{cos(q.theta), sin(q.theta)};

  // Eq. 30-32: the feed-forward velocity v*.
  const bool set_point = p.task == Task::set_point;
  const Scalar e_norm = e_star.norm();
  const Vec2<Scalar> g_r{cos(ref.posture.theta), sin(ref.posture.theta)};
  const Vec2<Scalar> v_star = set_point ? Vec2<Scalar>(-p.eta * p.sigma * e_norm * g_r)  // (32)
                                        : ref.velocity;                                  // (31)

  // Eq. 25: h* and Eq. 23: the pushing control phi_v = h*^T g_2(q_N).
  out.h_star = p.k_p * e_star + v_star;
  const Scalar phi_v = out.h_star.dot(g);
  const Scalar hx = out.h_star.x(), hy = out.h_star.y();
  const Scalar h2 = hx * hx + hy * hy;

  // Below ||h*|| = sqrt(min normal) theta_a is as indeterminate as at 0 (Atan2c(0, 0), Remark 1)
  // and Eq. 28's division by ||h*||^2 would overflow: it is treated as inside the envelope.
  if (sqrt(h2) > p.epsilon && h2 >= std::numeric_limits<Scalar>::min()) {
    // Eq. 27: theta_a = Atan2c(sigma h_y, sigma h_x), discrete branch rule.
    const Scalar raw = atan2(p.sigma * hy, p.sigma * hx);
    out.theta_a = nearest_branch(raw, memory.has_theta_a ? memory.theta_a : q.theta);
    memory.theta_a = out.theta_a;
    memory.has_theta_a = true;

    // h*' in closed form with v_N = phi_v.
    Vec2<Scalar> h_dot;
    if (set_point) {
      const Vec2<Scalar> e_star_dot = -phi_v * g;
      const Scalar e_norm_dot = e_norm > 0 ? e_star.dot(e_star_dot) / e_norm : Scalar(0);
      h_dot = p.k_p * e_star_dot - p.eta * p.sigma * e_norm_dot * g_r;
    } else {
      h_dot = p.k_p * (ref.velocity - phi_v * g) + ref.acceleration;
    }
    // Eq. 28.
    out.theta_a_dot = (h_dot.y() * hx - hy * h_dot.x()) / h2;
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

}  // namespace ntrailer
