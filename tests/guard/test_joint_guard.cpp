// The joint-limit guard and the pull-up recovery (joint_guard.hpp).
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/guard/joint_guard.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace {
using namespace ntrailer;

std::uint64_t seed() {
  const char* s = std::getenv("NTRAILER_SEED");
  return s ? std::strtoull(s, nullptr, 10) : 20261213ULL;
}

TEST(JointGuardFactor, QuadraticRootByHand) {
  // a k^2 + b k <= c with a = 1, b = 1, c = 0.75: roots of k^2 + k - 0.75 are 0.5 and -1.5.
  EXPECT_NEAR(detail::largest_admissible_factor(1.0, 1.0, 0.75), 0.5, 1e-15);
  // Linear (a = 0): k = c / b = 0.25.
  EXPECT_NEAR(detail::largest_admissible_factor(0.0, 2.0, 0.5), 0.25, 1e-15);
  // Moving away from the limit with room to spare: the whole command.
  EXPECT_EQ(detail::largest_admissible_factor(0.1, -1.0, 0.2), 1.0);
  // At the limit and moving further: nothing; moving back: as long as the net excursion <= 0.
  EXPECT_EQ(detail::largest_admissible_factor(0.1, 0.5, 0.0), 0.0);
  EXPECT_NEAR(detail::largest_admissible_factor(2.0, -1.0, 0.0), 0.5, 1e-15);
}

TEST(JointGuardFactor, NoLimitsNoScaling) {
  const Vehicle<double> v(TractorParams<double>{}, std::vector<TrailerParams<double>>(3));
  const JointGuardFactor<double> g =
      joint_guard_factor(v, Eigen::Vector3d(1.4, -1.4, 1.4), Velocity<double>(50, 5), 0.01);
  EXPECT_EQ(g.factor, 1.0);
  EXPECT_EQ(g.limiting_joint, -1);
}

TEST(JointGuardFactor, RateNearTheLimitByHand) {
  // One trailer, beta = 0.5, limit 0.5 + 0.001; tractor turning in place at omega_0 = 1:
  // beta' = omega_0 - omega_1 = 1 + (L_h/L) cos(0.5) = 1.1839 rad/s, so unscaled the joint would
  // move 0.0118 rad in 10 ms, far past the 0.001 of slack: k_g ~ 0.001 / 0.0118 < 0.1.
  const TrailerParams<double> t{0.229, 0.048, 0.501};
  const Vehicle<double> v(TractorParams<double>{}, std::vector<TrailerParams<double>>{t});
  const JointGuardFactor<double> g =
      joint_guard_factor(v, Eigen::VectorXd::Constant(1, 0.5), Velocity<double>(1, 0), 0.01);
  const double rate = 1 + 0.048 / 0.229 * std::cos(0.5);
  EXPECT_LT(g.factor, 0.001 / (rate * 0.01));
  EXPECT_GT(g.factor, 0.5 * 0.001 / (rate * 0.01));  // the curvature margin costs little here
  EXPECT_EQ(g.limiting_joint, 0);
}

// The guarantee, over seeded random vehicles, joint states inside the limits and arbitrary
// commands: holding k_g u for one period, no joint leaves its limit at any RK4 substep. A third
// of the cases take a random reserve r: then the bound is beta_i,max - r.
TEST(JointGuardProperty, BoundHoldsOverThePeriodForRandomStatesAndCommands) {
  const std::uint64_t s = seed();
  SCOPED_TRACE("seed " + std::to_string(s));
  std::mt19937_64 rng(s);
  std::uniform_real_distribution<double> U(-1, 1);
  const double T = 0.01;
  const int substeps = 20;
  int limited = 0;
  for (int k = 0; k < 5000; ++k) {
    const int n = 1 + k % 5;
    std::vector<TrailerParams<double>> t;
    for (int i = 0; i < n; ++i)
      t.push_back({0.25 + 0.2 * U(rng), (U(rng) < 0 ? -1 : 1) * (0.02 + 0.1 * std::abs(U(rng))),
                   0.3 + 0.9 * std::abs(U(rng))});
    const Vehicle<double> v(TractorParams<double>{0.03, 0.15, 10}, t);
    const double reserve = k % 3 ? 0.0 : 0.2 * v.joint_limits().minCoeff() * std::abs(U(rng));
    const Eigen::VectorXd bound = v.joint_limits().array() - reserve;
    StateVector<double, kDynamic> q(n + 3);
    // Half the states within 5 % of a bound, where the guard has work to do.
    for (int i = 0; i < n; ++i)
      q[i] = bound[i] * (k % 2 ? U(rng) : (U(rng) < 0 ? -1 : 1) * (1 - 0.05 * std::abs(U(rng))));
    q.tail(3) << U(rng), U(rng), U(rng);
    const Velocity<double> u(5 * U(rng), 0.5 * U(rng));
    const JointGuardFactor<double> g = joint_guard_factor(v, q.head(n), u, T, reserve);
    ASSERT_GE(g.factor, 0.0);
    ASSERT_LE(g.factor, 1.0);
    if (g.factor < 1) ++limited;
    Rk4Workspace<double, kDynamic> w(n);
    for (int j = 0; j < substeps; ++j) {
      rk4_step(v, q, Velocity<double>(g.factor * u), T / substeps, w);
      for (int i = 0; i < n; ++i)
        ASSERT_LE(std::abs(q[i]), bound[i])
            << "k " << k << " joint " << i << " reserve " << reserve;
    }
  }
  EXPECT_GT(limited, 1000);  // the property was exercised where it matters
}

// The skip of the guard far from the limits (joint_guard_inactive) never changes the command:
// over seeded random vehicles, states (far from, near and at random distances to the limits),
// commands up to 100 x E2A's and periods, wherever the cheap test says "inactive" the full
// guard gives k_g = 1 exactly and names no joint. Both scalar types, with and without reserve
// and with some joints unlimited.
template <typename Scalar>
void skip_never_changes_the_command(std::uint64_t s) {
  SCOPED_TRACE("seed " + std::to_string(s));
  std::mt19937_64 rng(s);
  std::uniform_real_distribution<double> U(-1, 1);
  int skipped = 0, limited = 0;
  for (int k = 0; k < 20000; ++k) {
    const int n = 1 + k % 7;
    std::vector<TrailerParams<Scalar>> t;
    for (int i = 0; i < n; ++i) {
      const double limit = k % 11 == 0 && i == 0 ? HUGE_VAL : 0.3 + 1.2 * std::abs(U(rng));
      t.push_back({Scalar(0.25 + 0.2 * U(rng)),
                   Scalar((U(rng) < 0 ? -1 : 1) * (0.02 + 0.1 * std::abs(U(rng)))), Scalar(limit)});
    }
    const Vehicle<Scalar> v(TractorParams<Scalar>{Scalar(0.03), Scalar(0.15), Scalar(10)}, t);
    Scalar smallest = Constants<Scalar>::infinity();
    for (int i = 0; i < n; ++i) smallest = std::min(smallest, v.joint_limits()[i]);
    const Scalar reserve = k % 3 ? Scalar(0) : Scalar(0.2 * std::abs(U(rng))) * smallest;
    JointVector<Scalar, kDynamic> beta(n);
    // A third far from the limits (the common case), a third within 5 % of them, a third anywhere.
    for (int i = 0; i < n; ++i) {
      const double lim = std::isfinite(double(v.joint_limits()[i])) ? v.joint_limits()[i] : 1.5;
      const double f = k % 3 == 0   ? 0.5 * U(rng)
                       : k % 3 == 1 ? (U(rng) < 0 ? -1 : 1) * (1 - 0.05 * std::abs(U(rng)))
                                    : U(rng);
      beta[i] = Scalar(f * (lim - double(reserve)));
    }
    const double mag = std::pow(10.0, 2 * U(rng));  // 0.01 to 100 x E2A's scale
    const Velocity<Scalar> u(Scalar(2 * mag * U(rng)), Scalar(0.2 * mag * U(rng)));
    const Scalar T = Scalar(0.001 + 0.05 * std::abs(U(rng)));
    const JointGuardFactor<Scalar> g = joint_guard_factor(v, beta, u, T, reserve);
    if (g.factor < 1) ++limited;
    if (!joint_guard_inactive(v, beta, u, T, reserve)) continue;
    ++skipped;
    ASSERT_EQ(g.factor, Scalar(1)) << "k " << k << ": skipped, but the guard scales";
    ASSERT_EQ(g.limiting_joint, -1) << "k " << k;
  }
  // Both sides exercised: the skip fires often, and the guard has work in many other cases.
  EXPECT_GT(skipped, 4000);
  EXPECT_GT(limited, 2000);
}

TEST(JointGuardSkip, InactiveNeverChangesTheCommandDouble) {
  skip_never_changes_the_command<double>(seed());
}

TEST(JointGuardSkip, InactiveNeverChangesTheCommandFloat) {
  skip_never_changes_the_command<float>(seed() + 1);
}

// Derivation by hand, one trailer L = 0.25, L_h = 0.05, beta_max = 1, T = 0.01, u = (1, 0.1):
// V' = 0.05 * 1 + 0.1 = 0.15, Om' = 0.6, B' = 1.6, num' = 0.05 * 1.6 + 1.6 * 0.1 = 0.24,
// D' = 0.96, a' + b' = 0.96e-4 / 2 + 0.016 = 0.016048. Inactive iff 2 * 0.016048 <= c, i.e.
// |beta| <= 1 - 1e-9 * 2 - 0.032096 = 0.967904 (to 1e-6).
TEST(JointGuardSkip, ThresholdByHand) {
  const Vehicle<double> v(TractorParams<double>{},
                          std::vector<TrailerParams<double>>{{0.25, 0.05, 1.0}});
  const Velocity<double> u(1, 0.1);
  EXPECT_TRUE(joint_guard_inactive(v, Eigen::VectorXd::Constant(1, 0.9679), u, 0.01));
  EXPECT_TRUE(joint_guard_inactive(v, Eigen::VectorXd::Constant(1, -0.9679), u, 0.01));
  EXPECT_FALSE(joint_guard_inactive(v, Eigen::VectorXd::Constant(1, 0.9680), u, 0.01));
  // A reserve of 0.1 moves the threshold by 0.1 (and the margin by 1e-10).
  EXPECT_FALSE(joint_guard_inactive(v, Eigen::VectorXd::Constant(1, 0.9), u, 0.01, 0.1));
  EXPECT_TRUE(joint_guard_inactive(v, Eigen::VectorXd::Constant(1, 0.867), u, 0.01, 0.1));
  EXPECT_FALSE(joint_guard_inactive(v, Eigen::VectorXd::Constant(1, NAN), u, 0.01));
}

TEST(JointGuardProperty, FloatBoundHolds) {
  std::mt19937_64 rng(seed());
  std::uniform_real_distribution<float> U(-1, 1);
  for (int k = 0; k < 2000; ++k) {
    const std::vector<TrailerParams<float>> t(3, {0.229f, 0.048f, 0.6f});
    const Vehicle<float> v(TractorParams<float>{}, t);
    StateVector<float, kDynamic> q(6);
    for (int i = 0; i < 3; ++i) q[i] = 0.6f * U(rng);
    q.tail(3).setZero();
    const Velocity<float> u(3 * U(rng), 0.3f * U(rng));
    const float f = joint_guard_factor(v, q.head(3), u, 0.01f).factor;
    Rk4Workspace<float, kDynamic> w(3);
    for (int j = 0; j < 10; ++j) {
      rk4_step(v, q, Velocity<float>(f * u), 0.001f, w);
      for (int i = 0; i < 3; ++i) ASSERT_LE(std::abs(q[i]), 0.6f) << k;
    }
  }
}

Scenario limited(const char* name, double limit, bool guard = true, bool recovery = true) {
  Scenario sc = load_scenario(name);
  for (auto& t : sc.trailers) t.joint_limit = limit;
  sc.joint_guard.guard = guard;
  sc.joint_guard.recovery = recovery;
  return sc;
}

// Closed loop, checked at every RK4 substep rather than only at control instants.
void expect_bound_in_closed_loop(const Scenario& sc) {
  const Vehicle<double> plant = sc.vehicle();
  JointLimitedController<double> c(sc.controller_model(), sc.controller, sc.joint_guard);
  ReferenceSampler<double> ref(sc.reference, sc.controller.vfo.sigma);
  StateVector<double, kDynamic> q = sc.initial_state();
  const int n = sc.trailer_count();
  Rk4Workspace<double, kDynamic> w(n);
  const double h = sc.simulation.control_period / sc.simulation.substeps;
  for (long k = 0; k < sc.simulation.periods(); ++k) {
    const ControlOutput<double> out =
        c.step(ref.sample(k * sc.simulation.control_period), {q[n], q[n + 1], q[n + 2]}, q.head(n));
    for (int s = 0; s < sc.simulation.substeps; ++s) {
      rk4_step(plant, q, out.command, h, w);
      for (int i = 0; i < n; ++i)
        ASSERT_LE(std::abs(q[i]), sc.trailers[i].joint_limit) << "t " << k * 0.01 << " joint " << i;
    }
  }
}

TEST(JointGuardClosedLoop, BoundHoldsAtEverySubstepFromRandomStarts) {
  const std::uint64_t s = seed();
  SCOPED_TRACE("seed " + std::to_string(s));
  std::mt19937_64 rng(s);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < 12; ++k) {
    Scenario sc = limited(k % 2 ? "e4" : "e2a", k % 3 ? 1.0 : 0.6);
    sc.simulation.duration = 20;
    sc.initial_posture.theta += 1.5 * U(rng);
    sc.initial_posture.x += 0.3 * U(rng);
    for (double& b : sc.initial_beta) b = 0.3 * U(rng);
    expect_bound_in_closed_loop(sc);
  }
}

TEST(JointGuardRecovery, BlockedParkingPullsUpAndCompletes) {
  // E2A with beta_max = 1 rad: the plain controller drives joint 1 to 1.54 rad; the guard stops
  // it at the limit within a second, the pull-up lines the chain up facing theta_a, and the
  // parking then completes within precision, with no violation.
  Scenario sc = limited("e2a", 1.0);
  sc.simulation.duration = 100;
  const RunResult r = run_scenario(sc);
  EXPECT_EQ(r.summary.joint_limit_violations, 0u);
  EXPECT_GE(r.summary.pull_ups, 1);
  EXPECT_TRUE(r.summary.converged);
  EXPECT_LE(r.summary.final_error_norm, sc.controller.delta);
  EXPECT_LE(r.summary.max_joint_limit_ratio, 1.0);
  // The log says which mode the controller was in.
  bool saw_pull_up = false, saw_resumed = false;
  for (GuardMode m : r.trajectory.mode) {
    saw_pull_up |= m == GuardMode::pull_up;
    saw_resumed |= m == GuardMode::resumed;
  }
  EXPECT_TRUE(saw_pull_up);
  EXPECT_TRUE(saw_resumed);
  // The pull-up drives forward: v_0 > 0 while in pull_up mode.
  const int v0 = r.trajectory.column("v_0");
  for (std::size_t i = 0; i < r.trajectory.rows(); ++i) {
    if (r.trajectory.mode[i] == GuardMode::pull_up) {
      ASSERT_GE(r.trajectory.at(i, v0), 0.0) << i;
    }
  }

  // Without the guard the same start violates the limit.
  const RunResult plain = run_scenario(limited("e2a", 1.0, false, false));
  EXPECT_GT(plain.summary.joint_limit_violations, 0u);
}

TEST(JointGuardRecovery, PullUpCurvatureHoldsTheSteadyJointsAtTheFraction) {
  // kappa_p is the tractor curvature of the steady forward turn whose largest |beta_i| is
  // pull_up_turn_fraction * min beta_i,max. Forward, the chain's joint dynamics are stable, so
  // holding u_0 = [kappa_p v, v] from a straight chain must settle there: the largest |beta_i|
  // approaches the fraction from below (to the bisection's 1e-4) and never passes it by more.
  for (const char* name : {"e2a", "e4"}) {
    for (const double fraction : {0.3, 0.5, 0.8}) {
      Scenario sc = limited(name, 0.6);
      const Vehicle<double> v = sc.vehicle();
      const double kappa = JointLimitedController<double>::pull_up_curvature(v, fraction);
      ASSERT_TRUE(std::isfinite(kappa) && kappa > 0);
      for (const double side : {1.0, -1.0}) {
        StateVector<double, kDynamic> q = StateVector<double, kDynamic>::Zero(6);
        Rk4Workspace<double, kDynamic> w(3);
        const Velocity<double> u(side * kappa * 0.1, 0.1);
        double peak = 0;
        for (int k = 0; k < 12000; ++k) {  // 60 s at 5 ms: many time constants L_i / v
          rk4_step(v, q, u, 0.005, w);
          peak = std::max(peak, q.head(3).cwiseAbs().maxCoeff());
        }
        const double settled = q.head(3).cwiseAbs().maxCoeff();
        EXPECT_NEAR(settled, fraction * 0.6, 2e-3 * fraction) << name << " " << side;
        EXPECT_LE(peak, fraction * 0.6 * (1 + 2e-3)) << name << " " << side;
      }
    }
  }
}

TEST(JointGuardRecovery, PredictiveReleaseParksFromRandomStarts) {
  // Seeded E2-like starts at beta_max = 0.6 rad: the guard alone deadlocks on most of them; with
  // the pull-up released by a rollout every one parks within precision, never beyond a limit.
  const std::uint64_t s = seed();
  SCOPED_TRACE("seed " + std::to_string(s));
  std::mt19937_64 rng(s);
  std::uniform_real_distribution<double> U(-1, 1);
  int guard_alone_parked = 0;
  for (int k = 0; k < 6; ++k) {
    Scenario sc = limited("e2a", 0.6);
    sc.simulation.duration = 100;
    sc.initial_posture = {3.14159 * U(rng), 0.3 + 0.6 * U(rng), 0.6 * U(rng)};
    for (double& b : sc.initial_beta) b = 0.15 * U(rng);
    const RunSummary r = run_scenario(sc).summary;
    EXPECT_EQ(r.joint_limit_violations, 0u) << k;
    EXPECT_TRUE(r.converged) << k;
    sc.joint_guard.recovery = false;
    guard_alone_parked += run_scenario(sc).summary.converged;
  }
  EXPECT_LE(guard_alone_parked, 2);
}

TEST(JointGuardRecovery, ResumedParkingFollowsTheRollout) {
  // The rollout runs the resumed controller on the model; with the model equal to the plant the
  // resumed parking does what the rollout found: it finishes without blocking again, so E2A
  // needs exactly one pull-up, released by the rollout (no timeout), at both limits.
  for (const double limit : {1.0, 0.6}) {
    Scenario sc = limited("e2a", limit);
    sc.simulation.duration = 100;
    const RunSummary r = run_scenario(sc).summary;
    EXPECT_TRUE(r.converged) << limit;
    EXPECT_EQ(r.pull_ups, 1) << limit;
    EXPECT_EQ(r.pull_up_timeouts, 0) << limit;
    EXPECT_EQ(r.joint_limit_violations, 0u) << limit;
    if (limit == 0.6) {
      // The geometric rule alone (no rollout) releases where the VFO blocks again: it times
      // out, pulls up a second time and does not park within the 100 s.
      sc.joint_guard.predictive_release = false;
      const RunSummary g = run_scenario(sc).summary;
      EXPECT_GT(g.pull_ups, 1);
      EXPECT_FALSE(g.converged);
    }
  }
}

TEST(JointGuardRecovery, TrackingWithAPreviewRejoinsTheTallEight) {
  // E4's eight stretched to a_y = 2 m needs |beta_i| <= 0.49 rad in steady turns. From a start
  // that blocks the guard at beta_max = 0.6 rad, the pull-up with a reference preview rejoins it
  // and tracks a whole period (62.8 s) within 1 cm, with no violation.
  Scenario sc = limited("e4", 0.6);
  std::get<LissajousTrajectory<double>>(sc.reference).ay = 2.0;
  sc.initial_posture = {2.6, 0.25, -0.2};
  sc.simulation.duration = 163;
  const RunSummary r = run_scenario(sc).summary;
  EXPECT_EQ(r.joint_limit_violations, 0u);
  EXPECT_GE(r.pull_ups, 1);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(*r.convergence_time, 163 - 62.9);
  sc.joint_guard.recovery = false;
  EXPECT_FALSE(run_scenario(sc).summary.converged);
}

TEST(JointGuardTestbed, ADriveLagNeedsTheReserveItDerives) {
  // E2A on the testbed (camera + PbE estimate, 14-bit encoders, 20 ms wheel-speed loops) with
  // |beta_i| <= 0.6 rad. The guard acts on the measured joints and assumes the command acts at
  // once; the drives keep turning for about their time constant tau after it drops, so the true
  // joints overshoot by up to about tau max|beta_i'| (docs/joint-guard.md: 0.065 rad bounds it
  // at full speed for this vehicle). Without a reserve they do pass the limit; with reserve
  // 0.06 rad they never do, and the parking still completes after one pull-up.
  Scenario sc = load_scenario(std::string(NTRAILER_SCENARIO_DIR) + "/testbed/e2a-testbed.yaml");
  for (auto& t : sc.trailers) t.joint_limit = 0.6;
  sc.simulation.duration = 100;
  ASSERT_TRUE(sc.testbed.any_enabled());
  const RunSummary bare = run_scenario(sc).summary;
  EXPECT_GT(bare.joint_limit_violations, 0u);
  EXPECT_LT(bare.max_joint_limit_ratio, 1.0 + 0.065 / 0.6);
  sc.joint_guard.reserve = 0.06;
  const RunSummary r = run_scenario(sc).summary;
  EXPECT_EQ(r.joint_limit_violations, 0u);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.pull_ups, 1);
}

TEST(JointGuardRecovery, GuardAloneDeadlocks) {
  const RunResult r = run_scenario(limited("e2a", 0.6, true, false));
  EXPECT_EQ(r.summary.joint_limit_violations, 0u);
  EXPECT_FALSE(r.summary.converged);
  EXPECT_GT(r.summary.guard_active_fraction, 0.9);
}

TEST(JointGuard, GuardKeepsTheCommandsDirection) {
  // k_g u_0 with k_g in [0, 1]: omega_0 / v_0 (the tractor's curvature) is unchanged.
  const Scenario sc = limited("e2a", 0.6, true, false);
  const RunResult r = run_scenario(sc);
  const int kg = r.trajectory.column("k_g"), w0 = r.trajectory.column("omega_0"),
            v0 = r.trajectory.column("v_0"), w0c = r.trajectory.column("omega_0c"),
            v0c = r.trajectory.column("v_0c");
  int checked = 0;
  for (std::size_t i = 0; i < r.trajectory.rows(); ++i) {
    const double k = r.trajectory.at(i, kg);
    ASSERT_GE(k, 0.0);
    ASSERT_LE(k, 1.0);
    const double cross = r.trajectory.at(i, w0) * r.trajectory.at(i, v0c) -
                         r.trajectory.at(i, v0) * r.trajectory.at(i, w0c);
    ASSERT_NEAR(cross, 0.0, 1e-12);
    checked += k > 0 && k < 1;
  }
  EXPECT_GT(checked, 0);
}

TEST(JointGuard, WithoutLimitsResultsEqualThePlainController) {
  // No joint_limit: the run takes the plain controller's path; the same scenario through a
  // JointLimitedController with guard and recovery off gives bit-identical commands.
  const Scenario sc = load_scenario("e4");
  ASSERT_FALSE(sc.has_joint_limits());
  const RunResult r = run_scenario(sc);
  EXPECT_EQ(r.trajectory.column("k_g"), -1);
  EXPECT_TRUE(r.trajectory.mode.empty());

  JointGuardParams<double> off;
  off.guard = off.recovery = false;
  CascadedVfoController<double> plain(sc.controller_model(), sc.controller);
  JointLimitedController<double> wrapped(sc.controller_model(), sc.controller, off);
  ReferenceSampler<double> ref(sc.reference, sc.controller.vfo.sigma);
  StateVector<double, kDynamic> q = sc.initial_state();
  const Vehicle<double> plant = sc.vehicle();
  Rk4Workspace<double, kDynamic> w(3);
  for (int k = 0; k < 2000; ++k) {
    const ReferenceSample<double> rs = ref.sample(k * 0.01);
    const Posture<double> p{q[3], q[4], q[5]};
    const ControlOutput<double> a = plain.step(rs, p, q.head(3)),
                                b = wrapped.step(rs, p, q.head(3));
    ASSERT_EQ(a.command, b.command) << k;
    for (int s = 0; s < 10; ++s) rk4_step(plant, q, a.command, 0.001, w);
  }
}

TEST(JointGuardScenario, LimitsAndGuardKeysAreValidated) {
  std::string text = find_builtin_scenario("e2a")->yaml;
  const std::string from = "- {length: 0.229, hitch_offset: 0.048}";
  std::string zero = text;
  zero.replace(zero.find(from), from.size(),
               "- {length: 0.229, hitch_offset: 0.048, joint_limit: 0}");
  EXPECT_THROW(
      {
        try {
          parse_scenario(zero, "s.yaml");
        } catch (const ScenarioError& e) {
          EXPECT_STREQ(
              e.what(),
              "vehicle.trailers[0].joint_limit: must be > 0 (or absent for no limit) (got 0)");
          throw;
        }
      },
      ScenarioError);
  std::string outside = text;
  outside.replace(outside.find(from), from.size(),
                  "- {length: 0.229, hitch_offset: 0.048, joint_limit: 0.5}");
  outside.replace(outside.find("beta: [0.0, 0.0, 0.0]"), 21, "beta: [0.7, 0.0, 0.0]");
  try {
    parse_scenario(outside, "s.yaml");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(
        e.what(),
        "initial.beta[0]: must lie within vehicle.trailers[0].joint_limit (0.5) (got 0.7)");
  }
  std::string guard = text;
  guard.replace(guard.find("  delta: 0.02\n"), 14,
                "  delta: 0.02\n  joint_guard: {release_fraction: 1.5}\n");
  try {
    parse_scenario(guard, "s.yaml");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "controller.joint_guard.release_fraction: must lie in (0, 1) (got 1.5)");
  }
  for (const auto& [key, message] : std::vector<std::pair<std::string, std::string>>{
           {"pull_up_turn_fraction: 1",
            "controller.joint_guard.pull_up_turn_fraction: must lie in (0, 1) (got 1)"},
           {"release_horizon: 0", "controller.joint_guard.release_horizon: must be > 0 (got 0)"},
           {"approach_offset: -0.1",
            "controller.joint_guard.approach_offset: must be > 0 (got -0.1)"},
           {"predictive_release: maybe",
            "controller.joint_guard.predictive_release: must be true or false (got maybe)"},
           {"reserve: 1",
            "controller.joint_guard.reserve: must be below every joint limit "
            "(vehicle.trailers[0].joint_limit = 1) (got 1)"}}) {
    std::string bad = text;  // every joint limited to 1 rad
    for (std::size_t at; (at = bad.find(from)) != std::string::npos;)
      bad.replace(at, from.size(), "- {length: 0.229, hitch_offset: 0.048, joint_limit: 1}");
    bad.replace(bad.find("  delta: 0.02\n"), 14, "  delta: 0.02\n  joint_guard: {" + key + "}\n");
    try {
      parse_scenario(bad, "s.yaml");
      ADD_FAILURE() << key;
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.what(), message);
    }
  }
}

}  // namespace
