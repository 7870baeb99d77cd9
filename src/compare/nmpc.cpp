// The NMPC controller (nmpc.hpp): sets up each solve (the measured state, the reference over the
// horizon, the warm start), runs Ipopt and turns its outcome into a bounded command.
#include <ntrailer/compare/nmpc.hpp>

#include "nmpc_problem.hpp"

#include <ntrailer/compare/lqr.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/vfo.hpp>

#include <Eigen/LU>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>

namespace ntrailer {

namespace {
// MUMPS's sequential build keeps global state: one solve at a time in the process.
std::mutex& solver_mutex() {
  static std::mutex m;
  return m;
}

// Ipopt's own default constr_viol_tol: an iterate of a capped solve is applied when its
// constraint violation is within it.
constexpr double kFeasibleViolation = 1e-4;
// Ipopt takes no infinite max_cpu_time: this stands for "no cap" [s] (see the constructor).
constexpr double kNoCpuCap = 1e20;
// The barrier parameter a solve starts with: Ipopt's default from a cold start; from a
// warm start with multipliers, one that matches them (docs/nmpc.md: 1e-5 took 2.4 to 3 times
// fewer iterations than the primal warm start alone for N = 1, 3, 5; 1e-4 and 1e-6 fewer gains).
constexpr double kColdMuInit = 0.1;
constexpr double kWarmMuInit = 1e-5;
// MUMPS workspace headroom over its estimate [%] (Ipopt raises it itself when short).
constexpr int kMumpsMemPercent = 10;
// A reference slower than this [m/s] stands still: no steady turn, beta_r = 0, u_0r = 0.
constexpr double kStill = 1e-9;
}  // namespace

namespace {
// The Riccati terminal cost's weights on the inputs are at least this (r_omega = r_v = 0 is a
// valid stage cost, but R + B^T P B must stay invertible) [per interval].
constexpr double kMinTerminalInputWeight = 1e-6;
// nmpc_terminal_cost's convergence: relative change of P per doubling, and at most this many
// doublings (2^60 intervals: far beyond any convergence; the cap ends a diverging sequence).
constexpr double kRiccatiTolerance = 1e-12;
constexpr int kMaxDoublings = 60;
}  // namespace

double nmpc_iteration_cpu_estimate(const NmpcParams& p, int trailer_count) noexcept {
  const double N = trailer_count, m = N + 5;
  // Per interval: rk4_substeps RK4 steps of 4 evaluations of Eq. 10's N + 3 components, each
  // operation on (N + 5)^2 second-derivative pairs.
  return kNmpcSecondsPerUnit * double(p.horizon) * m * m * double(p.rk4_substeps) * 4 * (N + 3);
}

std::optional<NmpcRefusal> check_nmpc_budget(const NmpcParams& p, int trailer_count) {
  if (!(p.step / p.rk4_substeps <= kNmpcMaxRk4Step))
    return NmpcRefusal{"controller.nmpc.step",
                       "must be at most rk4_substeps x " + format_number(kNmpcMaxRk4Step) +
                           " s (a longer RK4 step does not integrate Eq. 10)",
                       format_number(p.step)};
  const double estimate = nmpc_iteration_cpu_estimate(p, trailer_count);
  if (!(estimate <= p.max_cpu_time)) {
    char figure[32];
    std::snprintf(figure, sizeof figure, "%.2g", estimate);
    return NmpcRefusal{"controller.nmpc.horizon",
                       "with " + std::to_string(trailer_count) +
                           (trailer_count == 1 ? " trailer" : " trailers") + " needs about " +
                           figure +
                           " s of CPU per Ipopt iteration, beyond controller.nmpc.max_cpu_time (" +
                           format_number(p.max_cpu_time) + " s)",
                       std::to_string(p.horizon)};
  }
  return std::nullopt;
}

Eigen::MatrixXd nmpc_terminal_cost(const Vehicle<double>& model, const NmpcParams& params,
                                   const Eigen::VectorXd& x_r, const Velocity<double>& u_r) {
  const int N = model.trailer_count(), n = N + 3;
  const double h = params.step;
  // Phi over one interval with rk4_substeps RK4 steps: linearize_rk4 is one RK4 step, so chain
  // the substeps' Jacobians along the reference's own motion.
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n), B = Eigen::MatrixXd::Zero(n, 2);
  Eigen::VectorXd q = x_r;
  for (int s = 0; s < params.rk4_substeps; ++s) {
    const DiscreteLinearization lin = linearize_rk4(model, q, u_r, h / params.rk4_substeps);
    A = lin.A * A;
    B = lin.A * B + lin.B;
    q = lin.next;
  }
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < N; ++i) Q(i, i) = h * params.q_joint;
  Q(N, N) = h * params.q_orientation;
  Q(N + 1, N + 1) = Q(N + 2, N + 2) = h * params.q_position;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2, 2);
  R(0, 0) = std::max(h * params.r_omega, kMinTerminalInputWeight);
  R(1, 1) = std::max(h * params.r_v, kMinTerminalInputWeight);
  // The structured doubling algorithm (Chu, Fan and Lin 2005): after k doublings H_k is the
  // cost-to-go of 2^k intervals, converging quadratically to the stabilising solution;
  // G = B R^-1 B^T.
  Eigen::MatrixXd Ak = A, G = B * R.inverse() * B.transpose(), P = Q;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  for (int k = 0; k < kMaxDoublings; ++k) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(I + G * P);
    const Eigen::MatrixXd W = lu.solve(Ak);  // (I + G P)^-1 A_k
    const Eigen::MatrixXd V = lu.solve(G);   // (I + G P)^-1 G
    const Eigen::MatrixXd next = P + Ak.transpose() * P * W;
    G = G + Ak * V * Ak.transpose();
    Ak = Ak * W;
    const double change = (next - P).cwiseAbs().maxCoeff();
    P = (next + next.transpose()) / 2;
    if (!P.allFinite()) return P;
    if (change <= kRiccatiTolerance * std::max(1.0, P.cwiseAbs().maxCoeff())) break;
  }
  return P;
}

struct NmpcController::Impl {
  Impl(const Vehicle<double>& m, const NmpcParams& p, const TimedReference& r, double T, double w,
       double delta)
      : model(m), params(p), reference(r), period(T), w(w), delta(delta) {}

  Vehicle<double> model;
  NmpcParams params;
  TimedReference reference;
  double period, w, delta;
  Ipopt::SmartPtr<detail::NmpcProblem> nlp;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  bool warm_primal{true}, warm_duals{true};
  bool initialized{false};  // whether Ipopt has seen the problem once

  // The last successful plan: its solve time, node times offset, inputs, states and duals.
  bool have_plan{false};
  double plan_time{0};
  Eigen::VectorXd plan_h;
  Eigen::MatrixXd plan_u, plan_x;
  Eigen::VectorXd plan_z, plan_lambda, plan_zl, plan_zu;

  // The Riccati terminal cost and the reference end it was computed at (recomputed when the
  // end moves).
  Eigen::MatrixXd terminal;
  Eigen::VectorXd terminal_state;
  Velocity<double> terminal_input{Velocity<double>::Zero()};

  long instant{0};  // control instants since the last solve instant (solve_every)
  bool solved_once{false};
  Velocity<double> held{Velocity<double>::Zero()};  // the command of the last solve instant
  SolverReport held_report;
  Velocity<double> u_prev{Velocity<double>::Zero()};

  // The old plan's interval containing time tau (its last one beyond the horizon), -1 before it.
  int plan_interval(double tau) const {
    const double tol = 1e-9 * std::max(1.0, std::abs(tau));
    double s = plan_time;
    if (tau + tol < s) return -1;
    for (int k = 0; k < plan_h.size(); ++k) {
      s += plan_h[k];
      if (tau + tol < s) return k;
    }
    return int(plan_h.size());
  }
  // The old plan's state at tau, linear between its nodes, held beyond its end.
  Eigen::VectorXd plan_state_at(double tau) const {
    double s = plan_time;
    for (int k = 0; k < plan_h.size(); ++k) {
      if (tau <= s + plan_h[k]) {
        const double a = std::clamp((tau - s) / plan_h[k], 0.0, 1.0);
        return (1 - a) * plan_x.col(k) + a * plan_x.col(k + 1);
      }
      s += plan_h[k];
    }
    return plan_x.col(plan_h.size());
  }

  void fill_reference(double t) {
    detail::NmpcProblem& p = *nlp;
    const int N = model.trailer_count(), H = params.horizon;
    const bool tracking = !reference.is_set_point();
    double tau = t;
    double theta_prev = p.data.x0[N];
    for (int k = 0; k <= H; ++k) {
      const ReferenceSample<double> s = reference.sample(tau);
      Eigen::VectorXd beta_r = Eigen::VectorXd::Zero(N);
      Velocity<double> u0r = Velocity<double>::Zero();
      const double speed = std::abs(s.unicycle[1]);
      if (tracking && speed > kStill) {
        // u_Nr = s' [kappa, sigma] with s' = |v_Nr| (steady_turn is per unit s').
        const double sigma = s.unicycle[1] > 0 ? 1.0 : -1.0;
        const SteadyTurn<double, kDynamic> turn =
            steady_turn(model, s.unicycle[0] / speed, sigma, Constants<double>::infinity());
        if (turn.feasible) {
          beta_r = turn.beta;
          u0r = speed * turn.tractor;
        } else {
          u0r = propagate_from_last_trailer(model, beta_r, s.unicycle);
        }
      }
      // theta_r unwrapped along the horizon from the measured theta_N: the stage cost is 2 pi
      // periodic, the terminal cost's d_theta is not.
      const double theta_r = theta_prev + wrap_to_pi(s.posture.theta - theta_prev);
      theta_prev = theta_r;
      p.data.ref_state.col(k) << beta_r, theta_r, s.posture.x, s.posture.y;
      if (k < H) {
        p.data.ref_input.col(k) = u0r;
        tau += p.data.h[k];
      }
    }
    if (params.terminal_cost == NmpcTerminal::riccati) {
      // At the end node the reference's state and the input of the last interval; the cost is
      // invariant to the reference's heading and position only through the model, so the cache
      // compares the whole end state modulo 2 pi in theta.
      Eigen::VectorXd end = p.data.ref_state.col(H);
      end[N] = wrap_to_pi(end[N]);
      const Velocity<double> u_end = p.data.ref_input.col(H - 1);
      // A reference standing still at the end (a set-point, a dwell, the goal) linearises to
      // A = I with two inputs for n states: no stabilising Riccati solution, and the window's
      // cost-to-go prices the reachable directions at almost nothing, which left the set-point
      // test short of its goal. There the stage terminal holds instead.
      p.data.stage_terminal = !(std::abs(u_end[1]) > kStill);
      if (p.data.stage_terminal) {
        p.data.terminal.setZero();
      } else {
        if (terminal.size() == 0 || end != terminal_state || u_end != terminal_input) {
          terminal = nmpc_terminal_cost(model, params, end, u_end);
          terminal_state = end;
          terminal_input = u_end;
        }
        // A linearisation that is not stabilisable leaves no finite solution: stage terminal.
        p.data.stage_terminal = !terminal.allFinite();
        if (p.data.stage_terminal)
          p.data.terminal.setZero();
        else
          p.data.terminal = terminal;
      }
    }
  }

  // The starting point: the previous plan moved to the new node times (states linear between
  // its nodes, inputs and multipliers of the interval each new interval starts in), or, before
  // any plan, the reference inputs simulated from the measured state.
  void fill_start(double t) {
    detail::NmpcProblem& p = *nlp;
    const int n = p.state_size(), H = params.horizon;
    p.data.start_duals = false;
    if (have_plan && warm_primal) {
      p.data.start_duals = warm_duals;
      p.data.start_lambda.resize(p.constraint_count());
      p.data.start_zl.resize(p.variable_count());
      p.data.start_zu.resize(p.variable_count());
      const int m_cont = H * n;
      double tau = t;
      for (int k = 0; k < H; ++k) {
        const int old = std::clamp(plan_interval(tau), 0, H - 1);
        p.data.start.segment(p.input_index(k), 2) = plan_u.col(old);
        tau += p.data.h[k];
        p.data.start.segment(p.state_index(k + 1), n) = plan_state_at(tau);
        // Multipliers of interval k's block: u_k, x_(k+1), its continuity and wheel rows.
        const int nb = n + 2;
        p.data.start_zl.segment(k * nb, nb) = plan_zl.segment(old * nb, nb);
        p.data.start_zu.segment(k * nb, nb) = plan_zu.segment(old * nb, nb);
        p.data.start_lambda.segment(k * n, n) = plan_lambda.segment(old * n, n);
        if (p.has_wheel_constraints())
          p.data.start_lambda.segment(m_cont + 2 * k, 2) = plan_lambda.segment(m_cont + 2 * old, 2);
      }
      return;
    }
    Eigen::VectorXd q = p.data.x0;
    for (int k = 0; k < H; ++k) {
      const Velocity<double> u =
          scale_command(model.tractor(), Velocity<double>(p.data.ref_input.col(k))).command;
      p.data.start.segment(p.input_index(k), 2) = u;
      q = detail::shoot<double>(model, q, u, p.data.h[k], params.rk4_substeps);
      p.data.start.segment(p.state_index(k + 1), n) = q;
    }
  }

  // One Ipopt solve from the data set up; the report and whether its plan is usable.
  bool solve(SolverReport& report) {
    detail::NmpcProblem& p = *nlp;
    p.result = detail::NmpcResult{};
    Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
    const double start = detail::thread_cpu_seconds();
    p.cpu_deadline = start + params.max_cpu_time;
    try {
      app->Options()->SetStringValue("warm_start_init_point", p.data.start_duals ? "yes" : "no");
      app->Options()->SetNumericValue("mu_init", p.data.start_duals ? kWarmMuInit : kColdMuInit);
      std::lock_guard<std::mutex> lock(solver_mutex());
      // After the first solve the problem's structure is known: ReOptimizeTNLP keeps it (and
      // the linear solver's setup) instead of building them again.
      const Ipopt::SmartPtr<Ipopt::TNLP> tnlp(GetRawPtr(nlp));
      status = initialized ? app->ReOptimizeTNLP(tnlp) : app->OptimizeTNLP(tnlp);
      initialized = true;
    } catch (...) {
      status = Ipopt::Internal_Error;
    }
    report.iterations = p.result.iterations;
    report.cost = p.result.finalized ? p.result.cost : 0.0;
    report.cpu_time = detail::thread_cpu_seconds() - start;
    report.over_budget = p.result.over_budget || status == Ipopt::Maximum_CpuTime_Exceeded;
    const bool feasible = p.result.finalized && p.result.violation <= kFeasibleViolation;
    switch (status) {
      case Ipopt::Solve_Succeeded:
        report.status = SolverStatus::solved;
        return p.result.finalized && p.result.z.allFinite();
      case Ipopt::Solved_To_Acceptable_Level:
        report.status = SolverStatus::acceptable;
        return p.result.finalized && p.result.z.allFinite();
      case Ipopt::Maximum_Iterations_Exceeded:
        report.status = SolverStatus::iteration_cap;
        return feasible;
      case Ipopt::Maximum_CpuTime_Exceeded:
        report.status = SolverStatus::time_cap;
        return feasible;
      case Ipopt::User_Requested_Stop:  // the thread's CPU budget (intermediate_callback)
        if (!p.result.over_budget) return false;
        report.status = SolverStatus::time_cap;
        return feasible;
      default:
        return false;
    }
  }

  void keep_plan(double t) {
    detail::NmpcProblem& p = *nlp;
    const int n = p.state_size(), H = params.horizon;
    have_plan = true;
    plan_time = t;
    plan_h = p.data.h;
    plan_x.col(0) = p.data.x0;
    for (int k = 0; k < H; ++k) {
      plan_u.col(k) = p.result.z.segment(p.input_index(k), 2);
      plan_x.col(k + 1) = p.result.z.segment(p.state_index(k + 1), n);
    }
    plan_z = p.result.z;
    plan_lambda = p.result.lambda;
    plan_zl = p.result.zl;
    plan_zu = p.result.zu;
  }

  // A solve instant: the plan's first input, or the fallback.
  Velocity<double> solve_at(double t, const Eigen::VectorXd& x0, SolverReport& report) {
    detail::NmpcProblem& p = *nlp;
    p.data.x0 = x0;
    p.data.u_prev = u_prev;
    fill_reference(t);
    fill_start(t);
    if (solve(report)) {
      keep_plan(t);
      return plan_u.col(0);
    }
    // The previous plan shifted in time, while it lasts; else zero.
    if (have_plan) {
      const int k = plan_interval(t);
      if (k >= 0 && k < params.horizon) {
        report.status = SolverStatus::fallback_shifted;
        return plan_u.col(k);
      }
    }
    report.status = SolverStatus::fallback_zero;
    return Velocity<double>::Zero();
  }
};

NmpcController::NmpcController(const Vehicle<double>& model, const NmpcParams& params,
                               const TimedReference& reference, double control_period, double w,
                               double delta) {
  if (const CheckResult c = check_nmpc(params); !c) throw InvalidParameter(c);
  for (int i = 0; i < model.trailer_count(); ++i)
    if (!(params.joint_limit_margin < model.joint_limits()[i]))
      throw InvalidParameter(CheckResult::fail("controller.nmpc", -1, "joint_limit_margin",
                                               params.joint_limit_margin,
                                               "must be below every joint limit"));
  if (const std::optional<NmpcRefusal> r = check_nmpc_budget(params, model.trailer_count()))
    throw InvalidParameter(r->key, r->rule, r->got);
  if (!std::isfinite(control_period) || !(control_period > 0))
    throw InvalidParameter(
        CheckResult::fail("", -1, "control_period", control_period, "must be a finite number > 0"));
  if (!std::isfinite(w) || !(w > 0 && w <= 1))
    throw InvalidParameter(
        CheckResult::fail("controller", -1, "w", w, "must lie in (0, 1] (Eq. 17)"));
  if (!std::isfinite(delta) || !(delta >= 0))
    throw InvalidParameter(
        CheckResult::fail("controller", -1, "delta", delta, "must be a finite number >= 0"));

  impl_ = std::make_unique<Impl>(model, params, reference, control_period, w, delta);
  Impl& m = *impl_;
  m.nlp = new detail::NmpcProblem(model, params);
  m.nlp->data.h[0] = control_period * params.solve_every;
  const int n = m.nlp->state_size();
  m.plan_u = Eigen::MatrixXd::Zero(2, params.horizon);
  m.plan_x = Eigen::MatrixXd::Zero(n, params.horizon + 1);

  m.app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *m.app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetStringValue("linear_solver", "mumps");
  // MUMPS reserves 1000 % over its workspace estimate by default: for these small banded KKT
  // systems that reservation, made at every factorisation, costs more than the factorisation.
  o.SetIntegerValue("mumps_mem_percent", kMumpsMemPercent);
  o.SetIntegerValue("max_iter", params.max_iterations);
  // The CPU budget is held per solve on the solving thread (NmpcProblem::cpu_deadline, checked
  // at every iteration): Ipopt 3.11's own max_cpu_time counts from the first solve of a
  // ReOptimizeTNLP sequence, so a 1 s cap stopped every solve of a run after its first second
  // of CPU.
  o.SetNumericValue("max_cpu_time", kNoCpuCap);
  o.SetNumericValue("tol", params.tolerance);
  o.SetStringValue("hessian_approximation",
                   params.hessian == NmpcHessian::exact ? "exact" : "limited-memory");
  // A warm start sits close to the solution: keep it there rather than pushing it inside.
  o.SetNumericValue("warm_start_bound_push", 1e-6);
  o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
  if (m.app->Initialize() != Ipopt::Solve_Succeeded)
    throw Error(ErrorKind::logic, "controller.nmpc: Ipopt failed to initialise");
}

NmpcController::~NmpcController() = default;
NmpcController::NmpcController(NmpcController&&) noexcept = default;
NmpcController& NmpcController::operator=(NmpcController&&) noexcept = default;

NmpcStep NmpcController::step(double t, const Posture<double>& q_N,
                              const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  Impl& m = *impl_;
  NmpcStep out;
  out.reference = m.reference.sample(t);
  const int N = m.model.trailer_count();
  const bool finite =
      std::isfinite(t) && std::isfinite(q_N.theta) && std::isfinite(q_N.x) && std::isfinite(q_N.y);
  if (beta.size() != N || !finite || !beta.allFinite()) {
    out.control.status = ControlStatus::invalid_input;
    out.solver.status = SolverStatus::fallback_zero;
    m.u_prev.setZero();
    m.instant = 0;
    return out;
  }
  out.control.error = posture_error(out.reference.posture, q_N);
  out.control.weighted_error_norm = weighted_error_norm(out.control.error, m.w);
  // Eq. 43: the set-point task, and a path once its last segment has ended (its goal stands
  // still from then on), stop within precision (no solve: reported as held).
  const bool stop_rule =
      m.reference.is_set_point() || (m.reference.is_path() && t >= m.reference.end_time());
  if (stop_rule && out.control.weighted_error_norm <= m.delta) {
    out.control.status = ControlStatus::goal_reached;
    out.solver.status = SolverStatus::held;
    m.u_prev.setZero();
    m.instant = 0;
    return out;
  }

  Velocity<double> u = Velocity<double>::Zero();
  try {
    if (m.instant % m.params.solve_every == 0) {
      Eigen::VectorXd x0(N + 3);
      x0 << beta, q_N.theta, q_N.x, q_N.y;
      m.held = m.solve_at(t, x0, m.held_report);
      out.solver = m.held_report;
    } else {
      out.solver = SolverReport{SolverStatus::held, 0, m.held_report.cost, false, 0.0};
    }
    u = m.held;
  } catch (...) {
    // Allocation failure while setting up: the safe command.
    out.solver = SolverReport{SolverStatus::fallback_zero, 0, 0.0, false, 0.0};
    u.setZero();
  }
  ++m.instant;

  if (!u.allFinite()) {
    u.setZero();
    out.solver.status = SolverStatus::fallback_zero;
  }
  // The plan respects Eq. 37 up to Ipopt's tolerance; the scaling makes it exact (Eq. 38-40).
  const ScaledCommand<double> s = scale_command(m.model.tractor(), u);
  out.control.nominal = u;
  if (!s.bounded) {
    out.control.status = ControlStatus::numerical_failure;
    m.u_prev.setZero();
    return out;
  }
  out.control.command = s.command;
  out.control.wheels = s.wheels;
  out.control.scale = s.scale;
  out.control.saturated = s.saturated;
  m.u_prev = s.command;
  return out;
}

const Vehicle<double>& NmpcController::model() const noexcept {
  return impl_->model;
}
const NmpcParams& NmpcController::params() const noexcept {
  return impl_->params;
}
const Eigen::MatrixXd& NmpcController::plan_inputs() const noexcept {
  return impl_->plan_u;
}
const Eigen::MatrixXd& NmpcController::plan_states() const noexcept {
  return impl_->plan_x;
}
void NmpcController::set_warm_start(bool primal, bool duals) noexcept {
  impl_->warm_primal = primal;
  impl_->warm_duals = primal && duals;
}

}  // namespace ntrailer
