// The estimators beyond Eq. 42 (core/estimation.hpp): a delayed frame fused at its capture
// instant, the EKF's update and linearisation, and the EKF's consistency (NEES within its
// chi-square bounds on a seeded Monte Carlo run); float and double where the kernel is templated.
#include <ntrailer/testbed/testbed.hpp>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <vector>

namespace {
using namespace ntrailer;

template <typename Scalar>
class Estimation : public ::testing::Test {
 protected:
  static Scalar tol(Scalar scale = 1) { return Scalar(64) * Constants<Scalar>::epsilon() * scale; }
};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(Estimation, Scalars);

/// A true path under exact odometry: q(j + 1) = euler(q(j), u(j), T), turning through theta = pi
/// so that the camera's wrapped angle lies on another branch than the estimate's.
template <typename S>
struct ExactOdometry {
  static constexpr S T = S(0.01);
  std::vector<Posture<S>> q;
  std::vector<Velocity<S>> u;
  explicit ExactOdometry(int steps) {
    q.push_back({S(3.1), S(0.1), S(-0.2)});
    for (int j = 0; j < steps; ++j) {
      u.push_back(Velocity<S>(S(0.8) + S(0.05) * S(j % 5), S(0.2)));
      q.push_back(euler_predict(q.back(), u.back(), T));
    }
  }
};

template <typename S>
S posture_gap(const Posture<S>& a, const Posture<S>& b) {
  return std::abs(wrap_to_pi(a.theta - b.theta)) + std::abs(a.x - b.x) + std::abs(a.y - b.y);
}

template <typename S>
Posture<S> as_camera_reports(const Posture<S>& q) {
  return {wrap_to_pi(q.theta), q.x, q.y};
}

// Exact odometry and an exact start: a noise-free frame captured 3 periods ago equals the estimate
// of that instant, so fusing it there (any w_2) and re-applying the increments leaves the estimate
// exact. Fused as current (Eq. 42 as published) the same frame pulls the estimate back by
// w_2 (q(7) - q(10)), about w_2 * 3 T v = 0.3 * 0.006 m in position.
TYPED_TEST(Estimation, DelayedNoiseFreeFrameLeavesAnExactEstimateExact) {
  using S = TypeParam;
  const ExactOdometry<S> path(10);
  EstimatorParams<S> p;
  p.vision_weight = S(0.3);
  PostureEstimator<S> delayed(p), current(p);
  delayed.reset(path.q[0]);
  current.reset(path.q[0]);
  for (int j = 0; j < 10; ++j) {
    ASSERT_TRUE(delayed.predict(path.u[j], path.T));
    ASSERT_TRUE(current.predict(path.u[j], path.T));
  }
  const Posture<S> frame = as_camera_reports(path.q[7]);
  ASSERT_TRUE(delayed.fuse(frame, 3));
  ASSERT_TRUE(current.fuse(frame));
  EXPECT_LT(posture_gap(delayed.estimate(), path.q[10]), this->tol(10));
  EXPECT_GT(posture_gap(current.estimate(), path.q[10]), S(0.3 * 0.9 * 3 * 0.01 * 0.2));
  // The fused orientation stays on the estimate's continuous branch (theta passed pi).
  EXPECT_NEAR(delayed.estimate().theta, path.q[10].theta, this->tol(10));
  EXPECT_GT(delayed.estimate().theta, Constants<S>::pi());
}

// With w_2 = 1 the frame replaces the estimate of its instant: a wrong start is corrected
// exactly at the capture instant, and exact odometry carries the correction to now.
TYPED_TEST(Estimation, DelayedFrameWithFullWeightRemovesAnInitialError) {
  using S = TypeParam;
  const ExactOdometry<S> path(12);
  EstimatorParams<S> p;
  p.vision_weight = 1;
  PostureEstimator<S> e(p);
  e.reset({path.q[0].theta + S(0.05), path.q[0].x - S(0.02), path.q[0].y + S(0.01)});
  for (int j = 0; j < 12; ++j) e.predict(path.u[j], path.T);
  EXPECT_GT(posture_gap(e.estimate(), path.q[12]), S(0.05));
  ASSERT_TRUE(e.fuse(as_camera_reports(path.q[10]), 2));
  EXPECT_LT(posture_gap(e.estimate(), path.q[12]), this->tol(10));
}

// The history holds kMaxFusionDelay past instants: an older frame, or one from before the reset,
// is refused and leaves the estimate as it was.
TYPED_TEST(Estimation, FrameOlderThanTheHistoryIsRefused) {
  using S = TypeParam;
  const ExactOdometry<S> path(kMaxFusionDelay + 2);
  EstimatorParams<S> p;
  PostureEstimator<S> e(p);
  PostureEkf<S> f(p, camera_variance(S(0.01), S(0), S(0.001), S(0)));
  e.reset(path.q[0]);
  f.reset(path.q[0]);
  EXPECT_FALSE(e.fuse(path.q[0], 1));  // before any prediction: no instant 1 period back
  EXPECT_FALSE(f.fuse(path.q[0], 1));
  for (int j = 0; j < kMaxFusionDelay + 2; ++j) {
    e.predict(path.u[j], path.T);
    f.predict(path.u[j], Velocity<S>::Zero(), path.T);
  }
  const Posture<S> before = e.estimate();
  const Posture<S> wrong{S(0), S(5), S(5)};
  EXPECT_FALSE(e.fuse(wrong, kMaxFusionDelay + 1));
  EXPECT_FALSE(f.fuse(wrong, kMaxFusionDelay + 1));
  EXPECT_EQ(e.estimate().x, before.x);
  EXPECT_TRUE(e.fuse(path.q[2], kMaxFusionDelay));  // the oldest instant held
  EXPECT_TRUE(f.fuse(path.q[2], kMaxFusionDelay));
}

// One update from P = diag(p_t, p_x, p_y) with R = diag(r): K = P (P + R)^-1 is diagonal,
// k_i = p_i / (p_i + r_i), so x+ = x + k y and P+ = (1 - k)^2 p + k^2 r = p r / (p + r) (Joseph
// form). The orientation innovation is wrapped: z.theta = x.theta + 0.1 - 2 pi gives y = 0.1.
TYPED_TEST(Estimation, EkfUpdateKnownAnswer) {
  using S = TypeParam;
  EstimatorParams<S> p;
  p.initial_orientation_std = S(0.1);    // p_t = 0.01
  p.initial_position_std = S(0.02);      // p_x = p_y = 4e-4
  const S r_t = S(0.01), r_p = S(1e-4);  // R = diag(0.01, 1e-4, 1e-4)
  PostureEkf<S> f(p, Eigen::Matrix<S, 3, 1>(r_t, r_p, r_p));
  const Posture<S> x0{S(1), S(0.5), S(-0.5)};
  f.reset(x0);
  ASSERT_TRUE(f.fuse({x0.theta + S(0.1) - Constants<S>::two_pi(), x0.x + S(0.01), x0.y}));
  const S k_t = S(0.01) / S(0.02), k_p = S(4e-4) / S(5e-4);
  EXPECT_NEAR(f.estimate().theta, x0.theta + k_t * S(0.1), this->tol(4));
  EXPECT_NEAR(f.estimate().x, x0.x + k_p * S(0.01), this->tol(4));
  EXPECT_NEAR(f.estimate().y, x0.y, this->tol(4));
  EXPECT_NEAR(f.covariance()(0, 0), S(0.01) * r_t / S(0.02), this->tol(S(0.01)));
  EXPECT_NEAR(f.covariance()(1, 1), S(4e-4) * r_p / S(5e-4), this->tol(S(1e-3)));
  EXPECT_NEAR(f.covariance()(0, 1), S(0), this->tol(S(1e-3)));
}

// Exact odometry, exact delayed frame: the innovation is zero, so the EKF's estimate stays exact
// while its covariance shrinks (the frame still carries information).
TYPED_TEST(Estimation, EkfDelayedNoiseFreeFrameLeavesAnExactEstimateExact) {
  using S = TypeParam;
  const ExactOdometry<S> path(10);
  EstimatorParams<S> p;
  PostureEkf<S> f(p, camera_variance(S(0.002), S(0.005), S(0.0003), S(0.0004)));
  f.reset(path.q[0]);
  for (int j = 0; j < 10; ++j)
    ASSERT_TRUE(f.predict(path.u[j], Velocity<S>(S(1e-4), S(1e-6)), path.T));
  const S trace_before = f.covariance().trace();
  ASSERT_TRUE(f.fuse(as_camera_reports(path.q[7]), 3));
  EXPECT_LT(posture_gap(f.estimate(), path.q[10]), this->tol(10));
  EXPECT_LT(f.covariance().trace(), S(0.5) * trace_before);
}

// F and G of the Euler step against central differences (step 1e-6 in double: error O(h^2)).
TEST(Estimation, EulerJacobiansMatchFiniteDifferences) {
  const Posture<double> q{0.7, 0.2, -0.1};
  const Velocity<double> u(0.4, -0.15);
  const double T = 0.01, h = 1e-6;
  const EulerJacobians<double> j = euler_jacobians(q, u, T);
  auto vec = [](const Posture<double>& p) { return Eigen::Vector3d(p.theta, p.x, p.y); };
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[c] = h;
    const Posture<double> plus{q.theta + d[0], q.x + d[1], q.y + d[2]};
    const Posture<double> minus{q.theta - d[0], q.x - d[1], q.y - d[2]};
    const Eigen::Vector3d fd =
        (vec(euler_predict(plus, u, T)) - vec(euler_predict(minus, u, T))) / (2 * h);
    EXPECT_LT((fd - j.F.col(c)).norm(), 1e-8) << "column " << c;
  }
  for (int c = 0; c < 2; ++c) {
    Velocity<double> du = Velocity<double>::Zero();
    du[c] = h;
    const Eigen::Vector3d fd = (vec(euler_predict(q, Velocity<double>(u + du), T)) -
                                vec(euler_predict(q, Velocity<double>(u - du), T))) /
                               (2 * h);
    EXPECT_LT((fd - j.G.col(c)).norm(), 1e-8) << "column " << c;
  }
}

// MbE's input variance from the counts' truncation, against a sampled one: increments of 13-14
// counts with a uniform fraction and a uniform starting angle, v and omega from the count
// differences (sensors.hpp) minus the true ones. A difference of two floors of one offset is
// off by f (1 - f) counts^2 on average over the fraction f: 1/2 - 1/3 = 1/6.
TEST(Estimation, MbeInputVarianceMatchesSampledTruncation) {
  WheelEncoderParams<double> w;
  const double T = 0.01;
  const std::uint64_t seed = 77;
  SCOPED_TRACE("seed " + std::to_string(seed));
  Random rng(seed);
  const double count = 2 * Constants<double>::pi() / w.pulses_per_revolution;
  double sv = 0, sv2 = 0, sw = 0, sw2 = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const double r0 = rng.uniform(0, 1000 * count), l0 = rng.uniform(0, 1000 * count);
    const double dr = rng.uniform(13, 14) * count, dl = rng.uniform(13, 14) * count;
    const Velocity<double> u = wheel_odometry(w, encoder_count(w, r0 + dr) - encoder_count(w, r0),
                                              encoder_count(w, l0 + dl) - encoder_count(w, l0), T);
    const double sr = w.wheel_radius * dr, sl = w.wheel_radius * dl;
    const double ew = u[0] - (sr - sl) / (w.track * T), ev = u[1] - (sr + sl) / (2 * T);
    sw += ew, sw2 += ew * ew, sv += ev, sv2 += ev * ev;
  }
  const Velocity<double> var = mbe_input_variance(w, T);
  const double var_w = sw2 / n - (sw / n) * (sw / n), var_v = sv2 / n - (sv / n) * (sv / n);
  // Sampling error of a variance over 40000 draws: about 1 %.
  EXPECT_NEAR(var_w / var[0], 1, 0.04);
  EXPECT_NEAR(var_v / var[1], 1, 0.04);
}

// chi-square quantile by Wilson-Hilferty (relative error < 1e-3 at 150 degrees of freedom).
double chi2_quantile(double z, double dof) {
  const double a = 2 / (9 * dof);
  return dof * std::pow(1 - a + z * std::sqrt(a), 3);
}

struct NeesResult {
  double inside_fraction;  ///< steps whose summed NEES lies in the two-sided 95 % bounds
  double mean;             ///< average NEES over every run and step (3 if consistent)
};

// M runs of a model-consistent truth: the true input is the odometry minus white noise of the
// filter's Sigma_u, the camera every 4 periods with Gaussian noise of covariance R, delivered one
// period late and fused at its capture instant. The filter is told R * r_scale.
NeesResult run_nees(std::uint64_t seed, double r_scale) {
  const int M = 50, K = 300, m = 4, delay = 1;
  const double T = 0.01, s_w = 0.05, s_v = 0.01;
  const Eigen::Vector3d R(1e-4, 4e-6, 4e-6);
  EstimatorParams<double> p;
  p.angular_rate_noise = s_w;
  p.speed_noise = s_v;
  p.initial_orientation_std = 0.02;
  p.initial_position_std = 0.005;
  std::vector<double> nees_sum(K, 0.0);
  double total = 0;
  Random noise(seed);
  for (int r = 0; r < M; ++r) {
    PostureEkf<double> f(p, R * r_scale);
    Posture<double> truth{0.3, 0, 0};
    f.reset({truth.theta + noise.normal(0, 0.02), truth.x + noise.normal(0, 0.005),
             truth.y + noise.normal(0, 0.005)});
    Posture<double> frame{};
    for (int k = 1; k <= K; ++k) {
      const Velocity<double> u_true(0.5 * std::sin(0.02 * k), 0.15);
      truth = euler_predict(truth, u_true, T);
      const Velocity<double> u_odo(u_true[0] + noise.normal(0, s_w),
                                   u_true[1] + noise.normal(0, s_v));
      f.predict(u_odo, Velocity<double>::Zero(), T);
      if (k % m == 0)
        frame = {truth.theta + noise.normal(0, std::sqrt(R[0])),
                 truth.x + noise.normal(0, std::sqrt(R[1])),
                 truth.y + noise.normal(0, std::sqrt(R[2]))};
      if (k > m && k % m == delay) f.fuse(frame, delay);
      const Eigen::Vector3d e(wrap_to_pi(f.estimate().theta - truth.theta),
                              f.estimate().x - truth.x, f.estimate().y - truth.y);
      const double eps = e.dot(f.covariance().inverse() * e);
      nees_sum[std::size_t(k - 1)] += eps;
      total += eps;
    }
  }
  const double lo = chi2_quantile(-1.959964, 3.0 * M), hi = chi2_quantile(1.959964, 3.0 * M);
  int inside = 0;
  for (double s : nees_sum) inside += (s >= lo && s <= hi) ? 1 : 0;
  return {double(inside) / K, total / (double(M) * K)};
}

// Consistency (Bar-Shalom's NEES test): for each instant the NEES summed over M runs is
// chi-square with 3 M degrees of freedom, so about 95 % of the instants lie within its two-sided
// 95 % bounds and the average NEES is near the state's dimension, 3. A filter told a camera 25
// times better than it is fails the same test (the test has the power to fail).
TEST(Estimation, EkfNeesWithinChiSquareBounds) {
  const std::uint64_t seed = 20261218;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const NeesResult ok = run_nees(seed, 1.0);
  std::printf("NEES: %.3f of the instants inside, mean %.3f\n", ok.inside_fraction, ok.mean);
  EXPECT_GE(ok.inside_fraction, 0.88);
  EXPECT_NEAR(ok.mean, 3.0, 0.3);
  const NeesResult overconfident = run_nees(seed, 1.0 / 25);
  EXPECT_LT(overconfident.inside_fraction, 0.5);
  EXPECT_GT(overconfident.mean, 4.5);
}

}  // namespace
