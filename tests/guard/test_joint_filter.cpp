// The joint-limit filter (core/joint_filter.hpp) and the guard's law `filter` (joint_guard.hpp).
#include "../unit/allocation_counter.hpp"

#include <ntrailer/core/joint_filter.hpp>
#include <ntrailer/guard/joint_guard.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;

std::uint64_t seed() {
  const char* s = std::getenv("NTRAILER_SEED");
  return s ? std::strtoull(s, nullptr, 10) : 20261224ULL;
}

// The certificate on seeded states: over random vehicles (N = 1..5, both hitch signs, wheel
// limits), joint angles (half of them within 5 % of a bound) and commands within the wheel limits,
// the filtered command held over T keeps every |beta_i| <= beta_i,max - reserve at each of 20
// RK4 substeps, is within the wheel limits (Eq. 37), and its progress lies in [0, 1].
template <typename Scalar>
void filter_keeps_the_bound(std::uint64_t s, int draws) {
  std::mt19937_64 rng(s);
  std::uniform_real_distribution<double> U(-1, 1);
  const Scalar T = Scalar(0.01);
  const int substeps = 20;
  int active = 0, moving = 0;
  for (int k = 0; k < draws; ++k) {
    const int n = 1 + k % 5;
    std::vector<TrailerParams<Scalar>> t;
    for (int i = 0; i < n; ++i)
      t.push_back({Scalar(0.25 + 0.2 * U(rng)),
                   Scalar((U(rng) < 0 ? -1 : 1) * (0.02 + 0.1 * std::abs(U(rng)))),
                   Scalar(0.3 + 0.9 * std::abs(U(rng)))});
    const TractorParams<Scalar> tractor{Scalar(0.03), Scalar(0.15), Scalar(10)};
    const Vehicle<Scalar> v(tractor, t);
    const Scalar reserve =
        k % 3 ? Scalar(0) : Scalar(0.2 * std::abs(U(rng))) * v.joint_limits().minCoeff();
    const JointVector<Scalar, kDynamic> bound = v.joint_limits().array() - reserve;
    StateVector<Scalar, kDynamic> q(n + 3);
    for (int i = 0; i < n; ++i)
      q[i] =
          bound[i] * Scalar(k % 2 ? U(rng) : (U(rng) < 0 ? -1 : 1) * (1 - 0.05 * std::abs(U(rng))));
    q.tail(3) << Scalar(U(rng)), Scalar(U(rng)), Scalar(U(rng));
    const ScaledCommand<Scalar> c =
        scale_command(tractor, Velocity<Scalar>(Scalar(5 * U(rng)), Scalar(0.5 * U(rng))));
    JointFilter<Scalar> filter(n);
    const JointFilterParams<Scalar> p{Scalar(1 + 20 * std::abs(U(rng))), Scalar(0.05)};
    const FilteredCommand<Scalar> f = filter.filter(v, q.head(n), c.command, p, T, reserve);
    ASSERT_GE(f.progress, Scalar(0));
    ASSERT_LE(f.progress, Scalar(1));
    ASSERT_GE(f.factor, Scalar(0));
    ASSERT_LE(f.factor, Scalar(1));
    const WheelSpeeds<Scalar> w = wheel_speeds(tractor, f.command);
    ASSERT_LE(std::abs(w.right), tractor.max_wheel_speed) << k;
    ASSERT_LE(std::abs(w.left), tractor.max_wheel_speed) << k;
    if (f.active) ++active;
    if (f.active && f.progress > Scalar(0.5)) ++moving;
    Rk4Workspace<Scalar, kDynamic> work(n);
    for (int j = 0; j < substeps; ++j) {
      rk4_step(v, q, f.command, T / Scalar(substeps), work);
      for (int i = 0; i < n; ++i)
        ASSERT_LE(std::abs(q[i]), bound[i])
            << "k " << k << " joint " << i << " reserve " << reserve;
    }
  }
  EXPECT_GT(active, draws / 5);   // the property was exercised where it matters
  EXPECT_GT(moving, active / 4);  // and the filter kept much of the command there
}

TEST(JointFilterProperty, BoundHoldsOverThePeriodDouble) {
  const std::uint64_t s = seed();
  SCOPED_TRACE("seed " + std::to_string(s));
  filter_keeps_the_bound<double>(s, 5000);
}

TEST(JointFilterProperty, BoundHoldsOverThePeriodFloat) {
  const std::uint64_t s = seed() + 1;
  SCOPED_TRACE("seed " + std::to_string(s));
  filter_keeps_the_bound<float>(s, 2000);
}

// Far from every limit the filter returns the command bit for bit, inactive, progress 1.
TEST(JointFilter, FarFromTheLimitsTheCommandIsUnchanged) {
  const TractorParams<double> tractor{0.0293, 0.15, 6};
  const Vehicle<double> v(tractor, std::vector<TrailerParams<double>>(3, {0.229, 0.048, 1.0}));
  JointFilter<double> filter(3);
  const Velocity<double> u(0.3, -0.1);
  const FilteredCommand<double> f =
      filter.filter(v, Eigen::Vector3d(0.1, -0.05, 0.02), u, JointFilterParams<double>{}, 0.01);
  EXPECT_EQ(f.command, u);
  EXPECT_FALSE(f.active);
  EXPECT_EQ(f.progress, 1.0);
  EXPECT_EQ(f.factor, 1.0);
  EXPECT_EQ(f.limiting_joint, -1);
}

// One trailer backing at full speed with beta_1 at its limit and a command that folds it further:
// the guard's factor stops the vehicle, the filter turns it and keeps backing.
TEST(JointFilter, TurnsWhereTheGuardStops) {
  const TractorParams<double> tractor{0.0293, 0.15, 6};
  const Vehicle<double> v(tractor, std::vector<TrailerParams<double>>(1, {0.229, 0.048, 0.35}));
  const Eigen::Matrix<double, 1, 1> beta(0.3499);
  // Backward (v_0 < 0) with omega_0 = 0: beta_1' = -s v_0 / L_1 = 0.25 rad/s, towards the limit.
  const Velocity<double> u(0.0, -0.17);
  const JointGuardFactor<double> g = joint_guard_factor(v, beta, u, 0.01);
  EXPECT_LT(g.factor, 0.05);
  JointFilter<double> filter(1);
  const FilteredCommand<double> f = filter.filter(v, beta, u, JointFilterParams<double>{}, 0.01);
  EXPECT_TRUE(f.active);
  EXPECT_TRUE(f.feasible);
  EXPECT_EQ(f.factor, 1.0);       // the guard's bound had nothing left to cut
  EXPECT_LT(f.command[1], -0.1);  // still backing at more than half the speed
  EXPECT_GT(f.progress, 0.9);
  // ...and folding no faster than the barrier allows: beta_1' <= alpha (c - b) with
  // c = 0.35 - 0.3499 (the margin and the buffer b only tighten it), alpha = 4.
  Eigen::Matrix<double, 4, 1> q;
  q << beta[0], 0, 0, 0;
  EXPECT_LE(state_derivative(v, StateVector<double, 1>(q), f.command)[0], 4 * (0.35 - 0.3499));
}

Scenario filtered(const char* name, double limit) {
  Scenario sc = load_scenario(name);
  for (auto& t : sc.trailers) t.joint_limit = limit;
  sc.joint_guard.law = JointGuardLaw::filter;
  return sc;
}

// Closed loop from seeded starts, law filter with its recovery: no joint leaves its limit at any
// RK4 substep (not only at the logged instants), and the steps allocate nothing.
TEST(JointFilterClosedLoop, BoundHoldsAtEverySubstepAndStepsAllocateNothing) {
  const std::uint64_t s = seed();
  SCOPED_TRACE("seed " + std::to_string(s));
  std::mt19937_64 rng(s);
  std::uniform_real_distribution<double> U(-1, 1);
  int active = 0;
  for (int k = 0; k < 8; ++k) {
    Scenario sc = filtered(k % 2 ? "e4" : "e2a", k % 3 ? 1.0 : 0.6);
    sc.simulation.duration = 20;
    sc.initial_posture.theta += 1.5 * U(rng);
    sc.initial_posture.x += 0.3 * U(rng);
    for (double& b : sc.initial_beta) b = 0.3 * U(rng);
    const Vehicle<double> plant = sc.vehicle();
    JointLimitedController<double> c(sc.controller_model(), sc.controller, sc.joint_guard);
    ReferenceSampler<double> ref(sc.reference, sc.controller.vfo.sigma);
    c.set_reference_preview(ref);
    StateVector<double, kDynamic> q = sc.initial_state();
    const int n = sc.trailer_count();
    Rk4Workspace<double, kDynamic> w(n);
    const double h = sc.simulation.control_period / sc.simulation.substeps;
    for (long j = 0; j < sc.simulation.periods(); ++j) {
      const ReferenceSample<double> r = ref.sample(j * sc.simulation.control_period);
      ntrailer::testing::start_counting_allocations();
      const ControlOutput<double> out = c.step(r, {q[n], q[n + 1], q[n + 2]}, q.head(n));
      ASSERT_EQ(ntrailer::testing::stop_counting_allocations(), 0) << "k " << k << " t " << j;
      if (c.report().factor < 1) ++active;
      for (int m = 0; m < sc.simulation.substeps; ++m) {
        rk4_step(plant, q, out.command, h, w);
        for (int i = 0; i < n; ++i)
          ASSERT_LE(std::abs(q[i]), sc.trailers[i].joint_limit)
              << "k " << k << " t " << j * 0.01 << " joint " << i;
      }
    }
  }
  EXPECT_GT(active, 100);
}

// The run loop with the filter: every logged instant within the limits, zero violations counted.
TEST(JointFilterClosedLoop, ParkingWithTheFilterLogsNoViolation) {
  Scenario sc = filtered("e2a", 0.6);
  sc.simulation.duration = 60;
  const RunResult r = run_scenario(sc);
  EXPECT_EQ(r.summary.joint_limit_violations, 0u);
  for (int i = 0; i < sc.trailer_count(); ++i)
    for (const double b : r.trajectory.column_values("beta_" + std::to_string(i + 1)))
      ASSERT_LE(std::abs(b), 0.6);
  EXPECT_LE(r.summary.max_joint_limit_ratio, 1.0);
  EXPECT_TRUE(r.summary.converged);
}

std::string with_guard(const std::string& guard) {
  std::string text = find_builtin_scenario("e2a")->yaml;
  const std::string from = "- {length: 0.229, hitch_offset: 0.048}";
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at))
    text.replace(at, from.size(), "- {length: 0.229, hitch_offset: 0.048, joint_limit: 0.6}");
  const std::string stop = "  delta: 0.02\n";
  text.replace(text.find(stop), stop.size(), stop + "  joint_guard: " + guard + "\n");
  return text;
}

std::string refusal(const std::string& text) {
  try {
    parse_scenario(text, "s.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(JointFilterScenario, ModeKeyIsReadValidatedAndEchoedOnlyForTheFilter) {
  const Scenario scale = parse_scenario(with_guard("{reserve: 0.01}"), "s.yaml");
  EXPECT_EQ(scale.joint_guard.law, JointGuardLaw::scale);
  EXPECT_EQ(scenario_to_json(scale).find("\"mode\""), std::string::npos);
  EXPECT_EQ(scenario_to_json(scale).find("filter_rate"), std::string::npos);
  const Scenario filter = parse_scenario(
      with_guard("{mode: filter, filter_rate: 6, filter_turn_length: 0.1}"), "s.yaml");
  EXPECT_EQ(filter.joint_guard.law, JointGuardLaw::filter);
  EXPECT_EQ(filter.joint_guard.filter_rate, 6.0);
  EXPECT_EQ(filter.joint_guard.filter_turn_length, 0.1);
  EXPECT_NE(scenario_to_json(filter).find("\"mode\":\"filter\""), std::string::npos);
  const Scenario again = parse_scenario(scenario_to_yaml(filter), "again.yaml");
  EXPECT_EQ(again.joint_guard.law, JointGuardLaw::filter);
  EXPECT_EQ(again.joint_guard.filter_rate, 6.0);
  EXPECT_EQ(refusal(with_guard("{mode: filtr}")),
            "controller.joint_guard.mode: must be scale or filter; did you mean 'filter'? (got "
            "'filtr')");
  EXPECT_EQ(refusal(with_guard("{mode: filter, filter_rate: 0}")),
            "controller.joint_guard.filter_rate: must be > 0 (got 0)");
  EXPECT_EQ(refusal(with_guard("{mode: filter, filter_rate: 100}")),
            "controller.joint_guard.filter_rate: must be > 0 and below 1 / control_period (got "
            "100)");
}

}  // namespace
