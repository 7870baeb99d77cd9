// The NMPC's nonlinear program (nmpc_problem.hpp). Derivations in docs/nmpc.md.
#include "nmpc_problem.hpp"

#include <ntrailer/core/scaling.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>

namespace ntrailer::detail {

double thread_cpu_seconds() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

namespace {
// Eigen's AutoDiff leaves the derivative vector empty where a result is constant.
template <typename A>
double derivative(const A& a, int j) {
  return j < a.derivatives().size() ? a.derivatives()[j] : 0.0;
}
}  // namespace

NmpcProblem::NmpcProblem(const Vehicle<double>& model, const NmpcParams& params)
    : model_(model),
      fixed_ad1_(model.cast<FixedAd::Ad1>()),
      fixed_ad2_(model.cast<FixedAd::Ad2>()),
      dynamic_ad1_(model.cast<DynamicAd::Ad1>()),
      dynamic_ad2_(model.cast<DynamicAd::Ad2>()),
      params_(params),
      N_(model.trailer_count()),
      n_(model.trailer_count() + 3),
      H_(params.horizon),
      nz_(params.horizon * (model.trailer_count() + 5)),
      m_(0),
      wheel_(model.tractor().has_wheel_limit()),
      wheel_radius_(model.tractor().wheel_radius),
      wheel_base_(model.tractor().wheel_base),
      max_wheel_speed_(model.tractor().max_wheel_speed) {
  m_ = H_ * n_ + (wheel_ ? 2 * H_ : 0);
  // Variable bounds at every node after the first: |beta_i| <= joint_limit_i - margin, and the
  // jackknife constraint |beta_i| <= jackknife_limit (pi: off).
  zl_bound_ = Eigen::VectorXd::Constant(nz_, -kIpoptInfinity);
  zu_bound_ = Eigen::VectorXd::Constant(nz_, kIpoptInfinity);
  const bool jackknife = params.jackknife_limit < Constants<double>::pi();
  for (int k = 1; k <= H_; ++k)
    for (int i = 0; i < N_; ++i) {
      const double joint = model.joint_limits()[i];
      double lim = std::isfinite(joint) ? joint - params.joint_limit_margin : kIpoptInfinity;
      if (jackknife) lim = std::min(lim, params.jackknife_limit);
      if (!(lim < kIpoptInfinity)) continue;
      zl_bound_[state_index(k) + i] = -lim;
      zu_bound_[state_index(k) + i] = lim;
    }

  // Constraint Jacobian: continuity row k n + i has x_(k+1),i (the identity) and the block of
  // interval k's variables (u_0 alone for k = 0, (x_k, u_k) after); the wheel rows u_k.
  for (int k = 0; k < H_; ++k)
    for (int i = 0; i < n_; ++i) {
      jac_row_.push_back(k * n_ + i);
      jac_col_.push_back(state_index(k + 1) + i);
      const int first = k == 0 ? input_index(0) : state_index(k);
      const int last = input_index(k) + 2;
      for (int c = first; c < last; ++c) {
        jac_row_.push_back(k * n_ + i);
        jac_col_.push_back(c);
      }
    }
  if (wheel_)
    for (int k = 0; k < H_; ++k)
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) {
          jac_row_.push_back(H_ * n_ + 2 * k + r);
          jac_col_.push_back(input_index(k) + c);
        }

  // Hessian of the Lagrangian (lower triangle): block 0 (u_0), blocks k = 1..H-1 (x_k, u_k)
  // dense, x_H's block (dense: the Riccati terminal cost), and the rate terms' coupling of u_k
  // with u_(k-1).
  auto add_block = [this](int base, int size) {
    for (int a = 0; a < size; ++a)
      for (int b = 0; b <= a; ++b) {
        hess_row_.push_back(base + a);
        hess_col_.push_back(base + b);
      }
  };
  add_block(input_index(0), 2);
  for (int k = 1; k < H_; ++k) add_block(state_index(k), n_ + 2);
  add_block(state_index(H_), n_);
  for (int k = 1; k < H_; ++k)
    for (int c = 0; c < 2; ++c) {
      hess_row_.push_back(input_index(k) + c);
      hess_col_.push_back(input_index(k - 1) + c);
    }

  data.x0 = Eigen::VectorXd::Zero(n_);
  data.h = Eigen::VectorXd::Constant(H_, params.step);
  data.ref_state = Eigen::MatrixXd::Zero(n_, H_ + 1);
  data.ref_input = Eigen::MatrixXd::Zero(2, H_);
  data.terminal = Eigen::MatrixXd::Zero(n_, n_);
  data.stage_terminal = params.terminal_cost == NmpcTerminal::stage;
  data.start = Eigen::VectorXd::Zero(nz_);
}

Eigen::VectorXd NmpcProblem::node_state(const double* z, int k) const {
  if (k == 0) return data.x0;
  return Eigen::Map<const Eigen::VectorXd>(z + state_index(k), n_);
}

Velocity<double> NmpcProblem::node_input(const double* z, int k) const {
  return {z[input_index(k)], z[input_index(k) + 1]};
}

double NmpcProblem::node_weight(int k) const noexcept {
  return data.h[k - 1] + (k == H_ && data.stage_terminal ? params_.terminal_weight : 0.0);
}

// The cost (docs/nmpc.md): per node k = 1..H, c_k [q_p ||(e_x, e_y)||^2 + 2 q_o (1 - cos e_theta)
// + q_j ||beta - beta_r||^2] with c_k = h_(k-1) (+ the terminal weight at k = H); per interval,
// h_k [r_omega (omega - omega_r)^2 + r_v (v - v_r)^2] + r_domega (omega_k - omega_(k-1))^2 +
// r_dv (v_k - v_(k-1))^2, u_(-1) the previously applied input. e is Eq. 16's (reference minus
// the last trailer's posture); 2 (1 - cos e) = e^2 + O(e^4) is smooth and 2 pi periodic.
double NmpcProblem::objective(const double* z) const {
  double f = 0;
  for (int k = 1; k <= H_; ++k) {
    const double c = node_weight(k);
    const double* x = z + state_index(k);
    double s = 0;
    for (int i = 0; i < N_; ++i) s += params_.q_joint * std::pow(x[i] - data.ref_state(i, k), 2);
    s += 2 * params_.q_orientation * (1 - std::cos(x[N_] - data.ref_state(N_, k)));
    s += params_.q_position * (std::pow(x[N_ + 1] - data.ref_state(N_ + 1, k), 2) +
                               std::pow(x[N_ + 2] - data.ref_state(N_ + 2, k), 2));
    f += c * s;
  }
  // The terminal cost d^T P d, d = x_H - x_r,H (the reference's theta unwrapped next to the
  // measured one, so that d_theta is continuous).
  const Eigen::Map<const Eigen::VectorXd> xH(z + state_index(H_), n_);
  const Eigen::VectorXd d = xH - data.ref_state.col(H_);
  f += d.dot(data.terminal * d);
  Velocity<double> prev = data.u_prev;
  for (int k = 0; k < H_; ++k) {
    const Velocity<double> u = node_input(z, k);
    f += data.h[k] * (params_.r_omega * std::pow(u[0] - data.ref_input(0, k), 2) +
                      params_.r_v * std::pow(u[1] - data.ref_input(1, k), 2));
    f +=
        params_.r_domega * std::pow(u[0] - prev[0], 2) + params_.r_dv * std::pow(u[1] - prev[1], 2);
    prev = u;
  }
  return f;
}

void NmpcProblem::objective_gradient(const double* z, double* grad) const {
  std::fill(grad, grad + nz_, 0.0);
  for (int k = 1; k <= H_; ++k) {
    const double c = node_weight(k);
    const double* x = z + state_index(k);
    double* g = grad + state_index(k);
    for (int i = 0; i < N_; ++i) g[i] = 2 * c * params_.q_joint * (x[i] - data.ref_state(i, k));
    g[N_] = 2 * c * params_.q_orientation * std::sin(x[N_] - data.ref_state(N_, k));
    g[N_ + 1] = 2 * c * params_.q_position * (x[N_ + 1] - data.ref_state(N_ + 1, k));
    g[N_ + 2] = 2 * c * params_.q_position * (x[N_ + 2] - data.ref_state(N_ + 2, k));
  }
  {
    const Eigen::Map<const Eigen::VectorXd> xH(z + state_index(H_), n_);
    Eigen::Map<Eigen::VectorXd>(grad + state_index(H_), n_) +=
        (data.terminal + data.terminal.transpose()) * (xH - data.ref_state.col(H_));
  }
  const double r[2] = {params_.r_omega, params_.r_v};
  const double rd[2] = {params_.r_domega, params_.r_dv};
  for (int k = 0; k < H_; ++k)
    for (int j = 0; j < 2; ++j) {
      const double u = z[input_index(k) + j];
      const double prev = k == 0 ? data.u_prev[j] : z[input_index(k - 1) + j];
      double g = 2 * data.h[k] * r[j] * (u - data.ref_input(j, k)) + 2 * rd[j] * (u - prev);
      if (k + 1 < H_) g -= 2 * rd[j] * (z[input_index(k + 1) + j] - u);
      grad[input_index(k) + j] = g;
    }
}

// Continuity c_k = x_(k+1) - Phi(x_k, u_k, h_k) (= 0); wheel rows r omega_R = v + b omega / 2 and
// r omega_L = v - b omega / 2 divided by r (Eq. 37), within [-omega_w,max, omega_w,max].
void NmpcProblem::constraints(const double* z, double* g) const {
  for (int k = 0; k < H_; ++k) {
    const Eigen::VectorXd next =
        shoot<double>(model_, node_state(z, k), node_input(z, k), data.h[k], params_.rk4_substeps);
    for (int i = 0; i < n_; ++i) g[k * n_ + i] = z[state_index(k + 1) + i] - next[i];
  }
  if (wheel_)
    for (int k = 0; k < H_; ++k) {
      const WheelSpeeds<double> w = wheel_speeds(model_.tractor(), node_input(z, k));
      g[H_ * n_ + 2 * k] = w.right;
      g[H_ * n_ + 2 * k + 1] = w.left;
    }
}

void NmpcProblem::constraint_bounds(double* g_l, double* g_u) const {
  for (int r = 0; r < H_ * n_; ++r) g_l[r] = g_u[r] = 0;
  for (int r = H_ * n_; r < m_; ++r) {
    g_l[r] = -max_wheel_speed_;
    g_u[r] = max_wheel_speed_;
  }
}

template <typename Ad>
void NmpcProblem::jacobian_blocks(const Vehicle<typename Ad::Ad1>& v, const double* z,
                                  double* values) const {
  using Ad1 = typename Ad::Ad1;
  const int m = n_ + 2;
  int e = 0;
  for (int k = 0; k < H_; ++k) {
    // Forward-mode AutoDiff of Phi over (x_k, u_k): seed variable j with the unit vector e_j.
    const Eigen::VectorXd xk = node_state(z, k);
    const Velocity<double> uk = node_input(z, k);
    Eigen::Matrix<Ad1, Eigen::Dynamic, 1> q(n_);
    for (int i = 0; i < n_; ++i) q[i] = Ad1(xk[i], m, i);
    const Velocity<Ad1> u{Ad1(uk[0], m, n_), Ad1(uk[1], m, n_ + 1)};
    const Eigen::Matrix<Ad1, Eigen::Dynamic, 1> next =
        shoot<Ad1>(v, q, u, data.h[k], params_.rk4_substeps);
    for (int i = 0; i < n_; ++i) {
      values[e++] = 1;
      const int first = k == 0 ? n_ : 0;
      for (int j = first; j < m; ++j) values[e++] = -derivative(next[i], j);
    }
  }
}

void NmpcProblem::constraint_jacobian(const double* z, double* values) const {
  if (n_ + 2 <= kMaxStackDerivatives)
    jacobian_blocks<FixedAd>(fixed_ad1_, z, values);
  else
    jacobian_blocks<DynamicAd>(dynamic_ad1_, z, values);
  if (wheel_) {
    const double a = wheel_base_ / (2 * wheel_radius_), b = 1 / wheel_radius_;
    int e = int(jac_row_.size()) - 4 * H_;  // the wheel rows' entries come last
    for (int k = 0; k < H_; ++k) {
      values[e++] = a;
      values[e++] = b;
      values[e++] = -a;
      values[e++] = b;
    }
  }
}

void NmpcProblem::lagrangian_hessian(const double* z, double obj_factor, const double* lambda,
                                     double* values) const {
  const int m = n_ + 2;
  const int block = m * (m + 1) / 2;
  auto tri = [](int a, int b) { return a * (a + 1) / 2 + b; };
  auto block_offset = [&](int k) { return k == 0 ? 0 : 3 + (k - 1) * block; };
  const int terminal = 3 + (H_ - 1) * block;
  const int rate = terminal + n_ * (n_ + 1) / 2;
  std::fill(values, values + hess_row_.size(), 0.0);

  // The cost's second derivatives (diagonal, plus the rate coupling).
  const double rd[2] = {params_.r_domega, params_.r_dv};
  const double r[2] = {params_.r_omega, params_.r_v};
  for (int k = 1; k <= H_; ++k) {
    const double c = obj_factor * node_weight(k);
    const double* x = z + state_index(k);
    auto at = [&](int i) -> double& {
      return k == H_ ? values[terminal + tri(i, i)] : values[block_offset(k) + tri(i, i)];
    };
    for (int i = 0; i < N_; ++i) at(i) += 2 * c * params_.q_joint;
    at(N_) += 2 * c * params_.q_orientation * std::cos(x[N_] - data.ref_state(N_, k));
    at(N_ + 1) += 2 * c * params_.q_position;
    at(N_ + 2) += 2 * c * params_.q_position;
  }
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b <= a; ++b)
      values[terminal + tri(a, b)] += obj_factor * (data.terminal(a, b) + data.terminal(b, a));
  for (int k = 0; k < H_; ++k)
    for (int j = 0; j < 2; ++j) {
      const int local = k == 0 ? j : n_ + j;
      double d = 2 * data.h[k] * r[j] + 2 * rd[j];
      if (k + 1 < H_) d += 2 * rd[j];
      values[block_offset(k) + tri(local, local)] += obj_factor * d;
      if (k >= 1) values[rate + 2 * (k - 1) + j] += obj_factor * (-2 * rd[j]);
    }

  if (n_ + 2 <= kMaxStackDerivatives)
    hessian_blocks<FixedAd>(fixed_ad2_, z, lambda, values);
  else
    hessian_blocks<DynamicAd>(dynamic_ad2_, z, lambda, values);
}

// The continuity constraints' part of the Hessian: -sum_i lambda_(k n + i) d^2 Phi_i /
// d(x_k, u_k)^2, by forward-over-forward AutoDiff of the scalar lambda^T Phi, added into the
// blocks (values already holds the cost's part).
template <typename Ad>
void NmpcProblem::hessian_blocks(const Vehicle<typename Ad::Ad2>& v, const double* z,
                                 const double* lambda, double* values) const {
  using Ad1 = typename Ad::Ad1;
  using Ad2 = typename Ad::Ad2;
  using Inner = typename Ad1::DerType;
  using Outer = typename Ad2::DerType;
  const int m = n_ + 2;
  const int block = m * (m + 1) / 2;
  auto tri = [](int a, int b) { return a * (a + 1) / 2 + b; };
  auto block_offset = [&](int k) { return k == 0 ? 0 : 3 + (k - 1) * block; };
  for (int k = 0; k < H_; ++k) {
    const Eigen::VectorXd xk = node_state(z, k);
    const Velocity<double> uk = node_input(z, k);
    auto seed = [m](double value, int j) {
      Outer d(m);
      for (int l = 0; l < m; ++l) d[l] = Ad1(l == j ? 1.0 : 0.0, Inner::Zero(m));
      return Ad2(Ad1(value, m, j), d);
    };
    Eigen::Matrix<Ad2, Eigen::Dynamic, 1> q(n_);
    for (int i = 0; i < n_; ++i) q[i] = seed(xk[i], i);
    const Velocity<Ad2> u{seed(uk[0], n_), seed(uk[1], n_ + 1)};
    const Eigen::Matrix<Ad2, Eigen::Dynamic, 1> next =
        shoot<Ad2>(v, q, u, data.h[k], params_.rk4_substeps);
    Outer zero(m);
    for (int l = 0; l < m; ++l) zero[l] = Ad1(0.0, Inner::Zero(m));
    Ad2 s(Ad1(0.0, Inner::Zero(m)), zero);
    for (int i = 0; i < n_; ++i) s += Ad2(Ad1(-lambda[k * n_ + i])) * next[i];
    const int first = k == 0 ? n_ : 0;
    for (int a = first; a < m; ++a)
      for (int b = first; b <= a; ++b)
        values[block_offset(k) + tri(a - first, b - first)] += derivative(s.derivatives()[a], b);
  }
}

bool NmpcProblem::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                               Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) {
  n = nz_;
  m = m_;
  nnz_jac_g = Ipopt::Index(jac_row_.size());
  nnz_h_lag = Ipopt::Index(hess_row_.size());
  index_style = C_STYLE;
  return true;
}

bool NmpcProblem::get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u,
                                  Ipopt::Index, Ipopt::Number* g_l, Ipopt::Number* g_u) {
  std::copy(zl_bound_.data(), zl_bound_.data() + nz_, x_l);
  std::copy(zu_bound_.data(), zu_bound_.data() + nz_, x_u);
  constraint_bounds(g_l, g_u);
  return true;
}

bool NmpcProblem::get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z,
                                     Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index,
                                     bool init_lambda, Ipopt::Number* lambda) {
  if (init_x) std::copy(data.start.data(), data.start.data() + nz_, x);
  if (init_z || init_lambda) {
    if (!data.start_duals) return false;
    if (init_z) {
      std::copy(data.start_zl.data(), data.start_zl.data() + nz_, z_L);
      std::copy(data.start_zu.data(), data.start_zu.data() + nz_, z_U);
    }
    if (init_lambda) std::copy(data.start_lambda.data(), data.start_lambda.data() + m_, lambda);
  }
  return true;
}

bool NmpcProblem::eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) {
  obj_value = objective(x);
  return std::isfinite(obj_value);
}

bool NmpcProblem::eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) {
  objective_gradient(x, grad_f);
  return true;
}

bool NmpcProblem::eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index,
                         Ipopt::Number* g) {
  constraints(x, g);
  return true;
}

bool NmpcProblem::eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                             Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) {
  if (values == nullptr) {
    std::copy(jac_row_.begin(), jac_row_.end(), iRow);
    std::copy(jac_col_.begin(), jac_col_.end(), jCol);
  } else {
    constraint_jacobian(x, values);
  }
  return true;
}

bool NmpcProblem::eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor,
                         Ipopt::Index, const Ipopt::Number* lambda, bool, Ipopt::Index,
                         Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) {
  if (values == nullptr) {
    std::copy(hess_row_.begin(), hess_row_.end(), iRow);
    std::copy(hess_col_.begin(), hess_col_.end(), jCol);
  } else {
    lagrangian_hessian(x, obj_factor, lambda, values);
  }
  return true;
}

bool NmpcProblem::intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number,
                                        Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                                        Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                                        const Ipopt::IpoptData*,
                                        Ipopt::IpoptCalculatedQuantities*) {
  result.iterations = int(iter);
  if (thread_cpu_seconds() > cpu_deadline) {
    result.over_budget = true;
    return false;  // Ipopt stops with User_Requested_Stop
  }
  return true;
}

void NmpcProblem::finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* x,
                                    const Ipopt::Number* z_L, const Ipopt::Number* z_U,
                                    Ipopt::Index, const Ipopt::Number* g,
                                    const Ipopt::Number* lambda, Ipopt::Number obj_value,
                                    const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  result.z = Eigen::Map<const Eigen::VectorXd>(x, nz_);
  result.zl = Eigen::Map<const Eigen::VectorXd>(z_L, nz_);
  result.zu = Eigen::Map<const Eigen::VectorXd>(z_U, nz_);
  result.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m_);
  result.cost = obj_value;
  std::vector<double> g_l(m_), g_u(m_);
  constraint_bounds(g_l.data(), g_u.data());
  double v = 0;
  for (int r = 0; r < m_; ++r) v = std::max({v, g_l[r] - g[r], g[r] - g_u[r]});
  for (int j = 0; j < nz_; ++j) v = std::max({v, zl_bound_[j] - x[j], x[j] - zu_bound_[j]});
  result.violation = std::isfinite(v) && result.z.allFinite() ? v : kIpoptInfinity;
  result.finalized = true;
}

}  // namespace ntrailer::detail
