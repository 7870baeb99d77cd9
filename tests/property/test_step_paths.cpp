// The control step's and the closed loop's short cuts give the numbers of the general code they
// stand in for, bit for bit, on seeded random inputs (the seed is printed on failure):
// - the scaling of a u_0c known to be finite (detail::scale_finite_command, no second finiteness
//   check, s = max(|omega_R|, |omega_L|) / omega_w,max in one division) and scale_command's
//   general path (max{1, |omega_R| / omega_w,max, |omega_L| / omega_w,max});
// - the last trailer's velocity taken from the first RK4 stage of a period
//   (state_derivative_and_last_velocity) and propagate_from_tractor (Eq. 11), and an RK4 step
//   started from that stage and rk4_step;
// - the finiteness check by the plain sum of the inputs: finite inputs whose sum overflows are
//   still accepted, and every non-finite input is still refused.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace ntrailer;

constexpr std::uint64_t kSeed = 20261218;

template <typename Scalar>
bool same_bits(Scalar a, Scalar b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <typename Scalar>
::testing::AssertionResult same_scaled(const ScaledCommand<Scalar>& a,
                                       const ScaledCommand<Scalar>& b) {
  if (!(same_bits(a.command[0], b.command[0]) && same_bits(a.command[1], b.command[1])))
    return ::testing::AssertionFailure()
           << "command " << a.command.transpose() << " vs " << b.command.transpose();
  if (!(same_bits(a.wheels.right, b.wheels.right) && same_bits(a.wheels.left, b.wheels.left)))
    return ::testing::AssertionFailure() << "wheels differ";
  if (!same_bits(a.scale, b.scale))
    return ::testing::AssertionFailure() << "k_s " << a.scale << " vs " << b.scale;
  if (a.saturated != b.saturated || a.bounded != b.bounded)
    return ::testing::AssertionFailure() << "flags differ";
  return ::testing::AssertionSuccess();
}

// Derivation: for omega_R, omega_L finite and m = max(|omega_R|, |omega_L|) > omega_max > 0, the
// rounded m / omega_max is >= 1 and equals max(|omega_R| / omega_max, |omega_L| / omega_max)
// (rounding is monotone), so both paths divide u_0c by the same s and shrink the same command; for
// m <= omega_max both give u_0c itself, k_s = 1. Magnitudes from 1e-8 to 1e8 (and up to 1e300,
// where the wheel speeds overflow and the fast path hands over to the general one), limits from
// 1e-3 to 1e3, and no limit at all.
template <typename Scalar>
void check_scaling_paths(int cases) {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), mag(-8.0, 8.0), limit(-3.0, 3.0);
  int saturated = 0;
  for (int i = 0; i < cases; ++i) {
    const double max_wheel =
        i % 50 == 0 ? std::numeric_limits<double>::infinity() : std::pow(10.0, limit(rng));
    const TractorParams<Scalar> t{Scalar(0.0293 * std::exp(unit(rng))),
                                  Scalar(0.15 * std::exp(unit(rng))), Scalar(max_wheel)};
    const double huge = i % 97 == 0 ? 1e300 : 1.0;
    const Velocity<Scalar> u{Scalar(unit(rng) * std::pow(10.0, mag(rng)) * huge),
                             Scalar(unit(rng) * std::pow(10.0, mag(rng)))};
    if (!u.allFinite()) continue;  // 1e300 in float
    const ScaledCommand<Scalar> general = detail::scale_command_general(t, u, 0);
    ASSERT_TRUE(same_scaled(detail::scale_finite_command(t, u), general))
        << "seed " << kSeed << ", case " << i;
    ASSERT_TRUE(same_scaled(scale_command(t, u), general)) << "seed " << kSeed << ", case " << i;
    saturated += general.saturated;
  }
  // Both branches of the fast path were exercised.
  EXPECT_GT(saturated, cases / 10);
  EXPECT_LT(saturated, cases - cases / 10);
}

TEST(StepPaths, FiniteScalingIsTheGeneralPathBitForBitDouble) {
  check_scaling_paths<double>(100000);
}

TEST(StepPaths, FiniteScalingIsTheGeneralPathBitForBitFloat) {
  check_scaling_paths<float>(100000);
}

std::vector<TrailerParams<double>> random_trailers(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<TrailerParams<double>> trailers;
  for (int i = 0; i < n; ++i)
    trailers.push_back({0.229 * std::exp(0.5 * unit(rng)),
                        (unit(rng) > -0.8 ? 1.0 : -1.0) * 0.048 * std::exp(unit(rng))});
  return trailers;
}

TEST(StepPaths, LastTrailerVelocityFromTheFirstStageIsEq11BitForBit) {
  std::mt19937_64 rng(kSeed + 1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> count(1, 20);
  for (int i = 0; i < 10000; ++i) {
    const int n = count(rng);
    const Vehicle<double> v({0.0293, 0.15, 6.0}, random_trailers(rng, n));
    Eigen::VectorXd q(n + 3);
    for (int j = 0; j < n + 3; ++j) q[j] = 3 * unit(rng);
    const Velocity<double> u0{2 * unit(rng), unit(rng)};
    Eigen::VectorXd k1(n + 3), reference(n + 3);
    const Velocity<double> u_N = state_derivative_and_last_velocity(v, q, u0, k1);
    const Velocity<double> eq11 = propagate_from_tractor(v, q.head(n), u0);
    ASSERT_TRUE(same_bits(u_N[0], eq11[0]) && same_bits(u_N[1], eq11[1]))
        << "seed " << kSeed + 1 << ", case " << i;
    state_derivative(v, q, u0, reference);
    for (int j = 0; j < n + 3; ++j)
      ASSERT_TRUE(same_bits(k1[j], reference[j])) << "seed " << kSeed + 1 << ", case " << i;

    // An RK4 step from that stage is rk4_step.
    Rk4Workspace<double, kDynamic> work(n), work_ref(n);
    Eigen::VectorXd q_a = q, q_b = q;
    work.k1 = k1;
    rk4_step_from_first_stage(v, q_a, u0, 0.001, work);
    rk4_step(v, q_b, u0, 0.001, work_ref);
    for (int j = 0; j < n + 3; ++j)
      ASSERT_TRUE(same_bits(q_a[j], q_b[j])) << "seed " << kSeed + 1 << ", case " << i;
  }
}

// The loop reports, at every instant, Eq. 11 for the state and the command of that instant.
TEST(StepPaths, ClosedLoopSamplesCarryEq11OfTheirCommand) {
  std::mt19937_64 rng(kSeed + 2);
  const Vehicle<double, 3> v({0.0293, 0.15, 6.0}, random_trailers(rng, 3));
  ControllerParams<double> params;
  params.vfo.epsilon = 0.01;
  CascadedVfoController<double, 3> controller(v, params);
  SetPointSampler<double> reference(SetPoint<double>{{0.0, 0.0, -0.7}});
  StateVector<double, 3> q;
  q << 0.1, -0.2, 0.15, 0.5, 0.3, 0.4;
  long checked = 0, moving = 0;
  simulate_closed_loop(v, controller, reference, SimulationParams<double>{5.0, 0.01, 10}, q,
                       [&](const SimulationSample<double, 3>& s) {
                         const Velocity<double> eq11 =
                             propagate_from_tractor(v, s.q.head(3), s.control.command);
                         EXPECT_TRUE(same_bits(s.last_trailer_velocity[0], eq11[0]) &&
                                     same_bits(s.last_trailer_velocity[1], eq11[1]))
                             << "k = " << s.k;
                         ++checked;
                         moving += s.last_trailer_velocity[1] != 0;
                       });
  EXPECT_EQ(checked, 501);
  EXPECT_GT(moving, 100);
}

// Derivation: 1e308 + 1e308 overflows to +inf although both are finite, so the plain sum alone
// would refuse these inputs; the check then looks at each input. Tracking with the last trailer on
// its reference far out: e = 0, a finite command, status ok. One infinity or NaN among them is
// still invalid_input, whatever the other values (inf + finite = inf, inf - inf = NaN).
TEST(StepPaths, FiniteInputsWhoseSumOverflowsAreAccepted) {
  const Vehicle<double> v({0.0293, 0.15, 6.0}, std::vector<TrailerParams<double>>(2));
  ControllerParams<double> params;
  params.vfo.task = Task::tracking;
  params.vfo.epsilon = 0.01;
  CascadedVfoController<double> controller(v, params);
  const double big = 1e308;
  ReferenceSample<double> r;
  r.posture = {0.3, big, big};
  r.velocity = {-0.1, 0.05};
  Eigen::VectorXd beta(2);
  beta << 0.1, -0.1;
  const ControlOutput<double> out = controller.step(r, Posture<double>{0.3, big, big}, beta);
  EXPECT_EQ(out.status, ControlStatus::ok);
  EXPECT_TRUE(out.command.allFinite());
  EXPECT_NE(out.command[1], 0.0);

  const double inf = std::numeric_limits<double>::infinity();
  for (const double bad : {inf, -inf, std::numeric_limits<double>::quiet_NaN()}) {
    ReferenceSample<double> rb = r;
    rb.acceleration = {bad, 0.0};
    const ControlOutput<double> o = controller.step(rb, Posture<double>{0.3, big, -big}, beta);
    EXPECT_EQ(o.status, ControlStatus::invalid_input) << bad;
    EXPECT_EQ(o.command[0], 0.0);
    EXPECT_EQ(o.command[1], 0.0);
  }
  // Opposite infinities, whose sum is NaN, and one infinity next to huge finite values.
  Eigen::VectorXd beta_bad(2);
  beta_bad << inf, -inf;
  EXPECT_EQ(controller.step(r, Posture<double>{0.3, big, big}, beta_bad).status,
            ControlStatus::invalid_input);
  EXPECT_EQ(controller.step(r, Posture<double>{0.3, -big, inf}, beta).status,
            ControlStatus::invalid_input);
}

}  // namespace
