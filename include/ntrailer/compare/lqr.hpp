// The time-varying LQR comparator (issue 15; the standard linear design for trailers, Ljungqvist
// et al. 2019): the model Eq. 10 linearised along the reference (beta_r(t), u_0r(t), q_Nr(t)),
// discretised at the control period by RK4 with exact (AutoDiff) Jacobians, its Riccati
// difference equation solved backward over [0, horizon] once in the constructor; the step looks
// the gain up, u_0 = u_0r - K_k x_err, and scales the wheels as the cascade does (Eq. 37-40).
// docs/comparators.md has the derivation and what the controller does at cusps.
#pragma once

#include <ntrailer/compare/params.hpp>
#include <ntrailer/compare/timed_reference.hpp>
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/check.hpp>
#include <ntrailer/core/loop_controller.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <Eigen/Core>

#include <vector>

namespace ntrailer {

/// Checks LqrParams (group "controller.lqr"): the q_* and terminal_weight finite >= 0, r_omega and
/// r_v finite > 0.
CheckResult check_lqr(const LqrParams& p) noexcept;

/// The RK4 map q_(k+1) = F(q_k, u_0) of Eq. 10 over one step h [s] with u_0 held, and its
/// Jacobians A = dF/dq ((N+3) x (N+3)), B = dF/du_0 ((N+3) x 2), exact (forward AutoDiff).
struct DiscreteLinearization {
  Eigen::VectorXd next;  ///< F(q, u_0)
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
};
DiscreteLinearization linearize_rk4(const Vehicle<double>& model, const Eigen::VectorXd& q,
                                    const Velocity<double>& u0, double h);

/// One step of the Riccati difference equation, backward: given the cost-to-go P_(k+1),
/// K_k = (R + B' P B)^-1 B' P A and P_k = Q + A' P (A - B K_k) (symmetrised).
struct RiccatiStep {
  Eigen::MatrixXd K;  ///< 2 x (N+3)
  Eigen::MatrixXd P;  ///< (N+3) x (N+3)
};
RiccatiStep riccati_step(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                         const Eigen::MatrixXd& P_next);

/// Time-varying LQR path/trajectory following for the nSNT vehicle.
///
/// Error state x_err = [beta - beta_r (dim N), F(theta_N - theta_Nr), R(theta_Nr)^T (p_N -
/// p_Nr)] (the last trailer's position error in the reference's frame: along, then across),
/// input error u_0 - u_0r. The reference chain: beta_r(t) integrated along the reference where the
/// joint dynamics are stable (backward from the end of a pulled stretch, forward from the start of
/// a pushed one), from the steady turn at that end; the instant steady turn where the offsets
/// are mixed. u_0r = J_1^-1(beta_1r) ... J_N^-1(beta_Nr) u_Nr (Eq. 12).
///
/// Where the reference stands still (a path's dwell at a cusp, its goal, or a trajectory whose
/// velocity is zero) the linearisation cannot steer e_x, e_y, so the gain is zero there and the
/// command u_0 = 0; each moving stretch is its own finite-horizon problem with the terminal cost
/// terminal_weight x Q at its end. While standing, ||W e|| <= delta (Eq. 43) reports
/// goal_reached.
class LqrController {
 public:
  /// Throws InvalidParameter on bad params (check_lqr), a control period, horizon, w or delta
  /// out of range, a horizon of more than kMaxSteps control periods, and for a set-point
  /// reference (the exact message is kSetPointRefusal). horizon [s]: the run's duration (the
  /// Riccati sweep runs backward from it; periodic references need it). w, delta: Eq. 17, 43.
  /// Allocates: the gains, beta_r and u_0r on the grid t_k = k control_period.
  LqrController(const Vehicle<double>& model, const LqrParams& params,
                const TimedReference& reference, double control_period, double horizon,
                double w = ControllerParams<double>{}.w,
                double delta = ControllerParams<double>{}.delta);

  /// One control step at t [s] (the grid point nearest t is used; after the horizon the last
  /// one). beta: dim N. noexcept, no allocation. A non-finite input or a beta of the wrong size
  /// gives a zero command and invalid_input. The wheel speeds of the command are within
  /// omega_w,max (Eq. 37-40). `phi` reports the last trailer's velocity the command implies
  /// (Eq. 11).
  LoopStep<double> step(double t, const Posture<double>& q_N,
                        const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;

  const Vehicle<double>& model() const noexcept { return model_; }
  const LqrParams& params() const noexcept { return params_; }

  /// The grid: steps() gains K_0 .. K_(steps()-1), each 2 x (N+3).
  int steps() const noexcept { return steps_; }
  Eigen::Map<const Eigen::MatrixXd> gain(int k) const noexcept;
  /// beta_r(t_k) (dim N) and u_0r(t_k), k = 0..steps().
  Eigen::Map<const Eigen::VectorXd> reference_joints(int k) const noexcept;
  Velocity<double> reference_input(int k) const noexcept;
  /// Whether the reference stands still at t_k (gain zero, u_0 = 0).
  bool standing(int k) const noexcept { return standing_[std::size_t(k)] != 0; }

  static constexpr int kMaxSteps = 2'000'000;
  static constexpr const char* kSetPointRefusal =
      "lqr cannot do the set-point task: no smooth static feedback stabilises a nonholonomic "
      "vehicle at a point (Brockett); give a path to the goal (controller.task: path)";

 private:
  int index(double t) const noexcept;

  Vehicle<double> model_;
  LqrParams params_;
  TimedReference reference_;
  double period_;
  double w_, delta_;
  int steps_{0};
  Eigen::MatrixXd gains_;       // 2 x (N+3) steps_, K_k in columns [k (N+3), (k+1) (N+3))
  Eigen::MatrixXd beta_r_;      // N x (steps_ + 1)
  Eigen::MatrixXd u0_r_;        // 2 x (steps_ + 1)
  std::vector<char> standing_;  // steps_ + 1
  Eigen::VectorXd x_err_;       // N + 3, the step's workspace
};

}  // namespace ntrailer
