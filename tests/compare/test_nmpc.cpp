// The NMPC comparator (compare/nmpc.hpp): its parameter checks, its derivatives against central
// finite differences, its constraints (joint and wheel limits), closed-loop set-point and
// tracking behaviour, warm start, the fallback path and determinism.
#include <ntrailer/compare/nmpc.hpp>

#include "nmpc_problem.hpp"

#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>

#include <gtest/gtest.h>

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
  // N = 1 parked 0.4 m behind and 0.1 m to the side of its start, same heading: backward
  // parking. Eq. 43 with w = 0.1, delta = 0.02 m.
  const TimedReference ref(SetPoint<double>{{0.0, -0.4, 0.1}}, 1);
  NmpcParams params = short_horizon();
  params.horizon = 20;
  params.q_orientation = 0.5;
  params.terminal_weight = 20;
  NmpcController c(vehicle(1, 10), params, ref, kPeriod, 0.1, 0.02);
  Plant plant{vehicle(1, 10), Eigen::VectorXd::Zero(4)};
  bool reached = false;
  int k = 0;
  for (; k < 400 && !reached; ++k) {
    const NmpcStep s = step(c, k * kPeriod, plant);
    reached = s.control.status == ControlStatus::goal_reached;
    if (reached) {
      EXPECT_EQ(s.control.command, Velocity<double>::Zero());
    }
    plant.advance(s.control.command, kPeriod);
  }
  EXPECT_TRUE(reached) << "after " << k * kPeriod << " s: y " << plant.q[3];
  // It got there backwards: the trailer moved to -x while keeping its heading near 0.
  EXPECT_LT(plant.q[2], -0.35);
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
