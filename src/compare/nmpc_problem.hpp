// The NMPC's nonlinear program as Ipopt sees it (private to src/compare): the multiple-shooting
// transcription of Eq. 10 over the horizon, its cost, its constraints and their exact
// derivatives (hand-derived for the cost and the linear wheel constraints, forward-mode AutoDiff
// for the RK4 shooting maps, forward-over-forward AutoDiff for their second derivatives).
//
// Variables z = [u_0, x_1, u_1, x_2, ..., u_(H-1), x_H]: u_k = (omega_0, v_0) on interval k, x_k
// the state (beta_1..beta_N, theta_N, x_N, y_N) at node k; x_0 is the measured state, a
// parameter. So (x_k, u_k) is one contiguous block of n + 2 variables for k >= 1.
#pragma once

#include <ntrailer/compare/params.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <IpTNLP.hpp>
#include <unsupported/Eigen/AutoDiff>

#include <Eigen/Core>

#include <vector>

namespace ntrailer::detail {

/// Forward-mode AutoDiff scalars with at most MaxSize derivatives (Eigen::Dynamic: any number):
/// Ad1 carries first derivatives, Ad2 (forward over forward) second ones. A fixed MaxSize keeps
/// the derivative vectors on the stack, which is most of the evaluation's cost otherwise.
template <int MaxSize>
struct AdTypes {
  using Ad1 = Eigen::AutoDiffScalar<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxSize, 1>>;
  using Ad2 = Eigen::AutoDiffScalar<Eigen::Matrix<Ad1, Eigen::Dynamic, 1, 0, MaxSize, 1>>;
};
/// The largest n + 2 = N + 5 evaluated with stack-held derivatives (N <= 11); larger chains use
/// heap-held ones.
inline constexpr int kMaxStackDerivatives = 16;
using FixedAd = AdTypes<kMaxStackDerivatives>;
using DynamicAd = AdTypes<Eigen::Dynamic>;

/// Ipopt's "infinite" bound (its nlp_lower/upper_bound_inf default is +-1e19).
inline constexpr double kIpoptInfinity = 2e19;

/// The RK4 shooting map Phi(x, u, h): rk4_substeps classical RK4 steps of Eq. 10, u held.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> shoot(const Vehicle<Scalar>& v,
                                               Eigen::Matrix<Scalar, Eigen::Dynamic, 1> q,
                                               const Velocity<Scalar>& u, double h, int substeps) {
  Rk4Workspace<Scalar, kDynamic> ws(v.trailer_count());
  const Scalar dh = Scalar(h / substeps);
  for (int s = 0; s < substeps; ++s) rk4_step(v, q, u, dh, ws);
  return q;
}

/// Everything a solve is set up with: the data that change from instant to instant.
struct NmpcData {
  Eigen::VectorXd x0;  ///< measured state (n)
  Eigen::VectorXd h;   ///< interval lengths (H) [s]
  Eigen::MatrixXd
      ref_state;  ///< reference state per node 0..H (n x H+1): beta_r, theta_r, x_r, y_r
  Eigen::MatrixXd ref_input;  ///< reference input per interval (2 x H): u_0r (0 for a set-point)
  /// The terminal cost's matrix P (n x n, symmetric): (x_H - x_r,H)^T P (x_H - x_r,H); zero
  /// with a stage terminal (whose terminal weight is in the node weight instead).
  Eigen::MatrixXd terminal;
  /// Whether node H's weight carries terminal_weight x the stage weights instead (terminal_cost
  /// stage, or riccati where the reference's end stands still).
  bool stage_terminal{false};
  Velocity<double> u_prev{Velocity<double>::Zero()};  ///< the previously applied input
  Eigen::VectorXd start;                              ///< starting point z (nz)
  bool start_duals{false};  ///< whether lambda/z_L/z_U below are a warm start
  Eigen::VectorXd start_lambda, start_zl, start_zu;
};

/// What the last solve left.
struct NmpcResult {
  Eigen::VectorXd z, lambda, zl, zu;
  double cost{0};
  double violation{0};  ///< max constraint violation of z (inf-norm) [model units]
  int iterations{0};
  bool finalized{false};
  bool over_budget{false};  ///< stopped by cpu_deadline
};

/// CPU time consumed by the calling thread [s] (CLOCK_THREAD_CPUTIME_ID).
double thread_cpu_seconds() noexcept;

class NmpcProblem : public Ipopt::TNLP {
 public:
  NmpcProblem(const Vehicle<double>& model, const NmpcParams& params);

  int state_size() const noexcept { return n_; }
  int horizon() const noexcept { return H_; }
  int variable_count() const noexcept { return nz_; }
  int constraint_count() const noexcept { return m_; }
  int jacobian_nonzeros() const noexcept { return int(jac_row_.size()); }
  int hessian_nonzeros() const noexcept { return int(hess_row_.size()); }
  bool has_wheel_constraints() const noexcept { return wheel_; }
  /// Index of u_k / x_k (k >= 1) in z.
  int input_index(int k) const noexcept { return k * (n_ + 2); }
  int state_index(int k) const noexcept { return (k - 1) * (n_ + 2) + 2; }
  const Eigen::VectorXd& lower_bounds() const noexcept { return zl_bound_; }
  const Eigen::VectorXd& upper_bounds() const noexcept { return zu_bound_; }

  NmpcData data;
  NmpcResult result;
  /// The thread CPU time (thread_cpu_seconds) at which a solve stops at its next iteration [s]:
  /// the budget on the solving thread alone (Ipopt's own max_cpu_time counts the process's).
  double cpu_deadline{Constants<double>::infinity()};

  // Plain evaluations (also what the tests check against finite differences).
  double objective(const double* z) const;
  void objective_gradient(const double* z, double* grad) const;
  void constraints(const double* z, double* g) const;
  void constraint_jacobian(const double* z, double* values) const;
  void lagrangian_hessian(const double* z, double obj_factor, const double* lambda,
                          double* values) const;
  const std::vector<int>& jacobian_rows() const noexcept { return jac_row_; }
  const std::vector<int>& jacobian_cols() const noexcept { return jac_col_; }
  const std::vector<int>& hessian_rows() const noexcept { return hess_row_; }
  const std::vector<int>& hessian_cols() const noexcept { return hess_col_; }
  /// Constraint bounds (m each).
  void constraint_bounds(double* g_l, double* g_u) const;

  // Ipopt::TNLP
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess,
              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu,
                             Ipopt::Number d_norm, Ipopt::Number regularization_size,
                             Ipopt::Number alpha_du, Ipopt::Number alpha_pr, Ipopt::Index ls_trials,
                             const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  // The state x_k of node k (k = 0: the measured x0) and the input u_k, read from z.
  Eigen::VectorXd node_state(const double* z, int k) const;
  Velocity<double> node_input(const double* z, int k) const;
  // Weight of node k's state cost: h_(k-1) (stage), + terminal_weight at k = H (stage terminal).
  double node_weight(int k) const noexcept;

  template <typename Ad>
  void jacobian_blocks(const Vehicle<typename Ad::Ad1>& v, const double* z, double* values) const;
  template <typename Ad>
  void hessian_blocks(const Vehicle<typename Ad::Ad2>& v, const double* z, const double* lambda,
                      double* values) const;

  Vehicle<double> model_;
  Vehicle<FixedAd::Ad1> fixed_ad1_;
  Vehicle<FixedAd::Ad2> fixed_ad2_;
  Vehicle<DynamicAd::Ad1> dynamic_ad1_;
  Vehicle<DynamicAd::Ad2> dynamic_ad2_;
  NmpcParams params_;
  int N_, n_, H_, nz_, m_;
  bool wheel_;
  double wheel_radius_, wheel_base_, max_wheel_speed_;
  Eigen::VectorXd zl_bound_, zu_bound_;
  std::vector<int> jac_row_, jac_col_, hess_row_, hess_col_;
};

}  // namespace ntrailer::detail
