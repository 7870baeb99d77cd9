// The cascaded VFO controller (Section 3, Fig. 4): the VFO outer loop for the last trailer
// (Eq. 23-32), the inner loop that carries its velocity to the tractor through the inverse joint
// matrices (Eq. 18-21), the wheel-speed scaling (Eq. 37-40) and the set-point stop rule (Eq. 43).
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/reference_sample.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/status.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/core/vfo.hpp>

#include <cmath>

namespace ntrailer {

/// Everything the cascaded controller is tuned with, besides its vehicle model.
template <typename Scalar>
struct ControllerParams {
  VfoParams<Scalar> vfo;
  /// w of W = diag{w, 1, 1}, in (0, 1] (Eq. 17, 43); set-point only.
  Scalar w{Scalar(0.0316227766016838)};
  /// delta >= 0 [m]: the set-point stop precision on ||W e|| (Eq. 43); set-point only.
  Scalar delta{Scalar(0.02)};
};

/// Checks the conditions the paper states as necessary: k_a, k_p > 0; sigma in {-1, +1};
/// epsilon >= 0; set-point: eta in (0, k_p) (Eq. 32), w in (0, 1] (Eq. 17), delta >= 0 and
/// epsilon <= delta (Eq. 33). All finite.
template <typename Scalar>
CheckResult check_controller(const ControllerParams<Scalar>& c) noexcept {
  using std::isfinite;
  const VfoParams<Scalar>& v = c.vfo;
  if (!isfinite(v.k_a) || !(v.k_a > 0))
    return CheckResult::fail("controller", -1, "k_a", double(v.k_a), "must be a finite number > 0");
  if (!isfinite(v.k_p) || !(v.k_p > 0))
    return CheckResult::fail("controller", -1, "k_p", double(v.k_p), "must be a finite number > 0");
  if (!(v.sigma == Scalar(-1) || v.sigma == Scalar(1)))
    return CheckResult::fail("controller", -1, "sigma", double(v.sigma),
                             "must be -1 (backward) or +1 (forward)");
  if (!isfinite(v.epsilon) || !(v.epsilon >= 0))
    return CheckResult::fail("controller", -1, "epsilon", double(v.epsilon),
                             "must be a finite number >= 0");
  if (v.task == Task::set_point) {
    if (!isfinite(v.eta) || !(v.eta > 0 && v.eta < v.k_p))
      return CheckResult::fail("controller", -1, "eta", double(v.eta),
                               "must lie in (0, k_p) (Eq. 32)");
    if (!isfinite(c.w) || !(c.w > 0 && c.w <= 1))
      return CheckResult::fail("controller", -1, "w", double(c.w), "must lie in (0, 1] (Eq. 17)");
    if (!isfinite(c.delta) || !(c.delta >= 0))
      return CheckResult::fail("controller", -1, "delta", double(c.delta),
                               "must be a finite number >= 0");
    if (!(v.epsilon <= c.delta))
      return CheckResult::fail("controller", -1, "epsilon", double(v.epsilon),
                               "must not exceed delta for the set-point task (Eq. 33)");
  }
  return CheckResult::pass();
}

/// Result of one control step: the command and its diagnostics.
template <typename Scalar>
struct ControlOutput {
  ControlStatus status{ControlStatus::ok};
  Velocity<Scalar> command{Velocity<Scalar>::Zero()};  ///< u_0s = [omega_0, v_0] to apply
  Velocity<Scalar> nominal{Velocity<Scalar>::Zero()};  ///< u_0c before scaling (Eq. 20)
  Velocity<Scalar> phi{Velocity<Scalar>::Zero()};      ///< u_Nc = Phi (Eq. 23), 0 when stopped
  WheelSpeeds<Scalar> wheels;                          ///< T^-1 u_0s [rad/s]
  Scalar scale{1};                                     ///< k_s (Eq. 38)
  bool saturated{false};                               ///< k_s < 1
  Vec3<Scalar> error{Vec3<Scalar>::Zero()};            ///< e (Eq. 16)
  Scalar weighted_error_norm{0};                       ///< ||W e|| (Eq. 17)
  Scalar theta_a{0};                                   ///< Eq. 27 [rad]
  Scalar theta_a_dot{0};                               ///< Eq. 28 [rad/s]
  bool in_envelope{false};                             ///< ||h*|| <= epsilon (Remark 1)
  /// 0, except when the product of the J_i^-1 overflows: then `nominal` is u_0c's direction
  /// (max-norm in [1, 2)), u_0c = nominal * 2^nominal_exponent, and the command is still Eq. 40.
  int nominal_exponent{0};
};

/// Eq. 20: u_0c = J_1^-1(beta_1) ... J_N^-1(beta_N) Phi, with the controller's model.
template <typename Scalar, int N, typename Derived>
Velocity<Scalar> inner_loop(const Vehicle<Scalar, N>& model, const Eigen::MatrixBase<Derived>& beta,
                            const Velocity<Scalar>& phi) noexcept {
  return propagate_from_last_trailer(model, beta, phi);
}

/// The cascaded VFO controller. `model` is the controller's own idea of the vehicle (lengths,
/// offsets, r, b, omega_w,max), which may differ from the true one.
/// Holds only the outer loop's memory (theta_a); step() is noexcept and allocates nothing.
template <typename Scalar, int N = kDynamic>
class CascadedVfoController {
 public:
  using Joints = JointVector<Scalar, N>;

  /// Throws InvalidParameter (prefix "controller.") when a parameter breaks its rule.
  CascadedVfoController(const Vehicle<Scalar, N>& model, const ControllerParams<Scalar>& params)
      : model_(model), params_(params) {
    if (const CheckResult c = check_controller(params); !c) detail::raise(c);
    // Eq. 9's constant factors, once: the step then multiplies instead of dividing.
    const int n = model_.trailer_count();
    chain_a_.resize(n);
    chain_b_.resize(n);
    for (int i = 0; i < n; ++i) {
      chain_b_[i] = Scalar(1) / model_.hitch_offsets()[i];
      chain_a_[i] = -model_.lengths()[i] * chain_b_[i];
    }
  }

  /// One control step at a control instant.
  /// @param reference the reference posture (and, for tracking, its derivatives) at this instant
  /// @param q_N       the last trailer's posture (measured or estimated) [rad, m, m]
  /// @param beta      measured joint angles beta_1..beta_N [rad] (dim N)
  /// noexcept, no allocation. Whatever the inputs, the command is finite and its wheel speeds
  /// (`wheels`, = T^-1 command) satisfy |omega_R|, |omega_L| <= omega_w,max exactly in floating
  /// point. A non-finite input or a beta of the wrong size gives a zero command and
  /// invalid_input; a result that cannot be represented gives a zero command and
  /// numerical_failure. A chain whose J_i^-1 product overflows still gets its Eq. 40 command
  /// (see nominal_exponent) when the wheels are limited.
  ControlOutput<Scalar> step(const ReferenceSample<Scalar>& reference, const Posture<Scalar>& q_N,
                             const Eigen::Ref<const Joints>& beta) noexcept {
    using std::cos;
    using std::sin;
    // One ControlOutput, returned by name from every exit (no copy of it on return).
    ControlOutput<Scalar> out;
    const int n = model_.trailer_count();
    if (beta.size() != n || !finite_inputs(reference, q_N, beta)) {
      out.status = ControlStatus::invalid_input;
      out.theta_a = memory_.theta_a;
      return out;
    }
    // g_2(q_N) for Eq. 23-28, before the kernel's values are alive (a call clobbers every vector
    // register).
    const Scalar c_N = cos(q_N.theta), s_N = sin(q_N.theta);
    // Eq. 16.
    const Scalar e_x = reference.posture.x - q_N.x, e_y = reference.posture.y - q_N.y;
    const Scalar e_theta = wrap_to_pi(reference.posture.theta - q_N.theta);
    const VfoOutput<Scalar> vfo =
        detail::vfo_kernel(params_.vfo, reference, q_N, e_theta, e_x, e_y, c_N, s_N, memory_);
    out.error = vfo.error;
    out.weighted_error_norm = weighted_error_norm(vfo.error, params_.w);
    out.theta_a = vfo.theta_a;
    out.theta_a_dot = vfo.theta_a_dot;
    out.in_envelope = vfo.in_envelope;

    // Eq. 43: the set-point task stops within precision.
    if (params_.vfo.task == Task::set_point && out.weighted_error_norm <= params_.delta) {
      out.status = ControlStatus::goal_reached;
      return out;
    }
    if (!(vfo.phi[0] * 0 + vfo.phi[1] * 0 == 0)) {  // not finite (x * 0 is NaN for inf, NaN)
      numerical_failure(out);
      return out;
    }
    out.phi = vfo.phi;
    out.nominal = propagate_chain(beta, vfo.phi);  // Eq. 20-21
    const bool finite = out.nominal[0] * 0 + out.nominal[1] * 0 == 0;
    if (!finite) {
      // The product of the J_i^-1 left the range of Scalar: carry the direction instead.
      const NormalizedVelocity<Scalar> nv =
          propagate_from_last_trailer_normalized(model_, beta, vfo.phi);
      out.nominal = nv.direction;
      out.nominal_exponent = nv.exponent;
    }
    // Eq. 38-40; u_0c is known finite here unless it came normalised.
    const ScaledCommand<Scalar> scaled =
        finite ? detail::scale_finite_command(model_.tractor(), out.nominal)
               : scale_command(model_.tractor(), out.nominal, out.nominal_exponent);
    if (!scaled.bounded) {
      numerical_failure(out);
      return out;
    }
    out.command = scaled.command;
    out.wheels = scaled.wheels;
    out.scale = scaled.scale;
    out.saturated = scaled.saturated;
    return out;
  }

  /// Forgets theta_a (a new manoeuvre).
  void reset() noexcept { memory_ = VfoMemory<Scalar>{}; }

  const Vehicle<Scalar, N>& model() const noexcept { return model_; }
  const ControllerParams<Scalar>& params() const noexcept { return params_; }
  const VfoMemory<Scalar>& memory() const noexcept { return memory_; }

 private:
  static void numerical_failure(ControlOutput<Scalar>& out) noexcept {
    out.status = ControlStatus::numerical_failure;
    out.nominal.setZero();
    out.nominal_exponent = 0;
    out.phi.setZero();
  }

  static bool finite_inputs(const ReferenceSample<Scalar>& r, const Posture<Scalar>& q,
                            const Eigen::Ref<const Joints>& beta) noexcept {
    // The plain sum of the inputs is finite only if every input is: an infinity stays one
    // (inf + finite = inf), opposite infinities and NaN give NaN. Only a sum of finite inputs that
    // overflows needs the input-by-input check. (Summed as a tree: the verdict does not depend on
    // the order, and one long chain of additions would hold back the whole step.)
    const Scalar posture = (q.theta + q.x) + (q.y + r.posture.theta);
    const Scalar reference =
        (r.posture.x + r.posture.y) +
        ((r.velocity[0] + r.velocity[1]) + (r.acceleration[0] + r.acceleration[1]));
    Scalar joints = 0;
    for (Eigen::Index i = 0; i < beta.size(); ++i) joints += beta[i];
    const Scalar sum = (posture + reference) + joints;
    if (sum - sum == 0) return true;  // sum finite (inf - inf and NaN - NaN are NaN)
    return finite_one_by_one(r, q, beta);
  }

  static bool finite_one_by_one(const ReferenceSample<Scalar>& r, const Posture<Scalar>& q,
                                const Eigen::Ref<const Joints>& beta) noexcept {
    // x * 0 is (+-)0 for every finite x and NaN for an infinity or a NaN, so one comparison of
    // the sum checks every input (IEEE-754 arithmetic; no -ffinite-math-only).
    Scalar zero = q.theta * 0 + q.x * 0 + q.y * 0 + r.posture.theta * 0 + r.posture.x * 0 +
                  r.posture.y * 0 + r.velocity[0] * 0 + r.velocity[1] * 0 + r.acceleration[0] * 0 +
                  r.acceleration[1] * 0;
    for (Eigen::Index i = 0; i < beta.size(); ++i) zero += beta[i] * 0;
    return zero == 0;
  }

  // Eq. 20: inner_loop() with the constants of Eq. 9 folded in (chain_a_, chain_b_).
  Velocity<Scalar> propagate_chain(const Eigen::Ref<const Joints>& beta,
                                   const Velocity<Scalar>& phi) const noexcept {
    using std::cos;
    using std::sin;
    Velocity<Scalar> u = phi;
    for (int i = model_.trailer_count() - 1; i >= 0; --i) {
      const Scalar b = beta[i], c = cos(b), s = sin(b);
      u = detail::apply_inverse_joint_folded(model_.lengths()[i], chain_a_[i], chain_b_[i], c, s,
                                             u);
    }
    return u;
  }

  Vehicle<Scalar, N> model_;
  ControllerParams<Scalar> params_;
  VfoMemory<Scalar> memory_;
  Joints chain_a_;  ///< -L_i / L_hi (dim N)
  Joints chain_b_;  ///< 1 / L_hi [1/m] (dim N)
};

}  // namespace ntrailer
