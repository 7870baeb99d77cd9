// Unit tests of the testbed's real-time kernels: random numbers, sensors, estimator (Eq. 42),
// wheel drives; float and double where the kernel is templated; no allocation in the loop.
#include <ntrailer/testbed/testbed.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_count_allocations{false};
}  // namespace

// The guard replaces the global allocation functions; GCC cannot see that they pair up.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (g_count_allocations) ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace {
using namespace ntrailer;

template <typename Scalar>
class TestbedKernels : public ::testing::Test {
 protected:
  // Tolerance: a few ulps of the scalar times the magnitudes involved.
  static Scalar tol(Scalar scale = 1) { return Scalar(64) * Constants<Scalar>::epsilon() * scale; }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(TestbedKernels, Scalars);

// --- random -------------------------------------------------------------------------------

TEST(Random, SameSeedSameSequenceOtherStreamOtherSequence) {
  Random a(42), b(42), c(42, 1), d(42, 2);
  bool streams_differ = false;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(a.next(), b.next()) << "draw " << i;
    streams_differ |= c.next() != d.next();
  }
  EXPECT_TRUE(streams_differ);
}

TEST(Random, FirstValuesArePinned) {
  // xoshiro256** seeded by splitmix64(0), and the first normal of seed 1: pinned so that a
  // change to the generator (which would change every noisy run and sweep) cannot go unnoticed.
  Random r(0);
  EXPECT_EQ(r.next(), 0x99ec5f36cb75f2b4ULL);
  EXPECT_EQ(r.next(), 0xbf6e1f784956452aULL);
  EXPECT_DOUBLE_EQ(Random(1).normal(), -1.5452228371402943);
  std::uint64_t sm = 0;
  EXPECT_EQ(splitmix64(sm), 0xe220a8397b1dcdafULL);  // splitmix64's published first output
}

TEST(Random, UniformAndNormalMoments) {
  // 200,000 draws: the sample mean of N(0,1) has std 1/sqrt(2e5) = 0.0022, of U[0,1) 0.00065;
  // the bounds are > 4 standard deviations.
  const std::uint64_t seed = 7;
  Random r(seed);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0, umin = 1, umax = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    su += u;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    const double z = r.normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.003) << "seed " << seed;
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  EXPECT_NEAR(sn / n, 0.0, 0.01) << "seed " << seed;
  EXPECT_NEAR(sn2 / n, 1.0, 0.015) << "seed " << seed;
  Random s(seed);
  EXPECT_EQ(s.normal(3.0, 0.0), 3.0);  // sigma 0 draws nothing
  EXPECT_EQ(s.next(), Random(seed).next());
}

// --- sensors --------------------------------------------------------------------------------

TYPED_TEST(TestbedKernels, QuantizeIsMidTread) {
  using S = TypeParam;
  // 0.00061 / 0.0004 = 1.525 -> 2 steps; -0.00019 / 0.0004 = -0.475 -> 0 steps.
  EXPECT_NEAR(quantize(S(0.00061), S(0.0004)), S(0.0008), this->tol(S(0.001)));
  EXPECT_EQ(quantize(S(-0.00019), S(0.0004)), S(0));
  EXPECT_EQ(quantize(S(0.123), S(0)), S(0.123));
}

TYPED_TEST(TestbedKernels, VisionWithoutNoiseIsTheQuantizedWrappedTruth) {
  using S = TypeParam;
  VisionParams<S> v;
  v.enabled = true;
  Random r(1);
  // theta = 3.5 rad wraps to 3.5 - 2 pi = -2.78319; quantized to 0.3 deg steps.
  const Posture<S> m = measure_vision(v, Posture<S>{S(3.5), S(0.10021), S(-0.2)}, r);
  EXPECT_LT(m.theta, S(0));
  EXPECT_LE(std::abs(m.theta - S(3.5 - 2 * M_PI)), v.orientation_resolution / 2 + this->tol(S(4)));
  // 0.10021 / 0.0004 = 250.525 steps -> 251 steps = 0.1004 m; -0.2 is exactly 500 steps.
  EXPECT_NEAR(m.x, S(0.1004), this->tol());
  EXPECT_NEAR(m.y, S(-0.2), this->tol());
}

TYPED_TEST(TestbedKernels, VisionNoiseHasTheGivenSpread) {
  using S = TypeParam;
  VisionParams<S> v;
  v.enabled = true;
  v.position_resolution = 0;
  v.orientation_resolution = 0;
  v.position_noise = S(0.002);
  v.orientation_noise = S(0.01);
  Random r(3);
  double sx = 0, sx2 = 0, st2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Posture<S> m = measure_vision(v, Posture<S>{S(0), S(1), S(2)}, r);
    sx += double(m.x) - 1;
    sx2 += (double(m.x) - 1) * (double(m.x) - 1);
    st2 += double(m.theta) * double(m.theta);
  }
  // std of the sample std ~ sigma / sqrt(2n) = 0.5 %: 3 % bound.
  EXPECT_NEAR(std::sqrt(sx2 / n), 0.002, 0.002 * 0.03);
  EXPECT_NEAR(std::sqrt(st2 / n), 0.01, 0.01 * 0.03);
  EXPECT_NEAR(sx / n, 0.0, 0.0001);
}

TEST(Vision, DelayStepsRoundUpToTheNextControlInstant) {
  VisionParams<double> v;
  v.latency = 0.008;  // the paper's 8 ms at T_p = 10 ms: delivered one period later
  EXPECT_EQ(vision_delay_steps(v, 0.01), 1);
  v.latency = 0.02;  // exactly two periods
  EXPECT_EQ(vision_delay_steps(v, 0.01), 2);
  v.latency = 0;
  EXPECT_EQ(vision_delay_steps(v, 0.01), 0);
}

TEST(Vision, ChecksNameTheFieldAndRule) {
  VisionParams<double> v;
  v.latency = 0.04;
  EXPECT_EQ(check_message(check_vision(v, 0.01)),
            "sensors.vision.latency: must lie in [0, period) (got 0.04)");
  v.latency = 0;
  v.dropout_probability = 1;
  EXPECT_EQ(check_message(check_vision(v, 0.01)),
            "sensors.vision.dropout: must lie in [0, 1) (got 1)");
}

TYPED_TEST(TestbedKernels, JointEncodersQuantizeTo14BitsAndAddOffsets) {
  using S = TypeParam;
  JointEncoderParams<S> j;
  j.enabled = true;
  j.offset = S(0.01);
  const S lsb = j.resolution();
  EXPECT_NEAR(lsb, S(2 * M_PI / 16384), this->tol(S(1e-3)));
  Eigen::Matrix<S, 3, 1> beta{S(0.3), S(-1.2), S(3.1)}, out, per_joint{S(0), S(0), S(0.1)};
  Random r(5);
  measure_joints(j, beta, per_joint, r, out);
  EXPECT_LE(std::abs(out[0] - (beta[0] + j.offset)), lsb / 2 + this->tol(S(4)));
  EXPECT_LE(std::abs(out[1] - (beta[1] + j.offset)), lsb / 2 + this->tol(S(4)));
  // 3.1 + 0.01 + 0.1 = 3.21 > pi: an absolute encoder reads it as 3.21 - 2 pi.
  EXPECT_LE(std::abs(out[2] - S(3.21 - 2 * M_PI)), lsb / 2 + this->tol(S(8)));
  // Every reading is a whole number of LSBs.
  const S codes = out[0] / lsb;
  EXPECT_NEAR(codes, std::round(codes), S(1e-3));
}

TYPED_TEST(TestbedKernels, WheelOdometryKnownAnswer) {
  using S = TypeParam;
  WheelEncoderParams<S> w;
  w.pulses_per_revolution = 2000;
  w.wheel_radius = S(0.03);
  w.track = S(0.15);
  // per count 0.03 * 2 pi / 2000 = 9.42478e-5 m; s_R = 100 counts = 9.42478e-3 m,
  // s_L = 50 counts = 4.71239e-3 m over 0.01 s: v = 0.706858 m/s, omega = pi rad/s.
  const Velocity<S> u = wheel_odometry(w, 100, 50, S(0.01));
  EXPECT_NEAR(u[1], S(0.70685834705770345), this->tol(S(1)));
  EXPECT_NEAR(u[0], S(M_PI), this->tol(S(4)));
  // Counts floor the angle: one count is 2 pi / 2000 rad.
  EXPECT_EQ(encoder_count(w, S(2 * M_PI / 2000 * 3.5)), 3);
  EXPECT_EQ(encoder_count(w, S(-1e-6)), -1);
}

// --- estimator ------------------------------------------------------------------------------

TYPED_TEST(TestbedKernels, EulerPredictionKnownAnswer) {
  using S = TypeParam;
  // theta 0.5, u = [1 rad/s, 2 m/s], T = 0.1 s: theta 0.6, x = 0.2 cos 0.5, y = 0.2 sin 0.5.
  const Posture<S> p =
      euler_predict(Posture<S>{S(0.5), S(0), S(1)}, Velocity<S>{S(1), S(2)}, S(0.1));
  EXPECT_NEAR(p.theta, S(0.6), this->tol());
  EXPECT_NEAR(p.x, S(0.2 * std::cos(0.5)), this->tol());
  EXPECT_NEAR(p.y, S(1 + 0.2 * std::sin(0.5)), this->tol());
}

TYPED_TEST(TestbedKernels, FusionKnownAnswerAcrossThePiJump) {
  using S = TypeParam;
  // Eq. 42 with w_2 = 0.25. theta_p = 3.1, camera theta_e = -3.1 (the same heading seen across
  // the +-pi cut): F(-3.1 - 3.1) = -6.2 + 2 pi = 0.0831853, theta = 3.1 + 0.25 * 0.0831853
  // = 3.1207963 (a naive average would give 1.55). x = 0.75 + 0.25 * 1.1 = 1.025 (from 1),
  // y = 2 + 0.25 (1.9 - 2) = 1.975.
  const Posture<S> f =
      fuse_postures(Posture<S>{S(3.1), S(1), S(2)}, Posture<S>{S(-3.1), S(1.1), S(1.9)}, S(0.25));
  EXPECT_NEAR(f.theta, S(3.1 + 0.25 * (2 * M_PI - 6.2)), this->tol(S(4)));
  EXPECT_NEAR(f.x, S(1.025), this->tol());
  EXPECT_NEAR(f.y, S(1.975), this->tol(S(2)));
  // w_2 = 0: odometry only; w_2 = 1: the camera (on the prediction's branch).
  EXPECT_EQ(fuse_postures(Posture<S>{S(3.1), S(1), S(2)}, Posture<S>{S(-3.1), S(5), S(5)}, S(0)).x,
            S(1));
  const Posture<S> cam =
      fuse_postures(Posture<S>{S(3.1), S(1), S(2)}, Posture<S>{S(-3.1), S(5), S(5)}, S(1));
  EXPECT_NEAR(cam.theta, S(2 * M_PI - 3.1), this->tol(S(8)));
  EXPECT_EQ(cam.x, S(5));
}

TYPED_TEST(TestbedKernels, EstimatorIgnoresNonFiniteInputs) {
  using S = TypeParam;
  EstimatorParams<S> p;
  p.vision_weight = S(0.5);
  PostureEstimator<S> e(p);
  e.reset({S(0.1), S(0.2), S(0.3)});
  EXPECT_FALSE(e.predict(Velocity<S>{std::numeric_limits<S>::quiet_NaN(), S(1)}, S(0.01)));
  EXPECT_FALSE(e.fuse(Posture<S>{S(0), std::numeric_limits<S>::infinity(), S(0)}));
  EXPECT_EQ(e.estimate().x, S(0.2));
  EXPECT_TRUE(e.fuse(Posture<S>{S(0.1), S(0.4), S(0.3)}));
  EXPECT_NEAR(e.estimate().x, S(0.3), this->tol());
}

TEST(Estimator, OdometryDriftIsPulledBackByTheCamera) {
  // A straight run at 0.1 m/s with odometry 5 % slow: without fusion the error grows as
  // 0.005 m/s t; with w_2 = 0.1 every 4th period it stays bounded at about
  // 0.005 * 0.04 * (1 - w2) / w2 = 1.8 mm.
  EstimatorParams<double> p;
  p.vision_weight = 0.1;
  PostureEstimator<double> fused(p), alone(p);
  fused.reset({0, 0, 0});
  alone.reset({0, 0, 0});
  const double T = 0.01;
  for (int k = 1; k <= 2000; ++k) {
    fused.predict({0, 0.095}, T);
    alone.predict({0, 0.095}, T);
    if (k % 4 == 0) fused.fuse({0, 0.1 * k * T, 0});
  }
  EXPECT_NEAR(0.1 * 20 - alone.estimate().x, 0.1, 1e-9);
  EXPECT_LT(0.1 * 20 - fused.estimate().x, 0.0019);
  EXPECT_GT(0.1 * 20 - fused.estimate().x, 0.0017);
}

// --- actuators ------------------------------------------------------------------------------

TYPED_TEST(TestbedKernels, FirstOrderLagKnownAnswer) {
  using S = TypeParam;
  ActuatorParams<S> a;
  a.time_constant = S(0.05);
  WheelDrives<S> d(a);
  // From rest to 10 rad/s over h = tau: w = 10 (1 - e^-1) = 6.3212, mean = 10 e^-1 = 3.6788.
  const WheelSpeeds<S> mean = d.advance({S(10), S(-10)}, S(0.05));
  EXPECT_NEAR(d.speeds().right, S(10 * (1 - std::exp(-1.0))), this->tol(S(10)));
  EXPECT_NEAR(d.speeds().left, S(-10 * (1 - std::exp(-1.0))), this->tol(S(10)));
  EXPECT_NEAR(mean.right, S(10 * std::exp(-1.0)), this->tol(S(10)));
  // Ten small steps land where one big step does (the update is exact).
  WheelDrives<S> fine(a);
  for (int i = 0; i < 10; ++i) fine.advance({S(10), S(-10)}, S(0.005));
  EXPECT_NEAR(fine.speeds().right, d.speeds().right, this->tol(S(100)));
}

TYPED_TEST(TestbedKernels, SpeedFactorThenSaturation) {
  using S = TypeParam;
  ActuatorParams<S> a;
  a.time_constant = 0;
  a.max_wheel_speed = S(5);
  a.right_speed_factor = S(1.1);
  a.left_speed_factor = S(0.9);
  WheelDrives<S> d(a);
  const WheelSpeeds<S> w = d.advance({S(10), S(4)}, S(0.001));
  EXPECT_EQ(w.right, S(5));                      // 11 saturated at 5
  EXPECT_NEAR(w.left, S(3.6), this->tol(S(4)));  // 0.9 * 4
  ActuatorParams<S> bad = a;
  bad.left_speed_factor = 0;
  EXPECT_EQ(check_message(check_actuators(bad)),
            "actuators.speed_factor.left: must be a finite number > 0 (got 0)");
}

// --- the whole loop: fixed N, float, no allocation ------------------------------------------

template <typename Scalar>
void run_fixed_n_loop(long* allocations, Scalar* final_error,
                      EstimationMethod method = EstimationMethod::complementary) {
  std::vector<TrailerParams<Scalar>> trailers(3,
                                              TrailerParams<Scalar>{Scalar(0.229), Scalar(0.048)});
  TractorParams<Scalar> tractor;
  tractor.max_wheel_speed = Scalar(6);
  const Vehicle<Scalar, 3> plant(tractor, trailers);
  ControllerParams<Scalar> cp;
  cp.vfo.eta = Scalar(0.8);
  cp.vfo.epsilon = Scalar(0.01);
  CascadedVfoController<Scalar, 3> controller(plant, cp);
  ReferenceSampler<Scalar> ref(SetPoint<Scalar>{{Scalar(0), Scalar(-0.7), Scalar(0)}}, Scalar(-1));
  SimulationParams<Scalar> sim;
  sim.duration = Scalar(30);
  TestbedParams<Scalar, 3> tb;
  tb.vision.enabled = tb.joint_encoders.enabled = tb.wheel_encoders.enabled = true;
  tb.estimator.enabled = tb.actuators.enabled = true;
  tb.vision.position_noise = Scalar(0.0005);
  tb.estimator.source = OdometrySource::measurement;
  tb.estimator.method = method;
  tb.seed = 11;
  StateVector<Scalar, 3> q;
  q << 0, 0, 0, Scalar(0.5), Scalar(0.3), Scalar(0.4);
  Scalar last = 0;
  g_allocations = 0;
  g_count_allocations = true;
  simulate_testbed(plant, controller, ref, sim, tb, q, [&](const TestbedSample<Scalar, 3>& x) {
    last = x.base.control.weighted_error_norm;
  });
  g_count_allocations = false;
  *allocations = g_allocations;
  *final_error = last;
}

TEST(TestbedLoop, FixedNAllocatesNothingInDoubleAndFloat) {
  g_allocations = 0;
  g_count_allocations = true;
  std::vector<double>* probe = new std::vector<double>(8);  // the guard sees allocations
  g_count_allocations = false;
  delete probe;
  ASSERT_GE(g_allocations, 2);
  long allocs = -1;
  double e = 1;
  run_fixed_n_loop<double>(&allocs, &e);
  EXPECT_EQ(allocs, 0);
  EXPECT_LT(e, 0.021);  // reaches the set-point precision delta = 0.02 (+ sensing noise)
  float ef = 1;
  run_fixed_n_loop<float>(&allocs, &ef);
  EXPECT_EQ(allocs, 0);
  EXPECT_LT(ef, 0.021f);
  // The EKF with its delayed-frame history: the same loop, still nothing allocated.
  allocs = -1;
  e = 1;
  run_fixed_n_loop<double>(&allocs, &e, EstimationMethod::ekf);
  EXPECT_EQ(allocs, 0);
  EXPECT_LT(e, 0.021);
  allocs = -1;
  ef = 1;
  run_fixed_n_loop<float>(&allocs, &ef, EstimationMethod::ekf);
  EXPECT_EQ(allocs, 0);
  EXPECT_LT(ef, 0.021f);
}

}  // namespace
