// Joint matrices (Eq. 8-9), propagation (Eq. 11-12), the state derivative (Eq. 10), RK4 and the
// segment geometry, on cases whose answer follows from the mechanism itself.
#include <ntrailer/core/kinematics.hpp>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include <array>
#include <vector>

namespace {
using namespace ntrailer;

constexpr double kL = 0.229, kLh = 0.048;
constexpr double kPi = Constants<double>::pi();

Vehicle<double> one_trailer(double L = kL, double Lh = kLh) {
  return Vehicle<double>(TractorParams<double>{}, std::vector<TrailerParams<double>>{{L, Lh}});
}

TEST(JointMatrix, StraightChainSpinningTractor) {
  // beta = 0, tractor turning in place (omega_0 = 1, v_0 = 0): the hitch, L_h behind the axle,
  // moves sideways at L_h omega_0 opposite to the turn, so the trailer turns the other way at
  // -L_h / L omega_0 and does not advance: u_1 = [-L_h/L, 0].
  const Mat2<double> J = joint_matrix(TrailerParams<double>{kL, kLh}, 0.0);
  const Velocity<double> u1 = J * Velocity<double>(1, 0);
  EXPECT_NEAR(u1[0], -kLh / kL, 1e-15);
  EXPECT_NEAR(u1[1], 0.0, 1e-15);
  // Driving straight (v_0 = 1): the trailer follows at the same speed without turning.
  const Velocity<double> u2 = J * Velocity<double>(0, 1);
  EXPECT_NEAR(u2[0], 0.0, 1e-15);
  EXPECT_NEAR(u2[1], 1.0, 1e-15);
}

TEST(JointMatrix, PerpendicularTrailer) {
  // beta = pi/2: the tractor's v_0 pushes the hitch across the trailer, which turns at v_0 / L
  // without advancing; the tractor's omega_0 moves the hitch along the trailer axis, so the
  // trailer advances at L_h omega_0: J = [[0, 1/L], [L_h, 0]].
  const Mat2<double> J = joint_matrix(TrailerParams<double>{kL, kLh}, kPi / 2);
  EXPECT_NEAR(J(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(J(0, 1), 1 / kL, 1e-15);
  EXPECT_NEAR(J(1, 0), kLh, 1e-15);
  EXPECT_NEAR(J(1, 1), 0.0, 1e-15);
}

TEST(JointMatrix, InverseIsEq9AndInvertsEq8) {
  // det J = -(L_h/L) cos^2 - (L_h/L) sin^2 = -L_h/L, so J^-1 = adj(J) / det = Eq. 9.
  const TrailerParams<double> p{kL, -0.008};
  for (double beta : {-3.0, -1.2, 0.0, 0.4, 2.9}) {
    const Mat2<double> J = joint_matrix(p, beta), Ji = inverse_joint_matrix(p, beta);
    EXPECT_NEAR(J.determinant(), -p.hitch_offset / p.length, 1e-14);
    EXPECT_TRUE((J * Ji).isApprox(Mat2<double>::Identity(), 1e-13));
    EXPECT_TRUE(Ji.isApprox(J.inverse(), 1e-12));
  }
}

TEST(Propagation, ThreeTrailersStraightLine) {
  // All joints straight: a tractor turning in place makes trailer i turn at (-L_h/L)^i omega_0.
  const std::vector<TrailerParams<double>> t(3, {kL, kLh});
  const Vehicle<double> v(TractorParams<double>{}, t);
  const Eigen::Vector3d beta = Eigen::Vector3d::Zero();
  const Velocity<double> uN = propagate_from_tractor(v, beta, Velocity<double>(1, 0));
  EXPECT_NEAR(uN[0], std::pow(-kLh / kL, 3), 1e-15);
  EXPECT_NEAR(uN[1], 0.0, 1e-15);
  const Velocity<double> u0 = propagate_from_last_trailer(v, beta, uN);
  EXPECT_NEAR(u0[0], 1.0, 1e-13);
  EXPECT_NEAR(u0[1], 0.0, 1e-13);
}

TEST(StateDerivative, Eq10OnOneTrailer) {
  // q = [beta_1, theta_1, x_1, y_1] = [pi/2, 0, 0, 0], u_0 = [0, 1]: by the perpendicular case
  // omega_1 = 1/L and v_1 = 0, so beta_1' = omega_0 - omega_1 = -1/L, theta_1' = 1/L and the
  // guidance point stands still.
  const Vehicle<double> v = one_trailer();
  StateVector<double, kDynamic> q(4);
  q << kPi / 2, 0, 0, 0;
  const auto qdot = state_derivative(v, q, Velocity<double>(0, 1));
  EXPECT_NEAR(qdot[0], -1 / kL, 1e-14);
  EXPECT_NEAR(qdot[1], 1 / kL, 1e-14);
  EXPECT_NEAR(qdot[2], 0.0, 1e-15);
  EXPECT_NEAR(qdot[3], 0.0, 1e-15);
}

TEST(Rk4, StraightDrivingIsExact) {
  // A straight chain driven straight stays straight and moves at v_0: x_N(t) = x_N(0) + v t
  // along theta_N.
  const Vehicle<double> v = one_trailer();
  StateVector<double, kDynamic> q(4);
  q << 0, 0.3, 1, 2;
  Rk4Workspace<double, kDynamic> w(1);
  for (int k = 0; k < 100; ++k) rk4_step(v, q, Velocity<double>(0, 0.2), 0.01, w);
  EXPECT_NEAR(q[0], 0.0, 1e-15);
  EXPECT_NEAR(q[1], 0.3, 1e-15);
  // 100 steps, 4 stages each: rounding only, a few 1e-14.
  EXPECT_NEAR(q[2], 1 + 0.2 * std::cos(0.3), 1e-13);
  EXPECT_NEAR(q[3], 2 + 0.2 * std::sin(0.3), 1e-13);
}

TEST(Rk4, FourthOrderConvergence) {
  // Halving h divides the error of RK4 by about 2^4 = 16 (reference: h/64).
  const std::vector<TrailerParams<double>> t(2, {kL, kLh});
  const Vehicle<double> v(TractorParams<double>{}, t);
  StateVector<double, kDynamic> q0(5);
  q0 << 0.3, -0.2, 0.5, 0, 0;
  const Velocity<double> u(0.8, -0.1);
  auto run = [&](int steps) {
    StateVector<double, kDynamic> q = q0;
    Rk4Workspace<double, kDynamic> w(2);
    for (int k = 0; k < steps; ++k) rk4_step(v, q, u, 2.0 / steps, w);
    return q;
  };
  const auto exact = run(1024);
  const double e1 = (run(16) - exact).norm(), e2 = (run(32) - exact).norm();
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
}

TEST(SegmentPoses, StraightChainLiesOnALine) {
  // beta = 0, theta_N = 0, P_N at the origin: trailer i's hitch is L ahead of its axle and the
  // preceding axle L_h ahead of the hitch, so P_(N-k) = k (L + L_h) along x.
  const std::vector<TrailerParams<double>> t(3, {kL, kLh});
  const Vehicle<double> v(TractorParams<double>{}, t);
  StateVector<double, kDynamic> q = StateVector<double, kDynamic>::Zero(6);
  std::array<SegmentPose<double>, 4> poses;
  segment_poses(v, q, poses);
  for (int i = 0; i <= 3; ++i) {
    EXPECT_NEAR(poses[i].posture.x, (3 - i) * (kL + kLh), 1e-15);
    EXPECT_NEAR(poses[i].posture.y, 0.0, 1e-15);
    EXPECT_NEAR(poses[i].posture.theta, 0.0, 1e-15);
  }
  EXPECT_NEAR(poses[3].hitch.x(), kL, 1e-15);
}

TEST(SegmentPoses, NegativeOffsetPutsTheHitchAheadOfTheAxle) {
  // Footnote 1: L_h < 0 is in front of the preceding axle, so P_0 is |L_h| behind the hitch.
  const Vehicle<double> v = one_trailer(kL, -0.008);
  StateVector<double, kDynamic> q(4);
  q << kPi / 2, 0, 0, 0;  // tractor at theta_0 = pi/2 (pointing +y)
  std::array<SegmentPose<double>, 2> poses;
  segment_poses(v, q, poses);
  EXPECT_NEAR(poses[1].hitch.x(), kL, 1e-15);
  EXPECT_NEAR(poses[0].posture.theta, kPi / 2, 1e-15);
  EXPECT_NEAR(poses[0].posture.x, kL, 1e-15);
  EXPECT_NEAR(poses[0].posture.y, -0.008, 1e-15);
}

TEST(VehicleModel, Eq41Limits) {
  // omega_0,max = 2 r / b omega_w,max = 2 0.0293 / 0.15 6 = 2.344 rad/s and
  // v_0,max = r omega_w,max = 0.1758 m/s (the paper quotes 2.34 and 0.175).
  const Vehicle<double> v(TractorParams<double>{0.0293, 0.15, 6.0},
                          std::vector<TrailerParams<double>>{{kL, kLh}});
  EXPECT_NEAR(v.max_angular_velocity(), 2.3440, 1e-12);
  EXPECT_NEAR(v.max_linear_velocity(), 0.1758, 1e-12);
}

TEST(VehicleModel, ValidationNamesFieldIndexValueAndRule) {
  const std::vector<TrailerParams<double>> t{{kL, kLh}, {kL, 0.0}};
  try {
    Vehicle<double> v(TractorParams<double>{}, t);
    FAIL() << "accepted a zero hitch offset";
  } catch (const InvalidParameter& e) {
    EXPECT_STREQ(e.what(),
                 "trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)");
  }
  CheckResult why;
  EXPECT_FALSE(Vehicle<double>::create(TractorParams<double>{-1.0, 0.15}, t, &why));
  EXPECT_EQ(check_message(why, "vehicle."),
            "vehicle.tractor.wheel_radius: must be a finite number > 0 (got -1)");
  const std::vector<TrailerParams<double>> bad_length{{0.0, kLh}};
  EXPECT_FALSE(Vehicle<double>::create(TractorParams<double>{}, bad_length, &why));
  EXPECT_EQ(check_message(why), "trailers[0].length: must be a finite number > 0 (got 0)");
  // A fixed-N vehicle checks the count too.
  EXPECT_FALSE((Vehicle<double, 3>::create(TractorParams<double>{}, t, &why)));
  EXPECT_EQ(check_message(why),
            "trailers: must list exactly as many trailers as the compile-time N (got 2)");
}

}  // namespace
