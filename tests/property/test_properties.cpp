// Seeded random property tests, run for float and double (typed tests). The seed is printed
// with every failure; rerun with NTRAILER_SEED=<seed> to reproduce.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

namespace {
using namespace ntrailer;

std::uint64_t seed() {
  const char* s = std::getenv("NTRAILER_SEED");
  return s ? std::strtoull(s, nullptr, 10) : 20261213ULL;
}

template <typename Scalar>
class Properties : public ::testing::Test {
 protected:
  // Relative tolerance: a few hundred ulps of the type, for chains of a few 2x2 products.
  static Scalar tol() { return Scalar(512) * Constants<Scalar>::epsilon(); }

  Scalar uniform(Scalar a, Scalar b) {
    return std::uniform_real_distribution<double>(double(a), double(b))(rng_);
  }
  TrailerParams<Scalar> trailer() {
    const Scalar sign = uniform(0, 1) < Scalar(0.5) ? Scalar(-1) : Scalar(1);
    return {uniform(Scalar(0.1), Scalar(1)), sign * uniform(Scalar(0.02), Scalar(0.3))};
  }
  Vehicle<Scalar> vehicle(int n, Scalar max_wheel_speed = Constants<Scalar>::infinity()) {
    std::vector<TrailerParams<Scalar>> t;
    for (int i = 0; i < n; ++i) t.push_back(trailer());
    return Vehicle<Scalar>(
        TractorParams<Scalar>{uniform(Scalar(0.02), Scalar(0.2)), uniform(Scalar(0.1), Scalar(0.8)),
                              max_wheel_speed},
        t);
  }
  JointVector<Scalar, kDynamic> joints(int n, Scalar range = Scalar(1.4)) {
    JointVector<Scalar, kDynamic> b(n);
    for (int i = 0; i < n; ++i) b[i] = uniform(-range, range);
    return b;
  }

  std::uint64_t seed_ = seed();
  std::mt19937_64 rng_{seed_};
};

using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Properties, Scalars);

TYPED_TEST(Properties, JointMatrixTimesInverseIsIdentity) {
  using S = TypeParam;
  SCOPED_TRACE("seed " + std::to_string(this->seed_));
  for (int k = 0; k < 10000; ++k) {
    const TrailerParams<S> p = this->trailer();
    const S beta = this->uniform(S(-3.14), S(3.14));
    const Mat2<S> I = joint_matrix(p, beta) * inverse_joint_matrix(p, beta);
    // Entries of J^-1 reach L / |L_h| ~ 50, so the error scales with it.
    const S scale = S(1) + p.length / std::abs(p.hitch_offset);
    ASSERT_LE((I - Mat2<S>::Identity()).cwiseAbs().maxCoeff(), this->tol() * scale * scale)
        << "k " << k;
  }
}

TYPED_TEST(Properties, ForwardThenBackwardPropagationRoundTrips) {
  using S = TypeParam;
  SCOPED_TRACE("seed " + std::to_string(this->seed_));
  for (int k = 0; k < 2000; ++k) {
    const int n = 1 + k % 5;
    const Vehicle<S> v = this->vehicle(n);
    const auto beta = this->joints(n);
    const Velocity<S> u0(this->uniform(-2, 2), this->uniform(-1, 1));
    const Velocity<S> back =
        propagate_from_last_trailer(v, beta, propagate_from_tractor(v, beta, u0));
    // Each J^-1 J pair amplifies rounding by at most about its condition number.
    S cond = 1;
    for (int i = 0; i < n; ++i)
      cond *= S(1) + v.lengths()[i] / std::abs(v.hitch_offsets()[i]) + v.lengths()[i];
    ASSERT_LE((back - u0).norm(), this->tol() * cond * (S(1) + u0.norm())) << "k " << k;
  }
}

TYPED_TEST(Properties, InnerLoopDeliversPhiToTheLastTrailer) {
  // Eq. 22, through the controller's step with the model equal to the vehicle and no scaling.
  using S = TypeParam;
  SCOPED_TRACE("seed " + std::to_string(this->seed_));
  for (int k = 0; k < 2000; ++k) {
    const int n = 1 + k % 4;
    const Vehicle<S> v = this->vehicle(n);
    ControllerParams<S> p;
    p.vfo.task = Task::tracking;
    p.vfo.sigma = k % 2 ? S(1) : S(-1);
    CascadedVfoController<S> c(v, p);
    ReferenceSample<S> r;
    r.posture = {this->uniform(-3, 3), this->uniform(-1, 1), this->uniform(-1, 1)};
    r.velocity = {this->uniform(-0.2, 0.2), this->uniform(-0.2, 0.2)};
    const auto beta = this->joints(n);
    const ControlOutput<S> out = c.step(
        r, Posture<S>{this->uniform(-3, 3), this->uniform(-1, 1), this->uniform(-1, 1)}, beta);
    ASSERT_EQ(out.status, ControlStatus::ok);
    const Velocity<S> uN = propagate_from_tractor(v, beta, out.command);
    S cond = 1;
    for (int i = 0; i < n; ++i)
      cond *= S(1) + v.lengths()[i] / std::abs(v.hitch_offsets()[i]) + v.lengths()[i];
    ASSERT_LE((uN - out.phi).norm(), this->tol() * cond * (S(1) + out.phi.norm())) << "k " << k;
  }
}

TYPED_TEST(Properties, ScalingKeepsCurvatureAndTheWheelBound) {
  using S = TypeParam;
  SCOPED_TRACE("seed " + std::to_string(this->seed_));
  for (int k = 0; k < 20000; ++k) {
    const TractorParams<S> t{this->uniform(S(0.02), S(0.2)), this->uniform(S(0.1), S(0.8)),
                             this->uniform(S(1), S(20))};
    const Velocity<S> u(this->uniform(-50, 50), this->uniform(-5, 5));
    const ScaledCommand<S> s = scale_command(t, u);
    // |omega_R|, |omega_L| <= omega_w,max, up to the rounding of one division.
    const S bound = t.max_wheel_speed * (S(1) + S(4) * Constants<S>::epsilon());
    ASSERT_LE(std::abs(s.wheels.right), bound) << "k " << k;
    ASSERT_LE(std::abs(s.wheels.left), bound) << "k " << k;
    const WheelSpeeds<S> w = wheel_speeds(t, s.command);
    ASSERT_NEAR(w.right, s.wheels.right, this->tol() * (S(1) + std::abs(w.right)));
    // Same direction and sense: u_0s = k_s u_0c with k_s in (0, 1].
    ASSERT_GT(s.scale, S(0));
    ASSERT_LE(s.scale, S(1));
    ASSERT_LE(std::abs(s.command[0] * u[1] - s.command[1] * u[0]),
              this->tol() * (S(1) + u.squaredNorm()));
    ASSERT_GE(s.command.dot(u), S(0));
  }
}

TYPED_TEST(Properties, SegmentGeometryKeepsEveryHitchDistance) {
  using S = TypeParam;
  SCOPED_TRACE("seed " + std::to_string(this->seed_));
  for (int k = 0; k < 2000; ++k) {
    const int n = 1 + k % 6;
    const Vehicle<S> v = this->vehicle(n);
    StateVector<S, kDynamic> q(n + 3);
    q.head(n) = this->joints(n, S(3));
    q.tail(3) << this->uniform(-10, 10), this->uniform(-5, 5), this->uniform(-5, 5);
    std::vector<SegmentPose<S>> poses(n + 1);
    segment_poses(v, q, poses);
    for (int i = 1; i <= n; ++i) {
      const Vec2<S> Pi(poses[i].posture.x, poses[i].posture.y);
      const Vec2<S> Pp(poses[i - 1].posture.x, poses[i - 1].posture.y);
      const S L = v.lengths()[i - 1], Lh = v.hitch_offsets()[i - 1];
      const S eps = S(64) * Constants<S>::epsilon() * (S(10) + Pi.norm());
      ASSERT_NEAR((poses[i].hitch - Pi).norm(), L, eps);
      ASSERT_NEAR((poses[i].hitch - Pp).norm(), std::abs(Lh), eps);
      // Eq. 6: beta_i = theta_(i-1) - theta_i.
      ASSERT_NEAR(poses[i - 1].posture.theta - poses[i].posture.theta, q[i - 1], eps);
    }
  }
}

TYPED_TEST(Properties, StateDerivativeMatchesTheMovingGeometry) {
  // Nonholonomic check of Eq. 10 against the geometry: over a tiny step every segment's axle
  // midpoint moves along its own heading (no side slip) and the tractor moves at u_0.
  using S = double;  // finite differences need double; the float path is the same template
  SCOPED_TRACE("seed " + std::to_string(this->seed_));
  std::mt19937_64 rng(this->seed_);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < 300; ++k) {
    const int n = 1 + k % 4;
    std::vector<TrailerParams<S>> t;
    for (int i = 0; i < n; ++i)
      t.push_back({0.3 + 0.2 * U(rng), (U(rng) < 0 ? -1 : 1) * (0.05 + 0.04 * U(rng))});
    const Vehicle<S> v(TractorParams<S>{}, t);
    StateVector<S, kDynamic> q(n + 3);
    for (int i = 0; i < n + 3; ++i) q[i] = U(rng);
    const Velocity<S> u0(U(rng), U(rng));
    const S h = 1e-6;
    StateVector<S, kDynamic> q2 = q + h * state_derivative(v, q, u0);
    std::vector<SegmentPose<S>> a(n + 1), b(n + 1);
    segment_poses(v, q, a);
    segment_poses(v, q2, b);
    for (int i = 0; i <= n; ++i) {
      const Vec2<S> d((b[i].posture.x - a[i].posture.x) / h, (b[i].posture.y - a[i].posture.y) / h);
      const Vec2<S> normal(-std::sin(a[i].posture.theta), std::cos(a[i].posture.theta));
      ASSERT_NEAR(d.dot(normal), 0.0, 1e-4) << "segment " << i << ", k " << k;
    }
    const Vec2<S> d0((b[0].posture.x - a[0].posture.x) / h, (b[0].posture.y - a[0].posture.y) / h);
    ASSERT_NEAR(d0.dot(Vec2<S>(std::cos(a[0].posture.theta), std::sin(a[0].posture.theta))), u0[1],
                1e-4);
    ASSERT_NEAR((b[0].posture.theta - a[0].posture.theta) / h, u0[0], 1e-4);
  }
}

}  // namespace
