#include <ntrailer/compare/lqr.hpp>

#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/vfo.hpp>
#include <ntrailer/path/joint_reference.hpp>

#include <Eigen/Cholesky>
#include <unsupported/Eigen/AutoDiff>

#include "constructor_checks.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace ntrailer {
namespace {

using detail::finite_nonnegative;
using detail::finite_positive;

using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;

// blockdiag(I_N, 1, R(theta)^T): world-frame state deviations to the error state x_err.
Eigen::MatrixXd error_frame(int n, double theta) {
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(n + 3, n + 3);
  const double c = std::cos(theta), s = std::sin(theta);
  T(n + 1, n + 1) = c;
  T(n + 1, n + 2) = s;
  T(n + 2, n + 1) = -s;
  T(n + 2, n + 2) = c;
  return T;
}

}  // namespace

CheckResult check_lqr(const LqrParams& p) noexcept {
  constexpr const char* g = "controller.lqr";
  constexpr const char* nonneg = "must be a finite number >= 0";
  constexpr const char* pos = "must be a finite number > 0";
  if (!finite_nonnegative(p.q_position))
    return CheckResult::fail(g, -1, "q_position", p.q_position, nonneg);
  if (!finite_nonnegative(p.q_orientation))
    return CheckResult::fail(g, -1, "q_orientation", p.q_orientation, nonneg);
  if (!finite_nonnegative(p.q_joint)) return CheckResult::fail(g, -1, "q_joint", p.q_joint, nonneg);
  if (!finite_positive(p.r_omega)) return CheckResult::fail(g, -1, "r_omega", p.r_omega, pos);
  if (!finite_positive(p.r_v)) return CheckResult::fail(g, -1, "r_v", p.r_v, pos);
  if (!finite_nonnegative(p.terminal_weight))
    return CheckResult::fail(g, -1, "terminal_weight", p.terminal_weight, nonneg);
  return CheckResult::pass();
}

DiscreteLinearization linearize_rk4(const Vehicle<double>& model, const Eigen::VectorXd& q,
                                    const Velocity<double>& u0, double h) {
  // The core's RK4 step of Eq. 10 on AutoDiff scalars: the vehicle's lengths are constants
  // (empty derivative vectors), the state and the input the nx + 2 independent variables.
  const int nx = int(q.size()), nd = nx + 2;
  const Vehicle<AD> ad_model = model.cast<AD>();
  StateVector<AD, kDynamic> next(nx);
  for (int i = 0; i < nx; ++i) next[i] = AD(q[i], nd, i);
  const Velocity<AD> ua{AD(u0[0], nd, nx), AD(u0[1], nd, nx + 1)};
  Rk4Workspace<AD, kDynamic> work(model.trailer_count());
  rk4_step(ad_model, next, ua, AD(h), work);
  DiscreteLinearization out;
  out.next.resize(nx);
  out.A.resize(nx, nx);
  out.B.resize(nx, 2);
  for (int i = 0; i < nx; ++i) {
    out.next[i] = next[i].value();
    // A constant component (no dependence on q or u) carries an empty derivative vector.
    const Eigen::VectorXd& d = next[i].derivatives();
    const Eigen::VectorXd full = d.size() == nd ? d : Eigen::VectorXd::Zero(nd);
    out.A.row(i) = full.head(nx).transpose();
    out.B.row(i) = full.tail(2).transpose();
  }
  return out;
}

RiccatiStep riccati_step(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                         const Eigen::MatrixXd& P_next) {
  const Eigen::MatrixXd PB = P_next * B;
  const Eigen::MatrixXd S = R + B.transpose() * PB;
  RiccatiStep out;
  out.K = S.ldlt().solve(PB.transpose() * A);
  const Eigen::MatrixXd P = Q + A.transpose() * P_next * (A - B * out.K);
  out.P = (P + P.transpose()) / 2;
  return out;
}

LqrController::LqrController(const Vehicle<double>& model, const LqrParams& params,
                             const TimedReference& reference, double control_period, double horizon,
                             double w, double delta)
    : model_(model),
      params_(params),
      reference_(reference),
      period_(control_period),
      w_(w),
      delta_(delta) {
  if (const CheckResult c = check_lqr(params); !c) detail::raise(c);
  detail::check_period_and_stop_rule(control_period, w, delta);
  if (!finite_positive(horizon))
    throw InvalidParameter("simulation.duration", "must be a finite number > 0",
                           format_number(horizon));
  if (reference.is_set_point()) throw InvalidParameter("", kSetPointRefusal, "");
  const double ratio = std::ceil(horizon / control_period);
  if (!(ratio <= kMaxSteps))
    throw InvalidParameter(
        "simulation.duration",
        "must not exceed " + std::to_string(kMaxSteps) + " control periods for the lqr controller",
        format_number(horizon));
  const int n = model_.trailer_count(), nx = n + 3;
  const int K = std::max(1, int(ratio));
  steps_ = K;

  // The reference on the grid.
  std::vector<ReferenceSample<double>> ref(std::size_t(K + 1));
  standing_.assign(std::size_t(K + 1), 0);
  std::vector<int> segment(std::size_t(K + 1));
  for (int k = 0; k <= K; ++k) {
    const double t = k * period_;
    ref[k] = reference_.sample(t);
    segment[k] = reference_.segment_at(t);
    standing_[k] = reference_.dwelling(t) || (ref[k].unicycle[0] == 0 && ref[k].unicycle[1] == 0);
  }

  // beta_r per moving stretch (a run of moving grid points in one segment).
  beta_r_ = Eigen::MatrixXd::Zero(n, K + 1);
  u0_r_ = Eigen::MatrixXd::Zero(2, K + 1);
  auto steady = [&](const ReferenceSample<double>& r, double sigma) -> Eigen::VectorXd {
    const double speed = std::abs(r.unicycle[1]);
    const SteadyTurn<double, kDynamic> st = steady_turn(
        model_, speed > 0 ? r.unicycle[0] / speed : 0.0, sigma, Constants<double>::infinity());
    return st.feasible ? st.beta : Eigen::VectorXd::Zero(n);
  };
  for (int a = 0; a <= K;) {
    if (standing_[a]) {
      ++a;
      continue;
    }
    int b = a;
    while (b + 1 <= K && !standing_[b + 1] && segment[b + 1] == segment[a]) ++b;
    const double sigma = reference_.sigma_at(a * period_);
    bool pulled = true, pushed = true;
    for (int i = 0; i < n; ++i) {
      const double s = sigma * model_.hitch_offsets()[i];
      pulled = pulled && s > 0;
      pushed = pushed && s < 0;
    }
    const auto u_N_at = [&](double t) { return reference_.sample(t).unicycle; };
    if (pulled || pushed) {
      const JointIntegration dir = pulled ? JointIntegration::backward : JointIntegration::forward;
      const std::vector<Eigen::VectorXd> beta = integrate_joint_reference(
          model_, u_N_at, a * period_, period_, b - a, steady(ref[pulled ? b : a], sigma), dir);
      for (int k = a; k <= b; ++k) beta_r_.col(k) = beta[std::size_t(k - a)];
    } else {
      for (int k = a; k <= b; ++k) beta_r_.col(k) = steady(ref[k], sigma);
    }
    for (int k = a; k <= b; ++k)
      u0_r_.col(k) = propagate_from_last_trailer(model_, beta_r_.col(k), ref[k].unicycle);
    a = b + 1;
  }
  // Standing points keep the joints of the last moving point before them (else the next one).
  for (int k = 1; k <= K; ++k)
    if (standing_[k] && !standing_[k - 1]) {
      for (int j = k; j <= K && standing_[j]; ++j) beta_r_.col(j) = beta_r_.col(k - 1);
    }

  // The Riccati difference equation, backward from the horizon.
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(nx, nx);
  for (int i = 0; i < n; ++i) Q(i, i) = params_.q_joint;
  Q(n, n) = params_.q_orientation;
  Q(n + 1, n + 1) = params_.q_position;
  Q(n + 2, n + 2) = params_.q_position;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2, 2);
  R(0, 0) = params_.r_omega;
  R(1, 1) = params_.r_v;
  const Eigen::MatrixXd P_end = params_.terminal_weight * Q;
  gains_ = Eigen::MatrixXd::Zero(2, nx * K);
  Eigen::MatrixXd P = P_end;
  Eigen::VectorXd q_r(nx);
  for (int k = K - 1; k >= 0; --k) {
    if (standing_[k]) {
      P = P_end;
      continue;
    }
    q_r.head(n) = beta_r_.col(k);
    q_r[n] = ref[k].posture.theta;
    q_r[n + 1] = ref[k].posture.x;
    q_r[n + 2] = ref[k].posture.y;
    const DiscreteLinearization lin = linearize_rk4(model_, q_r, u0_r_.col(k), period_);
    // x_err = T(theta_r) (q - q_r): A = T_(k+1) A_w T_k^-1, B = T_(k+1) B_w (T_k^-1 = T_k^T).
    const Eigen::MatrixXd T0 = error_frame(n, ref[k].posture.theta);
    const Eigen::MatrixXd T1 = error_frame(n, ref[k + 1].posture.theta);
    const Eigen::MatrixXd A = T1 * lin.A * T0.transpose();
    const Eigen::MatrixXd B = T1 * lin.B;
    const RiccatiStep rs = riccati_step(A, B, Q, R, P);
    gains_.middleCols(k * nx, nx) = rs.K;
    P = rs.P;
  }
  x_err_.resize(nx);
}

Eigen::Map<const Eigen::MatrixXd> LqrController::gain(int k) const noexcept {
  const int nx = model_.trailer_count() + 3;
  return {gains_.data() + std::size_t(k) * 2 * nx, 2, nx};
}

Eigen::Map<const Eigen::VectorXd> LqrController::reference_joints(int k) const noexcept {
  const int n = model_.trailer_count();
  return {beta_r_.data() + std::size_t(k) * n, n};
}

Velocity<double> LqrController::reference_input(int k) const noexcept {
  return u0_r_.col(k);
}

int LqrController::index(double t) const noexcept {
  const double k = std::round(t / period_);
  if (!(k > 0)) return 0;
  if (k >= steps_ - 1) return steps_ - 1;
  return int(k);
}

LoopStep<double> LqrController::step(double t, const Posture<double>& q_N,
                                     const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  LoopStep<double> out;
  ControlOutput<double>& c = out.control;
  const int n = model_.trailer_count();
  if (!std::isfinite(t) || beta.size() != n || !beta.allFinite() || !std::isfinite(q_N.theta) ||
      !std::isfinite(q_N.x) || !std::isfinite(q_N.y)) {
    c.status = ControlStatus::invalid_input;
    if (std::isfinite(t)) out.reference = reference_.sample(t);
    return out;
  }
  out.reference = reference_.sample(t);
  const Posture<double>& r = out.reference.posture;
  c.error = posture_error(r, q_N);  // Eq. 16
  c.weighted_error_norm = weighted_error_norm(c.error, w_);
  const int k = index(t);
  if (standing_[std::size_t(k)]) {
    // The reference stands: u_0 = 0 (see the class comment); Eq. 43 says whether it is reached.
    if (c.weighted_error_norm <= delta_) c.status = ControlStatus::goal_reached;
    return out;
  }
  for (int i = 0; i < n; ++i) x_err_[i] = beta[i] - beta_r_(i, k);
  const double dx = q_N.x - r.x, dy = q_N.y - r.y;
  const double cr = std::cos(r.theta), sr = std::sin(r.theta);
  x_err_[n] = wrap_to_pi(q_N.theta - r.theta);
  x_err_[n + 1] = cr * dx + sr * dy;
  x_err_[n + 2] = -sr * dx + cr * dy;
  // u_0 = u_0r - K_k x_err.
  Velocity<double> u = u0_r_.col(k);
  const double* K = gains_.data() + std::size_t(k) * 2 * (n + 3);
  for (int j = 0; j < n + 3; ++j) {
    u[0] -= K[2 * j] * x_err_[j];
    u[1] -= K[2 * j + 1] * x_err_[j];
  }
  if (!u.allFinite()) {
    c.status = ControlStatus::numerical_failure;
    return out;
  }
  c.nominal = u;
  c.phi = propagate_from_tractor(model_, beta, u);  // Eq. 11: the u_N it implies
  const ScaledCommand<double> scaled = scale_command(model_.tractor(), u);  // Eq. 38-40
  if (!scaled.bounded) {
    c.status = ControlStatus::numerical_failure;
    c.nominal.setZero();
    c.phi.setZero();
    return out;
  }
  c.command = scaled.command;
  c.wheels = scaled.wheels;
  c.scale = scaled.scale;
  c.saturated = scaled.saturated;
  return out;
}

}  // namespace ntrailer
