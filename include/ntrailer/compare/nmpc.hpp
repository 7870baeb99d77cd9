// Nonlinear MPC on the full nSNT kinematics (Eq. 10), the comparator of controller.type nmpc:
// multiple shooting with RK4 over a horizon of intervals, a quadratic cost on the last trailer's
// posture error (Eq. 16, the orientation through the smooth 2 (1 - cos e_theta)), on the inputs
// and on their rates, a terminal cost, the wheel-speed limit (Eq. 37) and the joint limits as
// constraints, solved with Ipopt (MUMPS) from a warm start. The formulation, the derivatives and
// the measurements behind the defaults are in docs/nmpc.md.
//
// NOT a real-time controller: Ipopt allocates and may throw inside every solve. step() is
// noexcept (everything Ipopt throws is caught and turned into a fallback) but it allocates; the
// NMPC is a comparator for studies, not the product's control step.
#pragma once

#include <ntrailer/compare/params.hpp>
#include <ntrailer/compare/timed_reference.hpp>
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/check.hpp>
#include <ntrailer/core/reference_sample.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <Eigen/Core>

#include <cmath>
#include <memory>
#include <optional>
#include <string>

namespace ntrailer {

/// Checks every NmpcParams rule of params.hpp that needs no vehicle (the joint-limit margin is
/// checked against the vehicle by the controller's constructor). Failures name the field as
/// controller.nmpc.horizon and so on. noexcept, no allocation.
inline CheckResult check_nmpc(const NmpcParams& p) noexcept {
  using std::isfinite;
  constexpr const char* g = "controller.nmpc";
  constexpr const char* kNonNegative = "must be a finite number >= 0";
  constexpr const char* kPositive = "must be a finite number > 0";
  constexpr double kPi = Constants<double>::pi();
  if (!(p.horizon >= 1 && p.horizon <= 500))
    return CheckResult::fail(g, -1, "horizon", p.horizon, "must be an integer in [1, 500]");
  if (!isfinite(p.step) || !(p.step > 0))
    return CheckResult::fail(g, -1, "step", p.step, kPositive);
  if (!(p.rk4_substeps >= 1 && p.rk4_substeps <= 100))
    return CheckResult::fail(g, -1, "rk4_substeps", p.rk4_substeps,
                             "must be an integer in [1, 100]");
  const struct {
    const char* name;
    double value;
  } weights[] = {{"q_position", p.q_position},
                 {"q_orientation", p.q_orientation},
                 {"q_joint", p.q_joint},
                 {"r_omega", p.r_omega},
                 {"r_v", p.r_v},
                 {"r_domega", p.r_domega},
                 {"r_dv", p.r_dv},
                 {"terminal_weight", p.terminal_weight}};
  for (const auto& w : weights)
    if (!isfinite(w.value) || !(w.value >= 0))
      return CheckResult::fail(g, -1, w.name, w.value, kNonNegative);
  if (!(p.max_iterations >= 1 && p.max_iterations <= 10000))
    return CheckResult::fail(g, -1, "max_iterations", p.max_iterations,
                             "must be an integer in [1, 10000]");
  if (std::isnan(p.max_cpu_time) || !(p.max_cpu_time > 0))
    return CheckResult::fail(g, -1, "max_cpu_time", p.max_cpu_time,
                             "must be > 0 (or infinite for no cap)");
  if (!isfinite(p.tolerance) || !(p.tolerance > 0))
    return CheckResult::fail(g, -1, "tolerance", p.tolerance, kPositive);
  if (!(p.hessian == NmpcHessian::exact || p.hessian == NmpcHessian::limited_memory))
    return CheckResult::fail(g, -1, "hessian", double(int(p.hessian)),
                             "must be exact or limited_memory");
  if (!isfinite(p.joint_limit_margin) || !(p.joint_limit_margin >= 0))
    return CheckResult::fail(g, -1, "joint_limit_margin", p.joint_limit_margin, kNonNegative);
  if (!(p.terminal_cost == NmpcTerminal::riccati || p.terminal_cost == NmpcTerminal::stage))
    return CheckResult::fail(g, -1, "terminal_cost", double(int(p.terminal_cost)),
                             "must be riccati or stage");
  if (!(p.jackknife_limit > 0 && p.jackknife_limit <= kPi))
    return CheckResult::fail(g, -1, "jackknife_limit", p.jackknife_limit,
                             "must lie in (0, pi] (pi: off)");
  if (!(p.solve_every >= 1))
    return CheckResult::fail(g, -1, "solve_every", p.solve_every, "must be an integer >= 1");
  return CheckResult::pass();
}

/// A lower bound on the CPU time of one Ipopt iteration of the NMPC's problem [s]: the exact
/// Hessian's forward-over-forward AutoDiff of every interval's RK4 map, (N + 5)^2 derivative
/// pairs through rk4_substeps RK4 steps of Eq. 10 (4 evaluations of about N + 3 components
/// each), at kNmpcSecondsPerUnit per pair and component, and nothing else (MUMPS, Ipopt's own
/// work). Deterministic: the constant is below every measurement of docs/nmpc.md.
double nmpc_iteration_cpu_estimate(const NmpcParams& p, int trailer_count) noexcept;
/// Seconds per unit of nmpc_iteration_cpu_estimate: 4.4 times below the fastest rate measured
/// (4.4e-8 s for N = 40, H = 100; docs/nmpc.md, "CPU budget"), so that a refusal never meets a
/// setup whose iteration could fit.
inline constexpr double kNmpcSecondsPerUnit = 1e-8;
/// The longest RK4 step of the shooting map the loader accepts [s] (step / rk4_substeps):
/// beyond it an RK4 step no longer integrates Eq. 10 at the speeds the vehicles run (a link of
/// 0.05 to 0.25 m turns by v / L rad/s, 0.4 to 6 rad/s at 0.02 to 0.3 m/s) and every solve
/// would fall back.
inline constexpr double kNmpcMaxRk4Step = 1;

/// A refusal of a setup: the key path, the rule and the value, as the error line
/// "<key>: <rule> (got <got>)" shows them.
struct NmpcRefusal {
  std::string key, rule, got;
};
/// The plausibility bounds of an NMPC setup for N trailers (`trailer_count`), which check_nmpc
/// has passed: the RK4 step at most kNmpcMaxRk4Step (key step), and one Ipopt iteration's
/// estimated CPU time (nmpc_iteration_cpu_estimate) within the budget max_cpu_time (key
/// horizon). Allocates (the message).
std::optional<NmpcRefusal> check_nmpc_budget(const NmpcParams& p, int trailer_count);

/// The NMPC's Riccati terminal cost (terminal_cost riccati): the stabilising solution P (n x n,
/// n = N + 3, symmetric) of the discrete algebraic Riccati equation
/// P = Q + A^T P A - A^T P B (R + B^T P B)^-1 B^T P A of the model linearised at the
/// reference's end, A = dPhi/dx and B = dPhi/du at (x_r, u_r) over one interval of `step` (Phi
/// the NLP's RK4 map, rk4_substeps steps), Q = step diag(q_joint.., q_orientation, q_position,
/// q_position) and R = step diag(r_omega, r_v) (each at least 1e-6) the stage weights of one
/// interval: the LQ cost-to-go of an infinite continuation. Solved by the structured doubling
/// algorithm (quadratic convergence, relative change 1e-12, at most 60 doublings). Where the
/// linearisation is not stabilisable (a reference standing still) the result is not finite or
/// not meaningful; the controller then uses the stage terminal. `x_r`: (beta_r, theta_r, x_r,
/// y_r); `u_r` [rad/s, m/s]. Allocates.
Eigen::MatrixXd nmpc_terminal_cost(const Vehicle<double>& model, const NmpcParams& params,
                                   const Eigen::VectorXd& x_r, const Velocity<double>& u_r);

/// One NMPC control instant: the command (ControlOutput, as the VFO's: status, the scaled
/// command, the plan's first input as `nominal`, wheel speeds, e of Eq. 16 and ||W e||), the
/// reference sampled at t and the solver's report.
struct NmpcStep {
  ControlOutput<double> control;
  ReferenceSample<double> reference;
  SolverReport solver;
};

/// The NMPC controller. Holds the model, the Ipopt problem and application (built once, in the
/// constructor), the last plan (warm start, fallback) and the previously applied input (the
/// first rate term). Movable, not copyable. Solves are serialised process-wide (MUMPS's
/// sequential build is not thread-safe), so controllers in parallel threads stay correct and
/// deterministic but do not solve concurrently.
class NmpcController {
 public:
  /// `model`: the controller's vehicle (its joint limits and omega_w,max become constraints);
  /// `reference`: what it tracks (set-point, trajectory or path, sampled ahead over the
  /// horizon); `control_period` T [s], finite > 0: each command is held over [t, t + T), and the
  /// plan's first interval lasts solve_every x T; `w` in (0, 1] and `delta` >= 0 [m]: the
  /// stop rule of Eq. 43 (||W e|| <= delta gives goal_reached and u_0 = 0), as the VFO's, on a
  /// set-point and on a path from its last segment's end (TimedReference::end_time) on. Throws
  /// InvalidParameter on a bad parameter (check_nmpc's messages; also
  /// controller.nmpc.joint_limit_margin must be below every joint limit, and
  /// check_nmpc_budget's).
  NmpcController(const Vehicle<double>& model, const NmpcParams& params,
                 const TimedReference& reference, double control_period, double w, double delta);
  ~NmpcController();
  NmpcController(NmpcController&&) noexcept;
  NmpcController& operator=(NmpcController&&) noexcept;
  NmpcController(const NmpcController&) = delete;
  NmpcController& operator=(const NmpcController&) = delete;

  /// One control instant at t [s] (t_k = k T, increasing) from the last trailer's posture q_N
  /// and the joint angles beta (dim N) [rad]. Solves (or holds, every solve_every-th instant
  /// solving), and returns a finite command within the wheel limit (Eq. 37) whatever happens:
  /// a failed solve falls back to the previous plan shifted in time, else to zero. Non-finite or
  /// mis-sized inputs give ControlStatus::invalid_input, u_0 = 0 and fallback_zero. noexcept;
  /// allocates (Ipopt).
  NmpcStep step(double t, const Posture<double>& q_N,
                const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;

  const Vehicle<double>& model() const noexcept;
  const NmpcParams& params() const noexcept;

  /// The last successful plan's inputs u_0,k [rad/s, m/s] (2 x horizon; zero before the first
  /// successful solve) and states x_k (N + 3 x horizon + 1, x_0 the measured state).
  const Eigen::MatrixXd& plan_inputs() const noexcept;
  const Eigen::MatrixXd& plan_states() const noexcept;

  /// How a solve starts (for studies of it; the default, primal and duals, is what docs/nmpc.md
  /// measured best): `primal` from the previous plan shifted in time (else from the reference's
  /// inputs simulated from the measured state, as the first solve does), `duals` also from its
  /// multipliers (Ipopt's warm_start_init_point; only with `primal`).
  void set_warm_start(bool primal, bool duals) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ntrailer
