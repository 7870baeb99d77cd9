// The control step cannot be broken: whatever it is fed, its command is finite, its wheel speeds
// satisfy |omega_R|, |omega_L| <= omega_w,max exactly in floating point, and a status says what
// happened. Unit cases for each known hazard, then a seeded random campaign over millions of
// states (the seed is printed on failure; NTRAILER_PROPERTY_SEED and NTRAILER_PROPERTY_STATES
// override it and the count).
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace ntrailer;

template <typename Scalar>
std::vector<TrailerParams<Scalar>> chain(int n, Scalar length, Scalar hitch_offset) {
  return std::vector<TrailerParams<Scalar>>(std::size_t(n),
                                            TrailerParams<Scalar>{length, hitch_offset});
}

template <typename Scalar>
ControllerParams<Scalar> tracking_params(Scalar sigma, Scalar epsilon) {
  ControllerParams<Scalar> p;
  p.vfo.task = Task::tracking;
  p.vfo.k_a = 2;
  p.vfo.k_p = 1;
  p.vfo.sigma = sigma;
  p.vfo.epsilon = epsilon;
  return p;
}

template <typename Scalar>
ReferenceSample<Scalar> moving_reference(Scalar theta, Scalar x, Scalar y, Scalar speed) {
  ReferenceSample<Scalar> r;
  r.posture = {theta, x, y};
  r.velocity = {speed * std::cos(theta), speed * std::sin(theta)};
  r.unicycle = {0, speed};
  return r;
}

// What every output must satisfy, for any input.
template <typename Scalar>
::testing::AssertionResult is_safe(const TractorParams<Scalar>& t, const ControlOutput<Scalar>& c) {
  using std::abs;
  if (!c.command.allFinite()) return ::testing::AssertionFailure() << "command not finite";
  if (!(std::isfinite(c.wheels.right) && std::isfinite(c.wheels.left)))
    return ::testing::AssertionFailure() << "wheels not finite";
  if (t.has_wheel_limit() &&
      !(abs(c.wheels.right) <= t.max_wheel_speed && abs(c.wheels.left) <= t.max_wheel_speed))
    return ::testing::AssertionFailure() << "wheel bound broken: " << c.wheels.right << ", "
                                         << c.wheels.left << " > " << t.max_wheel_speed;
  const WheelSpeeds<Scalar> w = wheel_speeds(t, c.command);
  if (!(w.right == c.wheels.right && w.left == c.wheels.left))
    return ::testing::AssertionFailure() << "wheels are not T^-1 of the command";
  if (c.status != ControlStatus::ok && !(c.command[0] == 0 && c.command[1] == 0))
    return ::testing::AssertionFailure() << to_string(c.status) << " with a non-zero command";
  if (!(c.scale >= 0 && c.scale <= 1)) return ::testing::AssertionFailure() << "k_s " << c.scale;
  return ::testing::AssertionSuccess();
}

// ---------------------------------------------------------------------------------------------
// Wheel bound in floating point.

// Derivation: s = |omega_R| / omega_max rounds, so |omega_R / s| can be omega_max + 1 ulp; and the
// wheel speeds recomputed from u_0c / s round again. Over random saturated commands the naive
// u_0c / s of Eq. 40 breaks the bound now and then; scale_command never does.
TEST(WheelBound, HoldsExactlyWhereNaiveDivisionExceedsIt) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> mag(-8.0, 8.0), unit(-1.0, 1.0), limit(-3.0, 3.0);
  int naive_violations = 0;
  for (int i = 0; i < 200000; ++i) {
    const TractorParams<double> t{0.0293 * std::exp(unit(rng)), 0.15 * std::exp(unit(rng)),
                                  std::pow(10.0, limit(rng))};
    const Velocity<double> u{unit(rng) * std::pow(10.0, mag(rng)),
                             unit(rng) * std::pow(10.0, mag(rng))};
    const WheelSpeeds<double> w = wheel_speeds(t, u);
    const double s = std::max(
        {1.0, std::abs(w.right) / t.max_wheel_speed, std::abs(w.left) / t.max_wheel_speed});
    const WheelSpeeds<double> naive = wheel_speeds(t, Velocity<double>(u / s));
    if (std::abs(naive.right) > t.max_wheel_speed || std::abs(naive.left) > t.max_wheel_speed)
      ++naive_violations;
    const ScaledCommand<double> sc = scale_command(t, u);
    ASSERT_TRUE(sc.bounded) << "case " << i;
    ASSERT_LE(std::abs(sc.wheels.right), t.max_wheel_speed) << "case " << i;
    ASSERT_LE(std::abs(sc.wheels.left), t.max_wheel_speed) << "case " << i;
    // Curvature kept (Eq. 40): the command is parallel to u_0c with the same sense.
    const double cross = sc.command[0] * u[1] - sc.command[1] * u[0];
    ASSERT_LE(std::abs(cross), 1e-12 * sc.command.norm() * u.norm()) << "case " << i;
    ASSERT_GE(sc.command.dot(u), 0.0) << "case " << i;
    // Never more than a few ulps below the exact Eq. 40 value.
    ASSERT_NEAR(sc.scale, 1.0 / s, 1e-14 / s) << "case " << i;
  }
  EXPECT_GT(naive_violations, 0) << "the hazard this test guards against no longer shows up";
  RecordProperty("naive_violations", naive_violations);
}

TEST(WheelBound, HugeNominalIsScaledWithoutOverflow) {
  const TractorParams<double> t{0.0293, 0.15, 6.0};
  for (double big : {1e200, 1e300, std::numeric_limits<double>::max()}) {
    const ScaledCommand<double> sc = scale_command(t, Velocity<double>{big, -big / 3});
    ASSERT_TRUE(sc.bounded) << big;
    EXPECT_TRUE(sc.saturated);
    EXPECT_LE(std::max(std::abs(sc.wheels.right), std::abs(sc.wheels.left)), 6.0);
    // One wheel at the limit (to rounding): the command is as large as the limit allows.
    EXPECT_NEAR(std::max(std::abs(sc.wheels.right), std::abs(sc.wheels.left)), 6.0, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Chains that overflow, offsets that are tiny.

// Derivation: with beta = 0, J_i^-1 = diag(-L/L_h, 1), so omega_0 = (-L/L_h)^N phi_omega.
// N = 500 and L/L_h = 5 give 5^500 ~ 1e349 > DBL_MAX: the plain product is inf, the
// normalised one keeps the direction and Eq. 40 drives at the wheel limit.
TEST(OverflowingChain, FiveHundredTrailersGetTheSaturatedEq40Command) {
  const int n = 500;
  const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(n, 0.24, 0.048));
  CascadedVfoController<double> c(v, tracking_params(-1.0, 0.0));
  Eigen::VectorXd beta = Eigen::VectorXd::Constant(n, 0.01);
  const ControlOutput<double> out =
      c.step(moving_reference(0.0, 1.0, 0.5, -0.1), Posture<double>{0.2, 0, 0}, beta);
  ASSERT_TRUE(is_safe(v.tractor(), out));
  EXPECT_EQ(out.status, ControlStatus::ok);
  EXPECT_TRUE(out.saturated);
  EXPECT_GT(out.nominal_exponent, 1024);
  const double wmax = std::max(std::abs(out.wheels.right), std::abs(out.wheels.left));
  EXPECT_NEAR(wmax, 6.0, 1e-12);
}

// Where the plain product is still finite, the normalised one gives the same vector.
TEST(OverflowingChain, NormalisedPropagationMatchesThePlainOne) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ang(-3.0, 3.0);
  for (int n : {1, 3, 50, 200}) {
    const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(n, 0.24, -0.048));
    Eigen::VectorXd beta(n);
    for (int i = 0; i < n; ++i) beta[i] = ang(rng) / 10;
    const Velocity<double> phi{0.3, -0.2};
    const Velocity<double> plain = propagate_from_last_trailer(v, beta, phi);
    ASSERT_TRUE(plain.allFinite()) << n;
    const NormalizedVelocity<double> nv = propagate_from_last_trailer_normalized(v, beta, phi);
    const Velocity<double> back{std::ldexp(nv.direction[0], nv.exponent),
                                std::ldexp(nv.direction[1], nv.exponent)};
    EXPECT_NEAR(back[0], plain[0], 1e-9 * plain.cwiseAbs().maxCoeff()) << n;
    EXPECT_NEAR(back[1], plain[1], 1e-9 * plain.cwiseAbs().maxCoeff()) << n;
  }
}

TEST(OverflowingChain, FloatOverflowsAtFiftyFiveTrailersAndStillCommands) {
  const int n = 60;  // 5^60 ~ 8.7e41 > FLT_MAX
  const Vehicle<float> v({0.0293f, 0.15f, 6.0f}, chain(n, 0.24f, 0.048f));
  CascadedVfoController<float> c(v, tracking_params(-1.0f, 0.0f));
  const Eigen::VectorXf beta = Eigen::VectorXf::Constant(n, 0.01f);
  const ControlOutput<float> out =
      c.step(moving_reference(0.0f, 1.0f, 0.5f, -0.1f), Posture<float>{0.2f, 0, 0}, beta);
  ASSERT_TRUE(is_safe(v.tractor(), out));
  EXPECT_EQ(out.status, ControlStatus::ok);
  EXPECT_GT(out.nominal_exponent, 128);
}

TEST(TinyOffsets, IllConditionedInnerLoopStaysBounded) {
  for (double L_h : {1e-12, 1e-300, -5e-324}) {
    const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(3, 0.229, L_h));
    CascadedVfoController<double> c(v, tracking_params(L_h > 0 ? -1.0 : 1.0, 0.0));
    const Eigen::Vector3d beta{0.1, -0.2, 0.3};
    const ControlOutput<double> out =
        c.step(moving_reference(0.5, 1.0, 0.5, 0.1), Posture<double>{0.2, 0, 0}, beta);
    ASSERT_TRUE(is_safe(v.tractor(), out)) << L_h;
    EXPECT_EQ(out.status, ControlStatus::ok) << L_h;
    EXPECT_TRUE(out.saturated) << L_h;
  }
}

// Fuzz finding (fuzz_control_step, crash-eddcc46c): a trailer length near DBL_MAX made the
// renormalised inner loop compute ilogb(inf) = INT_MAX and overflow an int. Non-finite
// intermediate values now end in numerical_failure.
TEST(TinyOffsets, HugeLengthInTheRenormalisedLoopIsANumericalFailure) {
  const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(3, 1e308, 1e-300));
  CascadedVfoController<double> c(v, tracking_params(-1.0, 0.0));
  const Eigen::Vector3d beta{0.1, -0.2, 0.3};
  const ControlOutput<double> out =
      c.step(moving_reference(0.5, 1.0, 0.5, 0.1), Posture<double>{0.2, 0, 0}, beta);
  ASSERT_TRUE(is_safe(v.tractor(), out));
  EXPECT_EQ(out.status, ControlStatus::numerical_failure);
}

TEST(TinyOffsets, WithoutWheelLimitAnOverflowIsANumericalFailure) {
  const Vehicle<double> v({0.0293, 0.15, Constants<double>::infinity()}, chain(3, 0.229, 1e-300));
  CascadedVfoController<double> c(v, tracking_params(-1.0, 0.0));
  const Eigen::Vector3d beta{0.1, -0.2, 0.3};
  const ControlOutput<double> out =
      c.step(moving_reference(0.5, 1.0, 0.5, 0.1), Posture<double>{0.2, 0, 0}, beta);
  ASSERT_TRUE(is_safe(v.tractor(), out));
  EXPECT_EQ(out.status, ControlStatus::numerical_failure);
}

// ---------------------------------------------------------------------------------------------
// ||h*|| -> 0, beta at +-pi, non-finite and absurd measurements.

// Derivation: at q_N = q_Nr with epsilon = 0, h* = v_r*. For ||v_r*|| = 1e-170, ||h*||^2 = 1e-340
// underflows: Atan2c is indeterminate and Eq. 28's 1/||h*||^2 would be inf, so the envelope
// holds theta_a. For 1e-150 the square is normal: theta_a' is huge but finite and the wheel
// scaling bounds the command.
TEST(VanishingGuidance, TinyHStarIsTreatedAsTheEnvelope) {
  const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(3, 0.229, 0.048));
  for (double speed : {1e-170, 1e-150, 1e-20, 0.0}) {
    CascadedVfoController<double> c(v, tracking_params(-1.0, 0.0));
    ReferenceSample<double> r = moving_reference(0.3, 0.0, 0.0, speed);
    r.acceleration = {0.1, -0.1};
    const Eigen::Vector3d beta{0.0, 0.1, 0.0};
    const ControlOutput<double> out = c.step(r, Posture<double>{0.3, 0.0, 0.0}, beta);
    ASSERT_TRUE(is_safe(v.tractor(), out)) << speed;
    EXPECT_EQ(out.status, ControlStatus::ok) << speed;
    EXPECT_EQ(out.in_envelope, speed * speed < std::numeric_limits<double>::min()) << speed;
  }
}

TEST(JointAngles, BetaAtPlusMinusPiIsAnOrdinaryState) {
  const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(3, 0.229, 0.048));
  const double pi = Constants<double>::pi();
  for (double b : {pi, -pi, std::nextafter(pi, 4.0), std::nextafter(-pi, -4.0), 3 * pi, 1e300}) {
    CascadedVfoController<double> c(v, tracking_params(-1.0, 0.02));
    const Eigen::Vector3d beta{b, -b, b};
    const ControlOutput<double> out =
        c.step(moving_reference(0.5, 1.0, 0.5, -0.1), Posture<double>{0.2, 0, 0}, beta);
    ASSERT_TRUE(is_safe(v.tractor(), out)) << b;
    EXPECT_EQ(out.status, ControlStatus::ok) << b;
  }
}

TEST(Measurements, NonFiniteInputsGiveZeroCommandAndInvalidInput) {
  const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(3, 0.229, 0.048));
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), Constants<double>::infinity(),
                        -Constants<double>::infinity()};
  for (double x : bad) {
    for (int slot = 0; slot < 12; ++slot) {
      CascadedVfoController<double> c(v, tracking_params(-1.0, 0.02));
      ReferenceSample<double> r = moving_reference(0.5, 1.0, 0.5, -0.1);
      Posture<double> q{0.2, 0, 0};
      Eigen::Vector3d beta{0.1, 0.2, 0.3};
      double* slots[] = {&q.theta,         &q.x,           &q.y,
                         &beta[0],         &beta[1],       &beta[2],
                         &r.posture.theta, &r.posture.x,   &r.posture.y,
                         &r.velocity[0],   &r.velocity[1], &r.acceleration[1]};
      *slots[slot] = x;
      const ControlOutput<double> out = c.step(r, q, beta);
      ASSERT_TRUE(is_safe(v.tractor(), out));
      EXPECT_EQ(out.status, ControlStatus::invalid_input) << "slot " << slot << " = " << x;
    }
  }
}

TEST(Measurements, WrongNumberOfJointAnglesIsInvalidInput) {
  const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(3, 0.229, 0.048));
  CascadedVfoController<double> c(v, tracking_params(-1.0, 0.02));
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(2);
  const ControlOutput<double> out =
      c.step(moving_reference(0.5, 1.0, 0.5, -0.1), Posture<double>{0.2, 0, 0}, beta);
  EXPECT_EQ(out.status, ControlStatus::invalid_input);
  EXPECT_TRUE(is_safe(v.tractor(), out));
}

TEST(Measurements, AbsurdButFiniteValuesStaySafe) {
  const Vehicle<double> v({0.0293, 0.15, 6.0}, chain(3, 0.229, 0.048));
  for (double big : {1e6, 1e12, 1e100, 1e200, 1e300, std::numeric_limits<double>::max()}) {
    CascadedVfoController<double> c(v, tracking_params(-1.0, 0.02));
    const Eigen::Vector3d beta{big, 0.1, -big};
    ReferenceSample<double> r = moving_reference(-big, big, -big, big);
    const ControlOutput<double> out = c.step(r, Posture<double>{big, -big, big}, beta);
    ASSERT_TRUE(is_safe(v.tractor(), out)) << big;
  }
  // Up to 1e12 m the geometry is still representable: a real command, not a failure.
  CascadedVfoController<double> c(v, tracking_params(-1.0, 0.02));
  const ControlOutput<double> out = c.step(moving_reference(0.0, 1e12, -1e12, -0.1),
                                           Posture<double>{0.0, 0, 0}, Eigen::Vector3d::Zero());
  EXPECT_EQ(out.status, ControlStatus::ok);
  EXPECT_TRUE(out.saturated);
}

TEST(Angles, WrapToPiStaysInRangeForHugeAngles) {
  const double pi = Constants<double>::pi();
  for (double a : {1e300, -1e300, 1e20, 123456789.0, -pi, pi, 7.0,
                   std::numeric_limits<double>::max(), -std::numeric_limits<double>::max()}) {
    const double w = wrap_to_pi(a);
    EXPECT_GE(w, -pi) << a;
    EXPECT_LT(w, pi) << a;
  }
  EXPECT_DOUBLE_EQ(wrap_to_pi(7.0), 7.0 - 2 * pi);
}

// ---------------------------------------------------------------------------------------------
// The random campaign.

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* s = std::getenv(name);
  return s && *s ? std::strtoull(s, nullptr, 10) : fallback;
}

#ifdef NDEBUG
constexpr std::uint64_t kDefaultStates = 2'000'000;  // per scalar type
#else
constexpr std::uint64_t kDefaultStates = 50'000;  // unoptimised and sanitizer builds
#endif

// A value drawn from a mixture: mostly ordinary magnitudes, sometimes huge, tiny, exactly
// +-pi, zero, or non-finite.
template <typename Scalar>
class ValueSource {
 public:
  explicit ValueSource(std::uint64_t seed) : rng_(seed) {}
  Scalar ordinary(double scale) { return Scalar(scale * unit_(rng_)); }
  Scalar any(double scale, bool allow_non_finite) {
    const double pick = uni01_(rng_);
    if (pick < 0.80) return ordinary(scale);
    if (pick < 0.86) return Scalar(unit_(rng_) * std::pow(10.0, 30 * uni01_(rng_)));
    if (pick < 0.90) return Scalar(unit_(rng_) * std::pow(10.0, -300 * uni01_(rng_)));
    if (pick < 0.93) return unit_(rng_) < 0 ? -Constants<Scalar>::pi() : Constants<Scalar>::pi();
    if (pick < 0.95) return Scalar(0);
    if (pick < 0.97) return (unit_(rng_) < 0 ? -1 : 1) * std::numeric_limits<Scalar>::max();
    if (!allow_non_finite) return ordinary(scale);
    if (pick < 0.985) return std::numeric_limits<Scalar>::quiet_NaN();
    return unit_(rng_) < 0 ? -Constants<Scalar>::infinity() : Constants<Scalar>::infinity();
  }
  double uniform01() { return uni01_(rng_); }
  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{-1.0, 1.0};
  std::uniform_real_distribution<double> uni01_{0.0, 1.0};
};

template <typename Scalar>
struct Campaign {
  std::uint64_t seed;
  std::uint64_t states;

  void run() {
    ValueSource<Scalar> src(seed);
    std::uint64_t checked = 0, ordinary_checked = 0;
    std::uint64_t per_status[4] = {0, 0, 0, 0};
    while (checked < states) {
      // A fresh random vehicle and controller every 1000 states.
      const bool limited = src.uniform01() >= 0.1;
      const Scalar wmax = limited ? Scalar(std::pow(10.0, 2 * src.uniform01() - 0.5))
                                  : Constants<Scalar>::infinity();
      const int n = 1 + int(src.uniform01() * 8);
      std::vector<TrailerParams<Scalar>> trailers;
      const Scalar sign = src.uniform01() < 0.5 ? -1 : 1;
      for (int i = 0; i < n; ++i) {
        const Scalar L = Scalar(0.05 + 0.5 * src.uniform01());
        Scalar L_h = sign * Scalar(0.005 + 0.1 * src.uniform01());
        // Tiny offsets (ill-conditioned inner loop) only where the wheel limit bounds the result.
        if (limited && src.uniform01() < 0.05)
          L_h = sign * Scalar(std::pow(10.0, -30 * src.uniform01()));
        trailers.push_back({L, L_h});
      }
      const TractorParams<Scalar> t{Scalar(0.02 + 0.05 * src.uniform01()),
                                    Scalar(0.1 + 0.3 * src.uniform01()), wmax};
      const Vehicle<Scalar> v(t, trailers);
      ControllerParams<Scalar> p;
      p.vfo.task = src.uniform01() < 0.5 ? Task::set_point : Task::tracking;
      p.vfo.k_p = Scalar(0.1 + 4 * src.uniform01());
      p.vfo.k_a = Scalar(2) * p.vfo.k_p;
      p.vfo.eta = p.vfo.k_p * Scalar(0.05 + 0.9 * src.uniform01());
      p.vfo.sigma = -sign;
      p.vfo.epsilon = src.uniform01() < 0.3 ? Scalar(0) : Scalar(0.02 * src.uniform01());
      p.w = Scalar(0.0316227766016838);
      p.delta = Scalar(0.02);
      CascadedVfoController<Scalar> c(v, p);
      JointVector<Scalar, kDynamic> beta(n);
      for (int k = 0; k < 1000 && checked < states; ++k, ++checked) {
        // The first half of a block is ordinary states only. Later ones mix in absurd values:
        // a finite absurd theta_N (say 1e300) moves theta_a to a far branch for good (Eq. 27,
        // continuous Atan2c), so after one of them only safety is asserted, not status ok.
        const bool ordinary = k < 500;
        auto value = [&](double scale) {
          return ordinary ? src.ordinary(scale) : src.any(scale, true);
        };
        for (int i = 0; i < n; ++i) beta[i] = value(Constants<double>::pi());
        const Posture<Scalar> q{value(10.0), value(5.0), value(5.0)};
        ReferenceSample<Scalar> r;
        r.posture = {value(10.0), value(5.0), value(5.0)};
        if (p.vfo.task == Task::tracking) {
          r.velocity = {value(1.0), value(1.0)};
          r.acceleration = {value(1.0), value(1.0)};
        }
        if (k >= 500 && src.uniform01() < 0.01) c.reset();
        const ControlOutput<Scalar> out = c.step(r, q, beta);
        ++per_status[int(out.status)];
        const auto safe = is_safe(t, out);
        if (!safe) {
          ADD_FAILURE() << safe.message() << " at state " << checked << " (seed " << seed
                        << ", rerun with NTRAILER_PROPERTY_SEED=" << seed << ")";
          return;
        }
        if (ordinary) {
          ++ordinary_checked;
          if (!(out.status == ControlStatus::ok || out.status == ControlStatus::goal_reached)) {
            ADD_FAILURE() << "ordinary state gave " << to_string(out.status) << " at state "
                          << checked << " (seed " << seed << "): N = " << n << ", q_N = ("
                          << q.theta << ", " << q.x << ", " << q.y << "), beta = ["
                          << beta.transpose() << "], reference (" << r.posture.theta << ", "
                          << r.posture.x << ", " << r.posture.y << "), omega_w,max = " << wmax
                          << ", phi = [" << out.phi.transpose() << "]";
            return;
          }
        }
      }
    }
    EXPECT_EQ(checked, states);
    EXPECT_GT(per_status[int(ControlStatus::invalid_input)], 0u);
    ::testing::Test::RecordProperty("states_checked", std::to_string(checked));
    std::printf(
        "property campaign (seed %llu): %llu states, %llu ordinary; ok %llu, goal %llu, "
        "invalid %llu, numerical failure %llu\n",
        (unsigned long long)seed, (unsigned long long)checked, (unsigned long long)ordinary_checked,
        (unsigned long long)per_status[0], (unsigned long long)per_status[1],
        (unsigned long long)per_status[2], (unsigned long long)per_status[3]);
  }
};

TEST(RandomStates, DoubleCommandsAreFiniteAndWithinTheWheelLimit) {
  Campaign<double>{env_or("NTRAILER_PROPERTY_SEED", 5),
                   env_or("NTRAILER_PROPERTY_STATES", kDefaultStates)}
      .run();
}

TEST(RandomStates, FloatCommandsAreFiniteAndWithinTheWheelLimit) {
  Campaign<float>{env_or("NTRAILER_PROPERTY_SEED", 5) + 1,
                  env_or("NTRAILER_PROPERTY_STATES", kDefaultStates)}
      .run();
}

}  // namespace
