// Reference trajectories: closed-form derivatives against finite differences, continuity of
// theta_r, and the unicycle velocities (Eq. 15).
#include <ntrailer/reference/reference.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {
using namespace ntrailer;

template <typename Curve>
void expect_derivatives_match_finite_differences(const Curve& c) {
  // Central differences: error O(h^2) ~ 1e-10 for h = 1e-5 on these smooth curves.
  const double h = 1e-5;
  for (double t = 0; t < 70; t += 1.37) {
    const CurvePoint<double> p = c.evaluate(t), a = c.evaluate(t - h), b = c.evaluate(t + h);
    EXPECT_TRUE(p.velocity.isApprox((b.position - a.position) / (2 * h), 1e-8)) << t;
    EXPECT_TRUE(p.acceleration.isApprox((b.velocity - a.velocity) / (2 * h), 1e-7)) << t;
  }
}

TEST(Ellipse, DerivativesAndTheShapeOfE3) {
  const EllipseTrajectory<double> e{0.6, 0.4, 0.1, 0.3, 1.0, -2.0};
  expect_derivatives_match_finite_differences(e);
  const CurvePoint<double> p = e.evaluate(0.0);  // phase 0.3: (cx + ax cos 0.3, cy + ay sin 0.3)
  EXPECT_NEAR(p.position.x(), 1.0 + 0.6 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(p.position.y(), -2.0 + 0.4 * std::sin(0.3), 1e-15);
}

TEST(Lissajous, DerivativesAndTheShapeOfE4) {
  const LissajousTrajectory<double> l{0.6, 0.6, 0.2, 0.1, 0.1, -0.2, 0.5, 0.5};
  expect_derivatives_match_finite_differences(l);
  const LissajousTrajectory<double> e4{};
  // The eight crosses itself at the centre at t = 0 and t = 10 pi.
  EXPECT_NEAR(e4.evaluate(0).position.norm(), 0.0, 1e-15);
  EXPECT_NEAR(e4.evaluate(10 * Constants<double>::pi()).position.norm(), 0.0, 1e-15);
}

TEST(ReferenceSampler, ThetaIsContinuousOverManyLaps) {
  // A circle-like ellipse turns by 2 pi every 2 pi / omega seconds; over 5 laps theta_r grows
  // by 10 pi without a jump larger than omega T_p (plus rounding).
  const double omega = 0.5, dt = 0.01;
  ReferenceSampler<double> s(EllipseTrajectory<double>{1, 1, omega}, 1.0);
  double prev = s.sample(0).posture.theta;
  const double first = prev;
  const double laps = 5, end = laps * 2 * Constants<double>::pi() / omega;
  for (double t = dt; t <= end + 1e-9; t += dt) {
    const double th = s.sample(t).posture.theta;
    ASSERT_LT(std::abs(th - prev), omega * dt * 1.01) << t;
    prev = th;
  }
  EXPECT_NEAR(prev - first, laps * 2 * Constants<double>::pi(), 1e-3);
}

TEST(ReferenceSampler, BackwardStrategyFlipsTheHeading) {
  // sigma = -1: theta_r = Atan2c(-y', -x'): the trailer faces away from the direction of travel.
  ReferenceSampler<double> fwd(LissajousTrajectory<double>{}, 1.0),
      bwd(LissajousTrajectory<double>{}, -1.0);
  const double a = fwd.sample(0).posture.theta, b = bwd.sample(0).posture.theta;
  EXPECT_NEAR(std::abs(wrap_to_pi(a - b)), Constants<double>::pi(), 1e-12);
  EXPECT_NEAR(a, std::atan2(0.06, 0.12), 1e-15);
}

TEST(UnicycleVelocity, Eq15OnACircle) {
  // x = R cos(w t), y = R sin(w t): v_r = sigma R w, omega_r = w (curvature 1/R times speed).
  const EllipseTrajectory<double> c{2.0, 2.0, 0.25};
  const Velocity<double> u = unicycle_velocity(c.evaluate(3.0), -1.0);
  EXPECT_NEAR(u[0], 0.25, 1e-15);
  EXPECT_NEAR(u[1], -0.5, 1e-15);
}

TEST(SetPointReference, HasNoVelocity) {
  ReferenceSampler<double> s(SetPoint<double>{{1.0, 2.0, 3.0}}, -1.0);
  const ReferenceSample<double> r = s.sample(5.0);
  EXPECT_EQ(r.posture.theta, 1.0);
  EXPECT_EQ(r.posture.x, 2.0);
  EXPECT_EQ(r.velocity.norm(), 0.0);
}

}  // namespace
