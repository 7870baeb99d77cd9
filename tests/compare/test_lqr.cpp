// The LQR comparator (compare/lqr.hpp): its linearisation, its Riccati sweep, its closed loop and
// its refusals.
#include "compare_test_support.hpp"

#include <ntrailer/compare/lqr.hpp>
#include <ntrailer/core/error.hpp>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cstdio>
#include <random>

namespace ntrailer {
namespace {

using test::e2a;

// The RK4 map of Eq. 10 with the core's integrator (kinematics.hpp), independent of the
// AutoDiff code under test.
Eigen::VectorXd rk4_map(const Vehicle<double>& v, Eigen::VectorXd q, const Velocity<double>& u,
                        double h) {
  Rk4Workspace<double, kDynamic> w(v.trailer_count());
  rk4_step(v, q, u, h, w);
  return q;
}

// A against central differences: (F(q + eps e_j, u) - F(q - eps e_j, u)) / (2 eps) has error
// O(eps^2) ~ 1e-10 for eps = 1e-5 (F is smooth, its third derivatives O(1) here), plus rounding
// ~ 1e-16 / 1e-5 = 1e-11; 1e-7 leaves room for both.
TEST(LqrLinearization, MatchesCentralDifferencesOfTheRk4Map) {
  const unsigned seed = 20261218;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-0.8, 0.8), pos(-2, 2), omega(-1, 1), vel(-0.2, 0.2);
  constexpr double eps = 1e-5, tol = 1e-7, h = 0.05;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 4;
    const Vehicle<double> v = e2a(n, trial % 2 ? 1.0 : -1.0);
    Eigen::VectorXd q(n + 3);
    for (int i = 0; i < n + 1; ++i) q[i] = angle(rng);
    q[n + 1] = pos(rng);
    q[n + 2] = pos(rng);
    const Velocity<double> u{omega(rng), vel(rng)};
    const DiscreteLinearization lin = linearize_rk4(v, q, u, h);
    SCOPED_TRACE("seed " + std::to_string(seed) + ", trial " + std::to_string(trial));
    EXPECT_LT((lin.next - rk4_map(v, q, u, h)).cwiseAbs().maxCoeff(), 1e-14);
    for (int j = 0; j < n + 3; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += eps;
      qm[j] -= eps;
      const Eigen::VectorXd fd = (rk4_map(v, qp, u, h) - rk4_map(v, qm, u, h)) / (2 * eps);
      EXPECT_LT((lin.A.col(j) - fd).cwiseAbs().maxCoeff(), tol) << "column " << j;
    }
    for (int j = 0; j < 2; ++j) {
      Velocity<double> up = u, um = u;
      up[j] += eps;
      um[j] -= eps;
      const Eigen::VectorXd fd = (rk4_map(v, q, up, h) - rk4_map(v, q, um, h)) / (2 * eps);
      EXPECT_LT((lin.B.col(j) - fd).cwiseAbs().maxCoeff(), tol) << "input " << j;
    }
  }
}

// On a straight line at constant speed the error dynamics are time-invariant (the error is in
// the reference's frame, beta_r = 0, u_0r = [0, v]): the backward sweep is value iteration on
// the DARE, so K_0 of a long horizon is the DARE gain K = (R + B'PB)^-1 B'PA, where P solves
// P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA. The test iterates riccati_step to a fixed point, checks
// that fixed point's DARE residual, and compares the controller's K_0 with its gain.
TEST(LqrRiccati, GainOnALineConvergesToTheDareSolution) {
  for (const double sigma : {1.0, -1.0}) {
    const int n = 3;
    const Vehicle<double> v = e2a(n);
    const TimedReference ref(Reference<double>(test::line()), sigma);
    const LqrParams p;
    const double T = 0.01;
    LqrController lqr(v, p, ref, T, 200);
    // The reference chain on a line: straight joints, the tractor at the trailer's speed.
    EXPECT_LT(lqr.reference_joints(0).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(lqr.reference_input(0)[1], sigma * 0.05, 1e-12);
    EXPECT_NEAR(lqr.reference_input(0)[0], 0, 1e-12);

    Eigen::VectorXd q_r = Eigen::VectorXd::Zero(n + 3);
    q_r[n] = sigma > 0 ? 0 : Constants<double>::pi();
    const DiscreteLinearization lin = linearize_rk4(v, q_r, lqr.reference_input(0), T);
    // Heading 0 (sigma = +1) or pi (-1): the reference frame is the world's, or turned by pi.
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n + 3, n + 3);
    if (sigma < 0) F.bottomRightCorner(2, 2) *= -1;
    const Eigen::MatrixXd A = F * lin.A * F, B = F * lin.B;
    Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n + 3, n + 3);
    Q.diagonal() << p.q_joint, p.q_joint, p.q_joint, p.q_orientation, p.q_position, p.q_position;
    const Eigen::MatrixXd R = Eigen::Vector2d(p.r_omega, p.r_v).asDiagonal();
    Eigen::MatrixXd P = p.terminal_weight * Q;
    RiccatiStep rs;
    for (int k = 0; k < 200000; ++k) {
      rs = riccati_step(A, B, Q, R, P);
      if ((rs.P - P).norm() <= 1e-12 * rs.P.norm()) break;
      P = rs.P;
    }
    P = rs.P;
    const Eigen::MatrixXd S = R + B.transpose() * P * B;
    const Eigen::MatrixXd residual =
        Q + A.transpose() * P * A - A.transpose() * P * B * S.inverse() * B.transpose() * P * A - P;
    SCOPED_TRACE("sigma " + std::to_string(sigma));
    EXPECT_LT(residual.norm(), 1e-8 * P.norm());
    // The closed loop A - B K is stable (the DARE's stabilising solution).
    const Eigen::VectorXcd eig = (A - B * rs.K).eigenvalues();
    EXPECT_LT(eig.cwiseAbs().maxCoeff(), 1.0);
    // The controller's gain at t = 0, 200 s before the horizon, is the stationary one.
    EXPECT_LT((lqr.gain(0) - rs.K).norm(), 1e-6 * rs.K.norm()) << lqr.gain(0) << "\n" << rs.K;
    // Near the horizon it is not (the terminal cost is only Q): the sweep is really time-varying.
    EXPECT_GT((lqr.gain(lqr.steps() - 1) - rs.K).norm(), 1e-3 * rs.K.norm());
  }
}

struct Case {
  const char* name;
  int n;
  double sigma;
  bool circle;
};

class LqrClosedLoop : public ::testing::TestWithParam<Case> {};

constexpr double kDuration = 60, kSettle = 40;

// From 5 cm beside and 0.1 rad off the reference, with straight joints: after 25 s of the 40 s
// run the last trailer stays within 5 mm and 0.02 rad of the reference, forward (pulled) and
// backward (pushed), with wheel speeds within omega_w,max.
TEST_P(LqrClosedLoop, TracksFromAnOffsetStart) {
  const Case c = GetParam();
  const Vehicle<double> v = e2a(c.n);
  const TimedReference ref = c.circle ? TimedReference(Reference<double>(test::circle()), c.sigma)
                                      : TimedReference(Reference<double>(test::line()), c.sigma);
  LqrController lqr(v, LqrParams{}, ref, 0.01, kDuration);
  Eigen::VectorXd q0 = test::offset_start(ref, c.n, 0.1, 0.0, 0.05);
  q0.head(c.n) = lqr.reference_joints(0);
  const test::Tracking r = test::run(v, lqr, q0, kDuration, kSettle);
  std::printf("%s: max position error %.3g m, heading %.3g rad, wheel %.3g rad/s, joint %.3g\n",
              c.name, r.max_position_error, r.max_heading_error, r.max_wheel_speed,
              r.max_joint_angle);
  EXPECT_TRUE(r.all_ok);
  EXPECT_LT(r.max_position_error, 5e-3);
  EXPECT_LT(r.max_heading_error, 0.02);
  EXPECT_LE(r.max_wheel_speed, 6.0);
}

INSTANTIATE_TEST_SUITE_P(Cases, LqrClosedLoop,
                         ::testing::Values(Case{"line_forward_n1", 1, 1, false},
                                           Case{"line_backward_n1", 1, -1, false},
                                           Case{"line_forward_n3", 3, 1, false},
                                           Case{"line_backward_n3", 3, -1, false},
                                           Case{"circle_forward_n1", 1, 1, true},
                                           Case{"circle_backward_n1", 1, -1, true},
                                           Case{"circle_forward_n3", 3, 1, true},
                                           Case{"circle_backward_n3", 3, -1, true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(LqrRefusal, SetPointTaskWithItsReason) {
  const TimedReference set_point(Reference<double>(SetPoint<double>{{0, 1, 2}}), -1);
  try {
    LqrController lqr(e2a(1), LqrParams{}, set_point, 0.01, 10);
    FAIL() << "accepted a set-point";
  } catch (const InvalidParameter& e) {
    EXPECT_STREQ(e.what(),
                 "lqr cannot do the set-point task: no smooth static feedback stabilises a "
                 "nonholonomic vehicle at a point (Brockett); give a path to the goal "
                 "(controller.task: path)");
    EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
  }
}

TEST(LqrParamsCheck, EachRuleWithItsMessage) {
  const TimedReference ref(Reference<double>(test::line()), 1);
  auto message = [&](const LqrParams& p, double T = 0.01, double H = 10) -> std::string {
    try {
      LqrController lqr(e2a(1), p, ref, T, H);
    } catch (const InvalidParameter& e) {
      return e.what();
    }
    return "accepted";
  };
  LqrParams p;
  p.q_position = -1;
  EXPECT_EQ(message(p), "controller.lqr.q_position: must be a finite number >= 0 (got -1)");
  p = {};
  p.q_orientation = std::nan("");
  EXPECT_EQ(message(p), "controller.lqr.q_orientation: must be a finite number >= 0 (got nan)");
  p = {};
  p.q_joint = -0.5;
  EXPECT_EQ(message(p), "controller.lqr.q_joint: must be a finite number >= 0 (got -0.5)");
  p = {};
  p.r_omega = 0;
  EXPECT_EQ(message(p), "controller.lqr.r_omega: must be a finite number > 0 (got 0)");
  p = {};
  p.r_v = Constants<double>::infinity();
  EXPECT_EQ(message(p), "controller.lqr.r_v: must be a finite number > 0 (got inf)");
  p = {};
  p.terminal_weight = -2;
  EXPECT_EQ(message(p), "controller.lqr.terminal_weight: must be a finite number >= 0 (got -2)");
  EXPECT_EQ(message({}, 0), "simulation.control_period: must be a finite number > 0 (got 0)");
  EXPECT_EQ(message({}, 0.01, -1), "simulation.duration: must be a finite number > 0 (got -1)");
  EXPECT_EQ(message({}, 1e-6, 1e3),
            "simulation.duration: must not exceed 2000000 control periods for the lqr "
            "controller (got 1000)");
  EXPECT_EQ(message({}), "accepted");
}

// A NaN or an infinity anywhere in the inputs, or a beta of the wrong size: zero command,
// invalid_input.
TEST(LqrStep, NonFiniteInputGivesInvalidInputAndZeroCommand) {
  const TimedReference ref(Reference<double>(test::circle()), -1);
  LqrController lqr(e2a(2), LqrParams{}, ref, 0.01, 10);
  const double nan = std::nan(""), inf = Constants<double>::infinity();
  const Eigen::Vector2d beta(0.1, -0.1);
  const Posture<double> q{3, 0.5, 0.01};
  ASSERT_EQ(lqr.step(1, q, beta).control.status, ControlStatus::ok);
  ASSERT_NE(lqr.step(1, q, beta).control.command.norm(), 0);
  const auto expect_invalid = [](const LoopStep<double>& s) {
    EXPECT_EQ(s.control.status, ControlStatus::invalid_input);
    EXPECT_EQ(s.control.command, Velocity<double>::Zero());
    EXPECT_EQ(s.control.wheels.right, 0);
    EXPECT_EQ(s.control.wheels.left, 0);
  };
  expect_invalid(lqr.step(nan, q, beta));
  expect_invalid(lqr.step(1, {nan, 0.5, 0}, beta));
  expect_invalid(lqr.step(1, {3, inf, 0}, beta));
  expect_invalid(lqr.step(1, {3, 0.5, -inf}, beta));
  expect_invalid(lqr.step(1, q, Eigen::Vector2d(nan, 0)));
  expect_invalid(lqr.step(1, q, Eigen::Vector3d(0, 0, 0)));
}

// Far off the reference the LQR's linear law asks for far more than the wheels give: the
// scaling (Eq. 38-40) keeps |omega_R|, |omega_L| <= omega_w,max exactly, on a seeded campaign.
TEST(LqrStep, WheelLimitHoldsFarFromTheReference) {
  const unsigned seed = 77;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), pos(-3, 3), t(0, 20);
  const Vehicle<double> v = e2a(3);
  const TimedReference ref(Reference<double>(test::circle()), -1);
  LqrController lqr(v, LqrParams{}, ref, 0.01, 20);
  int saturated = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d beta(angle(rng), angle(rng), angle(rng));
    const LoopStep<double> s =
        lqr.step(std::round(t(rng) * 100) / 100, {4 * angle(rng), pos(rng), pos(rng)}, beta);
    ASSERT_EQ(s.control.status, ControlStatus::ok) << "seed " << seed << ", draw " << i;
    ASSERT_LE(std::abs(s.control.wheels.right), 6.0) << "seed " << seed << ", draw " << i;
    ASSERT_LE(std::abs(s.control.wheels.left), 6.0) << "seed " << seed << ", draw " << i;
    saturated += s.control.saturated;
  }
  EXPECT_GT(saturated, 1000);  // the campaign does reach the limit
}

}  // namespace
}  // namespace ntrailer
