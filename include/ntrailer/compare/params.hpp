// The comparator controllers' parameters (scenario keys controller.type and controller.<type>):
// what a run uses instead of the cascaded VFO controller when the scenario asks for NMPC, LQR or
// pure pursuit. Plain data with defaults; the scenario loader checks every field against the rule
// in its comment (exact messages, key path controller.<type>.<field>), and each controller's
// constructor checks them again (InvalidParameter). The controllers are in nmpc.hpp, lqr.hpp and
// pure_pursuit.hpp; the run wiring in io/run_controllers.hpp.
#pragma once

#include <ntrailer/core/types.hpp>

namespace ntrailer {

/// Which controller a scenario runs (controller.type).
enum class ControllerType : unsigned char {
  vfo,           ///< the paper's cascade (default): set-point, tracking and path tasks
  nmpc,          ///< nonlinear MPC on Eq. 10 (Ipopt): set-point, tracking and path tasks
  lqr,           ///< time-varying LQR along the reference: tracking and path tasks only
  pure_pursuit,  ///< look-ahead law for the last trailer + the paper's inner loop (Eq. 20)
};

/// Lower-case name, as in scenario files ("vfo", "nmpc", "lqr", "pure_pursuit").
constexpr const char* to_string(ControllerType t) noexcept {
  switch (t) {
    case ControllerType::vfo:
      return "vfo";
    case ControllerType::nmpc:
      return "nmpc";
    case ControllerType::lqr:
      return "lqr";
    case ControllerType::pure_pursuit:
      return "pure_pursuit";
  }
  return "unknown";
}

/// The Hessian of the NMPC's Lagrangian as Ipopt gets it.
enum class NmpcHessian : unsigned char {
  exact,           ///< second derivatives (forward-over-forward AutoDiff)
  limited_memory,  ///< Ipopt's L-BFGS approximation
};

/// The NMPC's terminal cost on the last node x_H (controller.nmpc.terminal_cost).
enum class NmpcTerminal : unsigned char {
  /// (x_H - x_r)^T P (x_H - x_r), P the Riccati solution of the model linearised at the
  /// reference's end (nmpc_terminal_cost, docs/nmpc.md) where the reference moves there; where
  /// it stands still (set-point, dwell, goal: no stabilising solution) the stage terminal.
  riccati,
  stage,  ///< terminal_weight x the stage state weights at x_H
};

/// Nonlinear MPC on the full nSNT kinematics (Eq. 10), inputs u_0 = (omega_0, v_0), multiple
/// shooting with RK4 (controller.nmpc).
struct NmpcParams {
  int horizon{25};          ///< shooting intervals, integer in [1, 500]
  double step{0.1};         ///< length of one interval [s], finite > 0
  int rk4_substeps{1};      ///< RK4 steps per interval, integer in [1, 100]
  double q_position{10};    ///< weight on ||(e_x, e_y)||^2 per second [1/m^2/s], finite >= 0
  double q_orientation{1};  ///< weight on e_theta^2 (wrapped, Eq. 16) [1/rad^2/s], finite >= 0
  double q_joint{0};        ///< weight on ||beta - beta_r||^2 (tracking) [1/rad^2/s], finite >= 0
  double r_omega{0.1};      ///< weight on omega_0^2, finite >= 0
  double r_v{0.1};          ///< weight on v_0^2, finite >= 0
  double r_domega{1};       ///< weight on the rate (omega_0,k - omega_0,k-1)^2, finite >= 0
  double r_dv{1};           ///< weight on the rate (v_0,k - v_0,k-1)^2, finite >= 0
  NmpcTerminal terminal_cost{NmpcTerminal::riccati};
  /// The stage terminal: this x the stage state weights at x_H, finite >= 0.
  double terminal_weight{10};
  /// The solver's caps: iterations per solve (integer in [1, 10000]) and the CPU budget of one
  /// control step's solve [s] (> 0; +infinity: none), Ipopt's max_cpu_time and the same cap on
  /// the thread's CPU time. The default is far above any solve the study measured (N = 5: 25 ms
  /// per step) and stops a runaway one; a solve that hits it is only applied when feasible, a
  /// run whose steps all fell back fails with budget_exceeded. The loader refuses a setup whose
  /// estimated Ipopt iteration alone exceeds it (check_nmpc_budget).
  int max_iterations{100};
  double max_cpu_time{1.0};
  double tolerance{1e-6};  ///< Ipopt's tol, finite > 0
  NmpcHessian hessian{NmpcHessian::exact};
  /// Margin kept inside each joint limit [rad]: |beta_i| <= joint_limit - margin, finite >= 0 and
  /// below every limit.
  double joint_limit_margin{0.02};
  /// Jackknife (fold-margin) constraint on every trailer, with or without joint limits:
  /// |beta_i| <= this at every node after the first [rad], in (0, pi]; pi: off. The default
  /// keeps 0.17 rad from the study's folding angle pi/2.
  double jackknife_limit{1.4};
  /// Re-solve every this many control periods (holding the plan in between), integer >= 1.
  int solve_every{1};
};

/// Time-varying LQR path/trajectory following on the model linearised along the reference
/// (controller.lqr). State error (beta - beta_r, e_theta, e_x, e_y), input error u_0 - u_0r.
struct LqrParams {
  double q_position{20};    ///< weight on the last trailer's position error, finite >= 0
  double q_orientation{2};  ///< weight on e_theta, finite >= 0
  double q_joint{1};        ///< weight on each joint's error, finite >= 0
  double r_omega{1};        ///< weight on omega_0 - omega_0r, finite > 0
  double r_v{1};            ///< weight on v_0 - v_0r, finite > 0
  /// Riccati integration: the terminal weight x Q at the reference's end, finite >= 0.
  double terminal_weight{1};
};

/// Regulated pure pursuit for the last trailer (controller.pure_pursuit): a look-ahead point on
/// the reference path gives the last trailer's (omega_N, v_N), which Eq. 20 and the scaling
/// (Eq. 37-41) carry to the tractor.
struct PurePursuitParams {
  double lookahead_time{1.5};  ///< look-ahead distance = this x |v_Nr| [s], finite > 0
  double min_lookahead{0.1};   ///< [m], finite > 0
  double max_lookahead{0.6};   ///< [m], finite >= min_lookahead
  /// Regulation: below this radius of curvature the speed is scaled by r / this [m]; finite >= 0
  /// (0: off).
  double regulated_min_radius{0.3};
  /// Longitudinal gain on the along-track error (keeps the reference's timing) [1/s], finite >= 0.
  double k_along{0.5};
};

/// How one NMPC control instant went (trajectory columns solver_status, solver_iterations).
enum class SolverStatus : unsigned char {
  solved,            ///< Ipopt converged to tolerance
  acceptable,        ///< Ipopt stopped at its acceptable level
  iteration_cap,     ///< max_iterations reached; the last iterate is applied when feasible
  time_cap,          ///< max_cpu_time reached; likewise
  held,              ///< no solve at this instant (solve_every > 1): the plan's next input
  fallback_shifted,  ///< the solve failed: the previous plan, shifted by one period
  fallback_zero,     ///< the solve failed and no previous plan was left: u_0 = 0
};
/// How many SolverStatus values there are (trajectory.csv's solver_status holds 0 to this - 1).
inline constexpr int kSolverStatusCount = 7;

/// Lower-case name, as summary.json's solver counts and the solver_status column's meaning
/// (summary.json's `columns`) write it.
constexpr const char* to_string(SolverStatus s) noexcept {
  switch (s) {
    case SolverStatus::solved:
      return "solved";
    case SolverStatus::acceptable:
      return "acceptable";
    case SolverStatus::iteration_cap:
      return "iteration_cap";
    case SolverStatus::time_cap:
      return "time_cap";
    case SolverStatus::held:
      return "held";
    case SolverStatus::fallback_shifted:
      return "fallback_shifted";
    case SolverStatus::fallback_zero:
      return "fallback_zero";
  }
  return "unknown";
}

/// What an optimising controller reports at an instant besides its ControlOutput.
struct SolverReport {
  SolverStatus status{SolverStatus::solved};
  int iterations{0};  ///< Ipopt iterations of this instant's solve (0 when held)
  double cost{0};     ///< the optimal (or last) objective value
  /// Whether this instant's solve stopped at the CPU budget (max_cpu_time); with a fallback
  /// status, the budget is why it fell back.
  bool over_budget{false};
  double cpu_time{0};  ///< CPU time of this thread in the solve [s] (0 when held)
};

/// Everything a run's controller is chosen and tuned with beyond ControllerParams.
struct ComparatorParams {
  ControllerType type{ControllerType::vfo};
  /// The path task with a comparator (type nmpc, lqr or pure_pursuit): the dwell at each
  /// segment's end posture in the timed path (TimedReference(plan, dwell)) [s], finite >= 0
  /// (key controller.path_dwell). The cascade (type vfo) settles at cusps by its own rules
  /// (reference.path.settle_timeout) and ignores it.
  double path_dwell{2};
  NmpcParams nmpc;
  LqrParams lqr;
  PurePursuitParams pure_pursuit;
};

}  // namespace ntrailer
