// The NMPC comparator (compare/nmpc.hpp): its parameter checks, its derivatives against central
// finite differences, its constraints (joint and wheel limits), closed-loop set-point and
// tracking behaviour, warm start, the fallback path and determinism.
#include <ntrailer/compare/nmpc.hpp>

#include "compare_test_support.hpp"
#include "nmpc_problem.hpp"

#include <ntrailer/compare/lqr.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/run_controllers.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace ntrailer {
namespace {

Vehicle<double> vehicle(int n, double max_wheel_speed = Constants<double>::infinity(),
                        double joint_limit = Constants<double>::infinity()) {
  std::vector<TrailerParams<double>> t(n);
  for (int i = 0; i < n; ++i) {
    t[i].hitch_offset = i % 2 == 0 ? 0.048 : -0.032;
    t[i].joint_limit = joint_limit;
  }
  TractorParams<double> tr;
  tr.max_wheel_speed = max_wheel_speed;
  return Vehicle<double>(tr, t);
}

// The true plant: Eq. 10 integrated with RK4 (10 substeps) over one control period.
struct Plant {
  Vehicle<double> v;
  Eigen::VectorXd q;  // beta, theta_N, x_N, y_N
  void advance(const Velocity<double>& u, double T) {
    Rk4Workspace<double, kDynamic> ws(v.trailer_count());
    constexpr int kSubsteps = 10;
    for (int s = 0; s < kSubsteps; ++s) rk4_step(v, q, u, T / kSubsteps, ws);
  }
  Posture<double> last() const {
    const int n = v.trailer_count();
    return {q[n], q[n + 1], q[n + 2]};
  }
  Eigen::VectorXd beta() const { return q.head(v.trailer_count()); }
};

NmpcStep step(NmpcController& c, double t, const Plant& p) {
  return c.step(t, p.last(), p.beta());
}

// --- parameters ---------------------------------------------------------------------------

std::string message_for(const NmpcParams& p, const Vehicle<double>& v = vehicle(1)) {
  try {
    NmpcController c(v, p, TimedReference(SetPoint<double>{}, 1), 0.1, 0.1, 0.02);
  } catch (const InvalidParameter& e) {
    return e.what();
  }
  return "";
}

TEST(NmpcParams, EveryRuleHasItsMessage) {
  struct Case {
    void (*edit)(NmpcParams&);
    const char* message;
  };
  const Case cases[] = {
      {[](NmpcParams& p) { p.horizon = 0; },
       "controller.nmpc.horizon: must be an integer in [1, 500] (got 0)"},
      {[](NmpcParams& p) { p.horizon = 501; },
       "controller.nmpc.horizon: must be an integer in [1, 500] (got 501)"},
      {[](NmpcParams& p) { p.step = 0; },
       "controller.nmpc.step: must be a finite number > 0 (got 0)"},
      {[](NmpcParams& p) { p.step = std::nan(""); },
       "controller.nmpc.step: must be a finite number > 0 (got nan)"},
      {[](NmpcParams& p) { p.rk4_substeps = 101; },
       "controller.nmpc.rk4_substeps: must be an integer in [1, 100] (got 101)"},
      {[](NmpcParams& p) { p.q_position = -1; },
       "controller.nmpc.q_position: must be a finite number >= 0 (got -1)"},
      {[](NmpcParams& p) { p.q_orientation = Constants<double>::infinity(); },
       "controller.nmpc.q_orientation: must be a finite number >= 0 (got inf)"},
      {[](NmpcParams& p) { p.q_joint = -0.5; },
       "controller.nmpc.q_joint: must be a finite number >= 0 (got -0.5)"},
      {[](NmpcParams& p) { p.r_omega = -1; },
       "controller.nmpc.r_omega: must be a finite number >= 0 (got -1)"},
      {[](NmpcParams& p) { p.r_v = std::nan(""); },
       "controller.nmpc.r_v: must be a finite number >= 0 (got nan)"},
      {[](NmpcParams& p) { p.r_domega = -2; },
       "controller.nmpc.r_domega: must be a finite number >= 0 (got -2)"},
      {[](NmpcParams& p) { p.r_dv = -3; },
       "controller.nmpc.r_dv: must be a finite number >= 0 (got -3)"},
      {[](NmpcParams& p) { p.terminal_weight = -1; },
       "controller.nmpc.terminal_weight: must be a finite number >= 0 (got -1)"},
      {[](NmpcParams& p) { p.max_iterations = 0; },
       "controller.nmpc.max_iterations: must be an integer in [1, 10000] (got 0)"},
      {[](NmpcParams& p) { p.max_cpu_time = 0; },
       "controller.nmpc.max_cpu_time: must be > 0 (or infinite for no cap) (got 0)"},
      {[](NmpcParams& p) { p.tolerance = 0; },
       "controller.nmpc.tolerance: must be a finite number > 0 (got 0)"},
      {[](NmpcParams& p) { p.hessian = NmpcHessian(7); },
       "controller.nmpc.hessian: must be exact or limited_memory (got 7)"},
      {[](NmpcParams& p) { p.joint_limit_margin = -0.01; },
       "controller.nmpc.joint_limit_margin: must be a finite number >= 0 (got -0.01)"},
      {[](NmpcParams& p) { p.solve_every = 0; },
       "controller.nmpc.solve_every: must be an integer >= 1 (got 0)"},
  };
  for (const Case& c : cases) {
    NmpcParams p;
    c.edit(p);
    EXPECT_EQ(message_for(p), c.message);
  }
  NmpcParams p;
  p.joint_limit_margin = 0.3;
  EXPECT_EQ(message_for(p, vehicle(2, Constants<double>::infinity(), 0.3)),
            "controller.nmpc.joint_limit_margin: must be below every joint limit (got 0.3)");
  EXPECT_EQ(message_for(NmpcParams{}), "");
  // The controller's own arguments.
  const TimedReference sp(SetPoint<double>{}, 1);
  EXPECT_THROW(NmpcController(vehicle(1), NmpcParams{}, sp, 0, 0.1, 0.02), InvalidParameter);
  EXPECT_THROW(NmpcController(vehicle(1), NmpcParams{}, sp, 0.1, 0, 0.02), InvalidParameter);
  EXPECT_THROW(NmpcController(vehicle(1), NmpcParams{}, sp, 0.1, 0.1, -1), InvalidParameter);
}

// --- derivatives -------------------------------------------------------------------------

// A random problem: random measured state, reference, previous input, multipliers and point.
struct RandomProblem {
  Ipopt::SmartPtr<detail::NmpcProblem> p;
  Eigen::VectorXd z, lambda;
};

RandomProblem random_problem(int n_trailers, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  NmpcParams params;
  params.horizon = 4;
  params.rk4_substeps = 2;
  params.q_joint = 0.7;
  params.terminal_weight = 3;
  params.r_domega = 0.4;
  params.r_dv = 0.9;
  RandomProblem r;
  r.p = new detail::NmpcProblem(vehicle(n_trailers, 10, 1.2), params);
  detail::NmpcProblem& p = *r.p;
  const int n = p.state_size();
  p.data.h[0] = 0.03;  // the first interval differs from the others (0.1)
  for (int i = 0; i < n; ++i) p.data.x0[i] = 0.5 * U(rng);
  p.data.ref_state = Eigen::MatrixXd::NullaryExpr(n, params.horizon + 1, [&] { return U(rng); });
  p.data.ref_input = Eigen::MatrixXd::NullaryExpr(2, params.horizon, [&] { return U(rng); });
  p.data.u_prev = {U(rng), U(rng)};
  r.z = Eigen::VectorXd::NullaryExpr(p.variable_count(), [&] { return U(rng); });
  // Orientation errors of any size, also beyond pi (the cost's wrapping).
  for (int k = 1; k <= params.horizon; ++k) r.z[p.state_index(k) + n_trailers] = 4 * U(rng);
  r.lambda = Eigen::VectorXd::NullaryExpr(p.constraint_count(), [&] { return U(rng); });
  return r;
}

// Central differences: error O(h^2 f''') ~ 1e-10 for h = 1e-5 and smooth terms of size 1; the
// tolerance 1e-6 (relative to max(1, |value|)) leaves room for rounding (eps / h ~ 1e-11 x f).
constexpr double kFdStep = 1e-5;
constexpr double kFdTolerance = 1e-6;

void expect_close(double exact, double fd, const char* what, int i, int j, unsigned seed) {
  EXPECT_NEAR(exact, fd, kFdTolerance * std::max(1.0, std::abs(fd)))
      << what << " (" << i << ", " << j << "), seed " << seed;
}

class NmpcDerivatives : public ::testing::TestWithParam<int> {};

TEST_P(NmpcDerivatives, GradientJacobianAndHessianMatchCentralDifferences) {
  const int N = GetParam();
  for (unsigned seed : {11u, 12u, 13u}) {
    SCOPED_TRACE("seed " + std::to_string(seed) + ", N = " + std::to_string(N));
    RandomProblem r = random_problem(N, seed);
    detail::NmpcProblem& p = *r.p;
    const int nz = p.variable_count(), m = p.constraint_count();
    Eigen::VectorXd grad(nz), g(m);
    p.objective_gradient(r.z.data(), grad.data());
    std::vector<double> jac(p.jacobian_nonzeros());
    p.constraint_jacobian(r.z.data(), jac.data());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, nz);
    for (int e = 0; e < p.jacobian_nonzeros(); ++e)
      J(p.jacobian_rows()[e], p.jacobian_cols()[e]) += jac[e];
    // The Lagrangian's gradient, sigma_f grad f + J^T lambda, as a function of z.
    const double obj_factor = 0.8;
    auto lagrangian_gradient = [&](const Eigen::VectorXd& z) {
      Eigen::VectorXd gf(nz);
      p.objective_gradient(z.data(), gf.data());
      std::vector<double> v(p.jacobian_nonzeros());
      p.constraint_jacobian(z.data(), v.data());
      Eigen::VectorXd out = obj_factor * gf;
      for (int e = 0; e < p.jacobian_nonzeros(); ++e)
        out[p.jacobian_cols()[e]] += r.lambda[p.jacobian_rows()[e]] * v[e];
      return out;
    };
    std::vector<double> hess(p.hessian_nonzeros());
    p.lagrangian_hessian(r.z.data(), obj_factor, r.lambda.data(), hess.data());
    Eigen::MatrixXd Hm = Eigen::MatrixXd::Zero(nz, nz);
    for (int e = 0; e < p.hessian_nonzeros(); ++e) {
      const int a = p.hessian_rows()[e], b = p.hessian_cols()[e];
      ASSERT_GE(a, b) << "lower triangle only";
      Hm(a, b) += hess[e];
      if (a != b) Hm(b, a) += hess[e];
    }
    for (int j = 0; j < nz; ++j) {
      Eigen::VectorXd zp = r.z, zm = r.z;
      zp[j] += kFdStep;
      zm[j] -= kFdStep;
      expect_close(grad[j], (p.objective(zp.data()) - p.objective(zm.data())) / (2 * kFdStep),
                   "gradient", j, 0, seed);
      Eigen::VectorXd gp(m), gm(m);
      p.constraints(zp.data(), gp.data());
      p.constraints(zm.data(), gm.data());
      const Eigen::VectorXd dg = (gp - gm) / (2 * kFdStep);
      for (int i = 0; i < m; ++i) expect_close(J(i, j), dg[i], "jacobian", i, j, seed);
      const Eigen::VectorXd dl =
          (lagrangian_gradient(zp) - lagrangian_gradient(zm)) / (2 * kFdStep);
      for (int i = 0; i < nz; ++i) expect_close(Hm(i, j), dl[i], "hessian", i, j, seed);
    }
    // The check has teeth: the blocks are not all zero.
    EXPECT_GT(J.cwiseAbs().maxCoeff(), 0.5);
    EXPECT_GT(Hm.cwiseAbs().maxCoeff(), 0.1);
  }
}

// N = 12 has N + 5 > kMaxStackDerivatives derivatives: the heap-held AutoDiff path.
INSTANTIATE_TEST_SUITE_P(OneThreeAndTwelveTrailers, NmpcDerivatives, ::testing::Values(1, 3, 12));

// --- closed loops ------------------------------------------------------------------------

constexpr double kPeriod = 0.1;  // the control period of the closed-loop tests [s]

// A horizon of 4 s in intervals of 0.2 s: twice the control period, so the first interval
// (0.1 s, one period) differs from the others. Several times L_i / |v| at 0.1 m/s, as a
// trailer's joint needs to settle (a shorter horizon exploits the off-axle hitch's initial
// wrong-way turn and stalls).
NmpcParams short_horizon() {
  NmpcParams p;
  p.horizon = 20;
  p.step = 0.2;
  return p;
}

TEST(NmpcTracking, FollowsALineForwardWithSmallError) {
  // A line along +x at 0.1 m/s, forward; the trailer starts 0.05 m to its left.
  LineTrajectory<double> line;
  line.speed = 0.1;
  const TimedReference ref(Reference<double>{line}, 1);
  NmpcController c(vehicle(1, 10), short_horizon(), ref, kPeriod, 0.1, 0.02);
  Plant plant{vehicle(1, 10), Eigen::VectorXd::Zero(4)};
  plant.q[3] = 0.05;
  double last_error = 0;
  for (int k = 0; k < 100; ++k) {
    const NmpcStep s = step(c, k * kPeriod, plant);
    ASSERT_TRUE(s.solver.status == SolverStatus::solved ||
                s.solver.status == SolverStatus::acceptable)
        << "instant " << k << ": " << to_string(s.solver.status);
    plant.advance(s.control.command, kPeriod);
    last_error = std::hypot(s.control.error[1], s.control.error[2]);
  }
  // After 10 s the lateral offset of 0.05 m is gone to below 5 mm.
  EXPECT_LT(last_error, 0.005);
}

TEST(NmpcTracking, ExactAndLimitedMemoryHessiansReachTheSameSolution) {
  // The same NLP solved to tol 1e-6 both ways: the first commands agree to 1e-4.
  LineTrajectory<double> line;
  line.speed = 0.1;
  const TimedReference ref(Reference<double>{line}, 1);
  Velocity<double> first[2];
  int iterations[2];
  for (int h = 0; h < 2; ++h) {
    NmpcParams params = short_horizon();
    params.hessian = h == 0 ? NmpcHessian::exact : NmpcHessian::limited_memory;
    params.max_iterations = 500;
    NmpcController c(vehicle(2, 10), params, ref, kPeriod, 0.1, 0.02);
    Plant plant{vehicle(2, 10), Eigen::VectorXd::Zero(5)};
    plant.q[4] = 0.05;
    const NmpcStep s = step(c, 0, plant);
    ASSERT_EQ(s.solver.status, SolverStatus::solved) << h;
    first[h] = s.control.command;
    iterations[h] = s.solver.iterations;
  }
  std::printf("cold-start iterations: exact %d, limited-memory %d\n", iterations[0], iterations[1]);
  EXPECT_NEAR(first[0][0], first[1][0], 1e-4);
  EXPECT_NEAR(first[0][1], first[1][1], 1e-4);
}

TEST(NmpcTracking, FollowsACircleBackwardWithTwoTrailers) {
  // Backward along a circle of radius 0.8 m at 0.04 m/s, N = 2 (offsets of both signs).
  CircleTrajectory<double> circle;
  circle.radius = 0.8;
  circle.omega = 0.05;
  const TimedReference ref(Reference<double>{circle}, -1);
  NmpcParams params = short_horizon();
  params.q_joint = 1;
  NmpcController c(vehicle(2, 10), params, ref, kPeriod, 0.1, 0.02);
  // Start on the reference, 2 cm off, with beta = 0 (the steady turn's beta is a few degrees).
  const ReferenceSample<double> r0 = ref.sample(0);
  Plant plant{vehicle(2, 10), Eigen::VectorXd::Zero(5)};
  plant.q.tail(3) << r0.posture.theta, r0.posture.x, r0.posture.y + 0.02;
  double max_late = 0, max_beta = 0;
  for (int k = 0; k < 80; ++k) {
    const NmpcStep s = step(c, k * kPeriod, plant);
    plant.advance(s.control.command, kPeriod);
    max_beta = std::max(max_beta, plant.beta().cwiseAbs().maxCoeff());
    if (k >= 60) max_late = std::max(max_late, std::hypot(s.control.error[1], s.control.error[2]));
  }
  // Backward, the chain is open-loop unstable (it jackknifes within seconds at beta != 0): over
  // 6-8 s the error stays below the 2 cm it started with, the joints within 0.2 rad of the
  // steady turn's.
  const SteadyTurn<double, kDynamic> turn =
      steady_turn(vehicle(2), 1 / circle.radius, -1.0, Constants<double>::infinity());
  ASSERT_TRUE(turn.feasible);
  EXPECT_LT(max_late, 0.015);
  EXPECT_LT(max_beta, turn.beta.cwiseAbs().maxCoeff() + 0.2);
}

TEST(NmpcSetPoint, ParksBackwardWithinPrecision) {
  // N = 1 parked 0.8 m behind and 0.1 m to the side of its start, same heading: backward
  // parking. Eq. 43 with w = 0.1, delta = 0.02 m. (At 0.4 m behind the unconstrained NMPC
  // "parked" by folding the trailer to |beta| = 1.92 rad; the jackknife constraint, on by
  // default, now keeps it from that and from that goal.)
  const TimedReference ref(SetPoint<double>{{0.0, -0.8, 0.1}}, 1);
  NmpcParams params = short_horizon();
  params.horizon = 20;
  params.q_orientation = 0.5;
  params.terminal_weight = 20;
  NmpcController c(vehicle(1, 10), params, ref, kPeriod, 0.1, 0.02);
  Plant plant{vehicle(1, 10), Eigen::VectorXd::Zero(4)};
  bool reached = false;
  double max_beta = 0;
  int k = 0;
  for (; k < 400 && !reached; ++k) {
    const NmpcStep s = step(c, k * kPeriod, plant);
    reached = s.control.status == ControlStatus::goal_reached;
    if (reached) {
      EXPECT_EQ(s.control.command, Velocity<double>::Zero());
    }
    plant.advance(s.control.command, kPeriod);
    max_beta = std::max(max_beta, std::abs(plant.q[0]));
  }
  EXPECT_TRUE(reached) << "after " << k * kPeriod << " s: y " << plant.q[3];
  // It got there backwards: the trailer moved to -x while keeping its heading near 0, and
  // without folding.
  EXPECT_LT(plant.q[2], -0.75);
  EXPECT_LE(max_beta, params.jackknife_limit + 0.01);
}

// --- constraints -------------------------------------------------------------------------

TEST(NmpcConstraints, JointLimitHoldsWhereTheUnconstrainedOptimumBreaksIt) {
  // A forward circle of radius 0.25 m: the steady turn (steady_turn) needs |beta| ~ 0.9 rad for
  // N = 1. Limit 0.6 rad: the unconstrained controller drives beta past it, the constrained one
  // keeps |beta| <= 0.6 - margin at every node of every plan, and the plant within the limit.
  CircleTrajectory<double> circle;
  circle.radius = 0.25;
  circle.omega = 0.3;
  const TimedReference ref(Reference<double>{circle}, 1);
  const double limit = 0.6;
  const SteadyTurn<double, kDynamic> turn =
      steady_turn(vehicle(1), 1 / circle.radius, 1.0, Constants<double>::infinity());
  ASSERT_TRUE(turn.feasible);
  ASSERT_GT(std::abs(turn.beta[0]), limit + 0.2);
  NmpcParams params = short_horizon();
  params.q_joint = 1;
  double max_free = 0, max_limited = 0, max_plan = 0;
  for (bool limited : {false, true}) {
    const Vehicle<double> v = vehicle(1, 10, limited ? limit : Constants<double>::infinity());
    NmpcController c(v, params, ref, kPeriod, 0.1, 0.02);
    const ReferenceSample<double> r0 = ref.sample(0);
    Plant plant{v, Eigen::VectorXd::Zero(4)};
    plant.q.tail(3) << r0.posture.theta, r0.posture.x, r0.posture.y;
    for (int k = 0; k < 40; ++k) {
      const NmpcStep s = step(c, k * kPeriod, plant);
      plant.advance(s.control.command, kPeriod);
      double& m = limited ? max_limited : max_free;
      m = std::max(m, std::abs(plant.q[0]));
      if (limited)
        max_plan =
            std::max(max_plan, c.plan_states().row(0).tail(params.horizon).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(max_free, limit + 0.1);
  EXPECT_LE(max_plan, limit - params.joint_limit_margin + 1e-6);
  EXPECT_LE(max_limited, limit);
}

TEST(NmpcConstraints, WheelLimitHoldsInEveryPlanAndCommand) {
  // A line run at 0.25 m/s: v_0 = r omega_w,max needs omega_w,max >= 8.5 rad/s; the limit 6 rad/s
  // caps the wheels and the controller rides the limit (some wheel within 1 % of it).
  LineTrajectory<double> line;
  line.speed = 0.25;
  const TimedReference ref(Reference<double>{line}, 1);
  const double limit = 6;
  NmpcController c(vehicle(2, limit), short_horizon(), ref, kPeriod, 0.1, 0.02);
  Plant plant{vehicle(2, limit), Eigen::VectorXd::Zero(5)};
  plant.q[4] = 0.05;
  double max_plan = 0, max_cmd = 0;
  const TractorParams<double>& t = c.model().tractor();
  for (int k = 0; k < 30; ++k) {
    const NmpcStep s = step(c, k * kPeriod, plant);
    for (int j = 0; j < c.plan_inputs().cols(); ++j) {
      const WheelSpeeds<double> w = wheel_speeds(t, Velocity<double>(c.plan_inputs().col(j)));
      max_plan = std::max({max_plan, std::abs(w.right), std::abs(w.left)});
    }
    max_cmd =
        std::max({max_cmd, std::abs(s.control.wheels.right), std::abs(s.control.wheels.left)});
    const WheelSpeeds<double> w = wheel_speeds(t, s.control.command);
    EXPECT_LE(std::max(std::abs(w.right), std::abs(w.left)), limit);
    plant.advance(s.control.command, kPeriod);
  }
  EXPECT_LE(max_plan, limit * (1 + 1e-6));
  EXPECT_GT(max_cmd, 0.99 * limit);
}

// --- solver behaviour --------------------------------------------------------------------

TEST(NmpcSolver, WarmStartReducesIterations) {
  // The same closed loop three ways (N = 1, backward eight); iterations summed over instants
  // 1..14 (instant 0 is a cold start in all three).
  LissajousTrajectory<double> eight;
  const TimedReference ref(Reference<double>{eight}, -1);
  int total[3] = {0, 0, 0};
  for (int mode = 0; mode < 3; ++mode) {
    NmpcController c(vehicle(1, 10), short_horizon(), ref, kPeriod, 0.1, 0.02);
    c.set_warm_start(mode >= 1, mode == 2);
    const ReferenceSample<double> r0 = ref.sample(0);
    Plant plant{vehicle(1, 10), Eigen::VectorXd::Zero(4)};
    plant.q.tail(3) << r0.posture.theta, r0.posture.x + 0.03, r0.posture.y;
    for (int k = 0; k < 15; ++k) {
      const NmpcStep s = step(c, k * kPeriod, plant);
      if (k > 0) total[mode] += s.solver.iterations;
      plant.advance(s.control.command, kPeriod);
    }
  }
  std::printf("iterations over 14 solves: cold %d, primal %d, primal+duals %d\n", total[0],
              total[1], total[2]);
  EXPECT_LT(total[1], total[0]);
  EXPECT_LT(total[2], total[1]);
}

TEST(NmpcSolver, FallbackGivesABoundedCommandAndTheRightStatus) {
  LineTrajectory<double> line;
  line.speed = 0.1;
  const TimedReference ref(Reference<double>{line}, 1);
  const double wheel_limit = 5;
  const TractorParams<double> t = vehicle(1, wheel_limit).tractor();
  auto within = [&](const NmpcStep& s) {
    const WheelSpeeds<double> w = wheel_speeds(t, s.control.command);
    return s.control.command.allFinite() && std::abs(w.right) <= wheel_limit &&
           std::abs(w.left) <= wheel_limit;
  };
  {
    // One iteration from the cold start leaves an iterate that breaks the continuity
    // constraints beyond Ipopt's constr_viol_tol: not applied, and with no plan yet u_0 = 0.
    NmpcParams params = short_horizon();
    params.max_iterations = 1;
    NmpcController c(vehicle(1, wheel_limit), params, ref, kPeriod, 0.1, 0.02);
    Plant plant{vehicle(1, wheel_limit), Eigen::VectorXd::Zero(4)};
    plant.q[3] = 0.2;
    const NmpcStep s = step(c, 0, plant);
    EXPECT_EQ(s.solver.status, SolverStatus::fallback_zero);
    EXPECT_EQ(s.solver.iterations, 1);
    EXPECT_EQ(s.control.command, Velocity<double>::Zero());
    EXPECT_TRUE(within(s));
  }
  const Vehicle<double> v = vehicle(1, wheel_limit, 0.3);
  {
    // An infeasible start: beta_1 = 0.9 rad, limit 0.3 - margin from node 1 on, and
    // |beta_1'| <= |omega_0| + |omega_1| cannot bring it back within one 0.1 s interval under
    // the wheel limit. No plan yet: u_0 = 0.
    NmpcController c(v, short_horizon(), ref, kPeriod, 0.1, 0.02);
    Plant plant{v, Eigen::VectorXd::Zero(4)};
    plant.q[0] = 0.9;
    const NmpcStep s = step(c, 0, plant);
    EXPECT_EQ(s.solver.status, SolverStatus::fallback_zero);
    EXPECT_EQ(s.control.command, Velocity<double>::Zero());
    EXPECT_TRUE(within(s));
  }
  {
    // A plan first; then the infeasible start: the previous plan's input at t is applied.
    NmpcController c(v, short_horizon(), ref, kPeriod, 0.1, 0.02);
    Plant plant{v, Eigen::VectorXd::Zero(4)};
    const NmpcStep first = step(c, 0, plant);
    ASSERT_EQ(first.solver.status, SolverStatus::solved);
    const Eigen::MatrixXd plan = c.plan_inputs();
    plant.advance(first.control.command, kPeriod);
    plant.q[0] = 0.9;
    const NmpcStep s = step(c, kPeriod, plant);
    EXPECT_EQ(s.solver.status, SolverStatus::fallback_shifted);
    // t = 0.1 s is the start of the old plan's interval 1 (interval 0 lasted one period).
    EXPECT_EQ(s.control.nominal, Velocity<double>(plan.col(1)));
    EXPECT_TRUE(within(s));
    // Past the old plan's horizon (0.1 + 19 x 0.2 = 3.9 s) the fallback is zero.
    const NmpcStep late = step(c, 4.0, plant);
    EXPECT_EQ(late.solver.status, SolverStatus::fallback_zero);
    EXPECT_EQ(late.control.command, Velocity<double>::Zero());
  }
}

TEST(NmpcSolver, NonFiniteInputGivesZeroAndInvalidInput) {
  NmpcController c(vehicle(2, 10), short_horizon(), TimedReference(SetPoint<double>{}, 1), kPeriod,
                   0.1, 0.02);
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(2);
  beta[1] = std::nan("");
  const NmpcStep s = c.step(0, {0, 0.3, 0}, beta);
  EXPECT_EQ(s.control.status, ControlStatus::invalid_input);
  EXPECT_EQ(s.solver.status, SolverStatus::fallback_zero);
  EXPECT_EQ(s.control.command, Velocity<double>::Zero());
  const NmpcStep wrong = c.step(0, {0, 0.3, 0}, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(wrong.control.status, ControlStatus::invalid_input);
}

TEST(NmpcSolver, HoldsThePlanBetweenSolves) {
  // solve_every = 3 with T = 0.05 s: the first interval lasts 0.15 s and its input is held.
  LineTrajectory<double> line;
  const TimedReference ref(Reference<double>{line}, 1);
  NmpcParams params = short_horizon();
  params.solve_every = 3;
  NmpcController c(vehicle(1, 10), params, ref, 0.05, 0.1, 0.02);
  Plant plant{vehicle(1, 10), Eigen::VectorXd::Zero(4)};
  plant.q[3] = 0.03;
  Velocity<double> solved_command = Velocity<double>::Zero();
  for (int k = 0; k < 9; ++k) {
    const NmpcStep s = step(c, k * 0.05, plant);
    if (k % 3 == 0) {
      EXPECT_EQ(s.solver.status, SolverStatus::solved) << k;
      solved_command = s.control.command;
    } else {
      EXPECT_EQ(s.solver.status, SolverStatus::held) << k;
      EXPECT_EQ(s.solver.iterations, 0);
      EXPECT_EQ(s.control.command, solved_command);
    }
    plant.advance(s.control.command, 0.05);
  }
}

TEST(NmpcSolver, IdenticalControllersGiveBitIdenticalCommands) {
  LissajousTrajectory<double> eight;
  const TimedReference ref(Reference<double>{eight}, -1);
  NmpcController a(vehicle(2, 10), short_horizon(), ref, kPeriod, 0.1, 0.02);
  NmpcController b(vehicle(2, 10), short_horizon(), ref, kPeriod, 0.1, 0.02);
  Plant plant{vehicle(2, 10), Eigen::VectorXd::Zero(5)};
  const ReferenceSample<double> r0 = ref.sample(0);
  plant.q.tail(3) << r0.posture.theta, r0.posture.x, r0.posture.y - 0.02;
  for (int k = 0; k < 10; ++k) {
    const NmpcStep sa = step(a, k * kPeriod, plant);
    const NmpcStep sb = step(b, k * kPeriod, plant);
    EXPECT_EQ(std::memcmp(sa.control.command.data(), sb.control.command.data(), 2 * sizeof(double)),
              0)
        << k;
    EXPECT_EQ(sa.solver.iterations, sb.solver.iterations);
    plant.advance(sa.control.command, kPeriod);
  }
}

}  // namespace
}  // namespace ntrailer

namespace ntrailer {
namespace {

// --- path goal ------------------------------------------------------------------------------

// A bay path like the study's n1-bay-path (forward along the aisle, a cusp, backward into a
// bay) for one trailer: the NMPC follows it without folding and, once the last segment has
// ended and the trailer is within delta of the goal (Eq. 43), reports goal_reached with u_0 = 0;
// the run wiring turns that into the path report's goal (what summary.json's path.goal_reached
// and the comparison's success read). Before the fix the stop rule held for set-points only, so
// a path ended at ||W e|| of 1e-4 still counted as "goal not reached".
TEST(NmpcPath, ReportsItsGoalReachedOnAPathItFinishes) {
  const Vehicle<double> v = test::e2a(1);
  const PathPlan<double> plan = test::cusp_plan(v);
  const TimedReference ref(plan, 1.0);
  constexpr double T = 0.05, kDelta = 0.02, kW = 0.0316227766016838;
  NmpcLoopController c(v, short_horizon(), ref, T, kW, kDelta);
  Plant plant{v, test::offset_start(ref, 1, 0, 0, 0)};
  const int steps = int(std::ceil((ref.end_time() + 10) / T));
  double max_beta = 0;
  bool goal = false, goal_status = false;
  double last_command = -1;
  for (int k = 0; k < steps; ++k) {
    const RunStep s = c.step(k * T, plant.last(), plant.beta());
    ASSERT_TRUE(s.path.has_value());
    goal = s.path->goal_reached;
    goal_status = s.control.status == ControlStatus::goal_reached;
    last_command = s.control.command.norm();
    plant.advance(s.control.command, T);
    max_beta = std::max(max_beta, plant.beta().cwiseAbs().maxCoeff());
  }
  const Posture<double> end = plan.segments.back().end;
  const Vec3<double> e = posture_error(end, plant.last());
  std::printf("path end at %.1f s; final ||W e|| %.3g, max |beta| %.3f rad\n", ref.end_time(),
              weighted_error_norm(e, kW), max_beta);
  EXPECT_LT(max_beta, 1.2);  // no fold (the study's folding angle is pi/2)
  EXPECT_TRUE(goal_status);
  EXPECT_TRUE(goal);
  EXPECT_EQ(last_command, 0.0);
  EXPECT_LE(weighted_error_norm(e, kW), kDelta);
}

}  // namespace
}  // namespace ntrailer

namespace ntrailer {
namespace {

// --- jackknife constraint ---------------------------------------------------------------

// Without joint limits, the jackknife constraint alone keeps |beta| <= jackknife_limit at every
// plan node: the circle of NmpcConstraints above needs |beta_r| > 0.8 rad; with the limit at
// 0.5 rad and no joint limit the plans stay within it, with it off (pi) they go beyond. The
// default keeps the constraint on.
TEST(NmpcConstraints, JackknifeLimitHoldsWithoutJointLimits) {
  EXPECT_LT(NmpcParams{}.jackknife_limit, Constants<double>::pi());
  CircleTrajectory<double> circle;
  circle.radius = 0.25;
  circle.omega = 0.3;
  const TimedReference ref(Reference<double>{circle}, 1);
  NmpcParams params = short_horizon();
  params.q_joint = 1;
  constexpr double kLimit = 0.5;
  double max_plan[2] = {0, 0}, max_plant[2] = {0, 0};
  for (int on : {0, 1}) {
    params.jackknife_limit = on ? kLimit : Constants<double>::pi();
    const Vehicle<double> v = vehicle(1, 10);
    NmpcController c(v, params, ref, kPeriod, 0.1, 0.02);
    const ReferenceSample<double> r0 = ref.sample(0);
    Plant plant{v, Eigen::VectorXd::Zero(4)};
    plant.q.tail(3) << r0.posture.theta, r0.posture.x, r0.posture.y;
    for (int k = 0; k < 40; ++k) {
      const NmpcStep s = step(c, k * kPeriod, plant);
      plant.advance(s.control.command, kPeriod);
      max_plant[on] = std::max(max_plant[on], std::abs(plant.q[0]));
      max_plan[on] =
          std::max(max_plan[on], c.plan_states().row(0).tail(params.horizon).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(max_plan[0], kLimit + 0.1);
  EXPECT_LE(max_plan[1], kLimit + 1e-6);
  EXPECT_LE(max_plant[1], kLimit + 0.01);
}

// --- terminal cost ----------------------------------------------------------------------

// On a moving reference (a straight line backward at 0.05 m/s, 2 trailers) the terminal cost is
// the stabilising solution of the discrete algebraic Riccati equation of the linearised RK4 map:
// P = Q + A^T P A - A^T P B (R + B^T P B)^-1 B^T P A with Q, R the stage weights of one
// interval; P is symmetric positive definite and couples the states (off-diagonal terms), which
// the old terminal cost (a multiple of the diagonal stage weights) could not.
TEST(NmpcTerminal, RiccatiCostSolvesTheDareOfTheLinearisedModel) {
  const Vehicle<double> v = vehicle(2, 10);
  NmpcParams p;
  p.q_joint = 0.5;
  const int n = 5;
  Eigen::VectorXd x_r(n);
  x_r << 0, 0, 0.3, 1.0, -0.5;  // straight joints, heading 0.3 rad
  const Velocity<double> u_r{0, -0.05};
  const Eigen::MatrixXd P = nmpc_terminal_cost(v, p, x_r, u_r);
  const DiscreteLinearization lin = linearize_rk4(v, x_r, u_r, p.step);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  Q.diagonal() << p.q_joint, p.q_joint, p.q_orientation, p.q_position, p.q_position;
  Q *= p.step;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2, 2);
  R.diagonal() << p.r_omega * p.step, p.r_v * p.step;
  const Eigen::MatrixXd& A = lin.A;
  const Eigen::MatrixXd& B = lin.B;
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  const Eigen::MatrixXd residual =
      Q + A.transpose() * P * A - A.transpose() * P * B * S.ldlt().solve(B.transpose() * P * A) - P;
  EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-6 * P.cwiseAbs().maxCoeff());
  EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-9 * P.cwiseAbs().maxCoeff());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), 0);
  Eigen::MatrixXd off = P;
  off.diagonal().setZero();
  EXPECT_GT(off.cwiseAbs().maxCoeff(), 1e-3 * P.diagonal().maxCoeff());
}

// The NLP's terminal term is d^T P d with d = x_H - x_r,H: with a random symmetric P the
// objective grows by exactly that over P = 0, and its derivatives still match central
// differences (the x_H block of the Hessian is dense).
TEST(NmpcTerminal, NlpTerminalTermAndItsDerivatives) {
  for (unsigned seed : {21u, 22u}) {
    RandomProblem r = random_problem(2, seed);
    detail::NmpcProblem& p = *r.p;
    const int n = p.state_size(), H = p.horizon();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return U(rng); });
    const double f0 = p.objective(r.z.data());
    p.data.terminal = M * M.transpose();
    const Eigen::VectorXd d = r.z.segment(p.state_index(H), n) - p.data.ref_state.col(H);
    EXPECT_NEAR(p.objective(r.z.data()) - f0, d.dot(p.data.terminal * d), 1e-9 * std::abs(f0))
        << "seed " << seed;
    const int nz = p.variable_count();
    Eigen::VectorXd grad(nz);
    p.objective_gradient(r.z.data(), grad.data());
    std::vector<double> hess(p.hessian_nonzeros());
    const Eigen::VectorXd zero_lambda = Eigen::VectorXd::Zero(p.constraint_count());
    p.lagrangian_hessian(r.z.data(), 1.0, zero_lambda.data(), hess.data());
    Eigen::MatrixXd Hm = Eigen::MatrixXd::Zero(nz, nz);
    for (int e = 0; e < p.hessian_nonzeros(); ++e) {
      const int a = p.hessian_rows()[e], b = p.hessian_cols()[e];
      Hm(a, b) += hess[e];
      if (a != b) Hm(b, a) += hess[e];
    }
    for (int j = 0; j < nz; ++j) {
      Eigen::VectorXd zp = r.z, zm = r.z;
      zp[j] += kFdStep;
      zm[j] -= kFdStep;
      expect_close(grad[j], (p.objective(zp.data()) - p.objective(zm.data())) / (2 * kFdStep),
                   "gradient", j, 0, seed);
      Eigen::VectorXd gp(nz), gm(nz);
      p.objective_gradient(zp.data(), gp.data());
      p.objective_gradient(zm.data(), gm.data());
      for (int i = 0; i < nz; ++i)
        expect_close(Hm(i, j), (gp[i] - gm[i]) / (2 * kFdStep), "hessian", i, j, seed);
    }
  }
}

// --- CPU budget ---------------------------------------------------------------------------

// The plausibility bounds, with their exact messages, through the constructor and the loader.
// N = 100 with horizon 500: nmpc_iteration_cpu_estimate = 1e-8 x 500 x 105^2 x 1 x 4 x 103 =
// 22.7 s per iteration, beyond the 1 s default budget; `step: 1e300` is no RK4 step.
TEST(NmpcBudget, ImplausibleSetupsAreRefusedWithTheirMessages) {
  NmpcParams big;
  big.horizon = 500;
  EXPECT_NEAR(nmpc_iteration_cpu_estimate(big, 100), 22.7115, 1e-4);
  const std::string big_message =
      "controller.nmpc.horizon: with 100 trailers needs about 23 s of CPU per Ipopt iteration, "
      "beyond controller.nmpc.max_cpu_time (1 s) (got 500)";
  EXPECT_EQ(message_for(big, vehicle(100)), big_message);
  NmpcParams far;
  far.step = 1e300;
  const std::string far_message =
      "controller.nmpc.step: must be at most rk4_substeps x 1 s (a longer RK4 step does not "
      "integrate Eq. 10) (got 1e+300)";
  EXPECT_EQ(message_for(far), far_message);
  // rk4_substeps splits the interval: 2 s in 2 substeps is fine, in 1 it is not.
  far.step = 2;
  far.rk4_substeps = 2;
  EXPECT_EQ(message_for(far), "");
  // A larger budget admits the large problem; the default setups are far inside it.
  big.max_cpu_time = 30;
  EXPECT_FALSE(check_nmpc_budget(big, 100).has_value());
  EXPECT_LT(nmpc_iteration_cpu_estimate(NmpcParams{}, 5), 1e-3);

  // The loader refuses the same with the same line.
  const std::string base =
      "vehicle:\n  tractor: {wheel_radius: 0.0293, wheel_base: 0.15}\n"
      "  trailers: [{length: 0.229, hitch_offset: 0.048}]\n"
      "controller:\n  type: nmpc\n  task: set_point\n  sigma: -1\n  k_a: 1.0\n  k_p: 2.0\n"
      "  eta: 0.8\n  epsilon: 0.01\n  w: 0.1\n  delta: 0.02\n  nmpc: {step: 1e300}\n"
      "reference:\n  set_point: {theta: 0.0, x: -0.7, y: 0.0}\n"
      "initial: {beta: [0.0], theta: 0.5, x: 0.3, y: 0.4}\n"
      "simulation: {duration: 1.0, control_period: 0.01, substeps: 10}\n";
  try {
    parse_scenario(base);
    ADD_FAILURE() << "accepted step 1e300";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), far_message);
  }
}

// A budget below what one solve needs: every solve stops at its first iteration check with
// over_budget set, its CPU time reported, and the command still bounded (the iterate when
// feasible, else a fallback).
TEST(NmpcBudget, SolvesStopAtTheBudget) {
  CircleTrajectory<double> circle;
  const TimedReference ref(Reference<double>{circle}, 1);
  NmpcParams params = short_horizon();
  params.max_cpu_time = 5e-4;  // plausible (estimate 1.2e-4 s) but below any real solve
  ASSERT_FALSE(check_nmpc_budget(params, 1).has_value());
  NmpcController c(vehicle(1, 10), params, ref, kPeriod, 0.1, 0.02);
  Plant plant{vehicle(1, 10), Eigen::VectorXd::Zero(4)};
  const ReferenceSample<double> r0 = ref.sample(0);
  plant.q.tail(3) << r0.posture.theta, r0.posture.x + 0.05, r0.posture.y;
  for (int k = 0; k < 5; ++k) {
    const NmpcStep s = step(c, k * kPeriod, plant);
    EXPECT_TRUE(s.solver.over_budget) << "instant " << k;
    EXPECT_TRUE(s.solver.status == SolverStatus::time_cap ||
                s.solver.status == SolverStatus::fallback_shifted ||
                s.solver.status == SolverStatus::fallback_zero)
        << to_string(s.solver.status);
    EXPECT_LE(s.solver.iterations, 2);
    EXPECT_GT(s.solver.cpu_time, 0);
    EXPECT_TRUE(s.control.command.allFinite());
    plant.advance(s.control.command, kPeriod);
  }
  // With the default budget the same solves converge and never stop at it.
  NmpcController d(vehicle(1, 10), short_horizon(), ref, kPeriod, 0.1, 0.02);
  const NmpcStep s = step(d, 0, plant);
  EXPECT_EQ(s.solver.status, SolverStatus::solved);
  EXPECT_FALSE(s.solver.over_budget);
}

// The run's figures: fallbacks, those at the budget, and the failure of a run whose every
// solve fell back (budget_exceeded when the budget stopped them all, else solver_failure).
TEST(NmpcBudget, RunSummaryNamesTheFailure) {
  SolverRunSummary s;
  EXPECT_EQ(s.failure(), nullptr);  // no solve at all
  s.status_counts[int(SolverStatus::held)] = 5;
  s.status_counts[int(SolverStatus::fallback_zero)] = 3;
  s.status_counts[int(SolverStatus::fallback_shifted)] = 2;
  EXPECT_EQ(s.solve_instants(), 5u);
  EXPECT_TRUE(s.all_fell_back());
  EXPECT_STREQ(s.failure(), "solver_failure");
  s.budget_fallbacks = 5;
  EXPECT_STREQ(s.failure(), "budget_exceeded");
  s.status_counts[int(SolverStatus::time_cap)] = 1;  // one capped iterate applied
  EXPECT_FALSE(s.all_fell_back());
  EXPECT_EQ(s.failure(), nullptr);
}

}  // namespace
}  // namespace ntrailer
