// The VFO outer loop (Eq. 23-32), worked by hand, and the stop rule (Eq. 43).
#include <ntrailer/core/vfo.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {
using namespace ntrailer;

TEST(Vfo, TrackingKnownAnswer) {
  // q_N = (0, 0, 0); reference p_r = (1, 1), p_r' = (1, 0), p_r'' = (0, 1), theta_r = 0.2;
  // k_p = 1, k_a = 2, sigma = +1, epsilon = 0.
  //   e = [F(0.2), 1, 1];  h* = k_p e* + v_r* = (2, 1);  g = (1, 0);  phi_v = h*.g = 2
  //   theta_a = atan2(1, 2) = 0.4636476090008061
  //   h*' = k_p (v_r* - phi_v g) + (v_r*)' = (1 - 2, 0) + (0, 1) = (-1, 1)
  //   theta_a' = (h_y' h_x - h_y h_x') / |h*|^2 = (1*2 - 1*(-1)) / 5 = 0.6
  //   h_a = k_a (theta_a - theta_N) + theta_a' = 0.9272952180016122 + 0.6
  VfoParams<double> p;
  p.task = Task::tracking;
  p.sigma = 1;
  ReferenceSample<double> r;
  r.posture = {0.2, 1, 1};
  r.velocity = {1, 0};
  r.acceleration = {0, 1};
  VfoMemory<double> m;
  const VfoOutput<double> out = vfo_control(p, r, Posture<double>{0, 0, 0}, m);
  EXPECT_NEAR(out.error[0], 0.2, 1e-15);
  EXPECT_NEAR(out.h_star.x(), 2.0, 1e-15);
  EXPECT_NEAR(out.h_star.y(), 1.0, 1e-15);
  EXPECT_NEAR(out.theta_a, 0.4636476090008061, 1e-15);
  EXPECT_NEAR(out.theta_a_dot, 0.6, 1e-15);
  EXPECT_NEAR(out.phi[0], 1.5272952180016122, 1e-15);
  EXPECT_NEAR(out.phi[1], 2.0, 1e-15);
  EXPECT_FALSE(out.in_envelope);
  EXPECT_TRUE(m.has_theta_a);
}

TEST(Vfo, SetPointBackwardKnownAnswer) {
  // q_N = (0, 0, 0), q_r = (0, -1, 0.5), sigma = -1, k_p = 1, k_a = 2, eta = 0.5.
  //   e* = (-1, 0.5), ||e*|| = sqrt(1.25)
  //   v_v* = -eta sigma ||e*|| (cos 0, sin 0) = (0.5 sqrt(1.25), 0)          (Eq. 32)
  //   h* = e* + v_v* = (-1 + 0.5590169943749474, 0.5) = (-0.4409830056250526, 0.5)
  //   phi_v = h*.g = -0.4409830056250526 (backward)
  //   theta_a = atan2(-0.5, 0.4409830056250526) = -0.8479... on the branch nearest 0
  //   e*' = -phi_v g = (0.4409830056250526, 0)
  //   d||e*||/dt = e*.e*' / ||e*|| = -0.4409830056250526 / 1.118033988749895
  //   h*' = e*' - eta sigma d||e*||/dt (1, 0)
  VfoParams<double> p;
  p.eta = 0.5;
  const ReferenceSample<double> r = ReferenceSample<double>::set_point(0, -1, 0.5);
  VfoMemory<double> m;
  const VfoOutput<double> out = vfo_control(p, r, Posture<double>{0, 0, 0}, m);
  const double n = std::sqrt(1.25), hx = -1 + 0.5 * n, hy = 0.5;
  EXPECT_NEAR(out.h_star.x(), hx, 1e-15);
  EXPECT_NEAR(out.phi[1], hx, 1e-15);
  const double theta_a = std::atan2(-hy, -hx);
  EXPECT_NEAR(out.theta_a, theta_a, 1e-15);
  const double ex_dot = -hx, n_dot = (-1 * ex_dot) / n;
  const double hx_dot = ex_dot + 0.5 * n_dot, hy_dot = 0;
  const double theta_a_dot = (hy_dot * hx - hy * hx_dot) / (hx * hx + hy * hy);
  EXPECT_NEAR(out.theta_a_dot, theta_a_dot, 1e-15);
  EXPECT_NEAR(out.phi[0], 2 * theta_a + theta_a_dot, 1e-14);
}

TEST(Vfo, BranchFollowsThePreviousThetaA) {
  // Remembered theta_a = 3.1; raw atan2 = -3.1 is 2 pi - 6.2 away: the new value is
  // 3.1 + F(-3.1 - 3.1) = 2 pi - 3.1, continuous, not -3.1.
  VfoParams<double> p;
  p.task = Task::tracking;
  p.sigma = 1;
  ReferenceSample<double> r;
  r.posture = {0, std::cos(-3.1), std::sin(-3.1)};  // e* along -3.1
  VfoMemory<double> m{3.1, true};
  const VfoOutput<double> out = vfo_control(p, r, Posture<double>{3.0, 0, 0}, m);
  EXPECT_NEAR(out.theta_a, 2 * Constants<double>::pi() - 3.1, 1e-12);
  EXPECT_NEAR(m.theta_a, out.theta_a, 0.0);
}

TEST(Vfo, EnvelopeHoldsThetaA) {
  // ||h*|| <= epsilon: theta_a keeps its last value, theta_a' = 0 (Remark 1); before any value
  // it is theta_N.
  VfoParams<double> p;
  p.task = Task::tracking;
  p.epsilon = 0.02;
  ReferenceSample<double> r;
  r.posture = {0, 0.001, 0.0};
  VfoMemory<double> fresh;
  const VfoOutput<double> a = vfo_control(p, r, Posture<double>{0.7, 0, 0}, fresh);
  EXPECT_TRUE(a.in_envelope);
  EXPECT_EQ(a.theta_a, 0.7);
  EXPECT_EQ(a.theta_a_dot, 0.0);
  EXPECT_NEAR(a.phi[0], 0.0, 0.0);  // k_a (theta_N - theta_N) + 0
  VfoMemory<double> held{1.25, true};
  const VfoOutput<double> b = vfo_control(p, r, Posture<double>{0.7, 0, 0}, held);
  EXPECT_EQ(b.theta_a, 1.25);
  EXPECT_NEAR(b.phi[0], 2 * (1.25 - 0.7), 1e-15);
}

TEST(StopRule, WeightedNormEq17) {
  // W = diag{w, 1, 1}: ||W e|| = sqrt((w e_theta)^2 + e_x^2 + e_y^2); with w = 0.1,
  // e = (1, 0.003, 0.004): sqrt(0.01 + 0.000025) = 0.10012...
  const Vec3<double> e(1, 0.003, 0.004);
  EXPECT_NEAR(weighted_error_norm(e, 0.1), std::sqrt(0.01 + 0.000025), 1e-15);
  EXPECT_TRUE(within_precision(Vec3<double>(0, 0.012, 0.016), 0.1, 0.02));  // norm exactly 0.02
  EXPECT_FALSE(within_precision(Vec3<double>(0, 0.012, 0.0161), 0.1, 0.02));
}

}  // namespace
