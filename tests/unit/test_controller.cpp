// The cascaded controller as a whole: Eq. 20-22 through step(), statuses and safe commands.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/reference/reference.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace {
using namespace ntrailer;

ControllerParams<double> tracking_params() {
  ControllerParams<double> p;
  p.vfo.task = Task::tracking;
  p.vfo.sigma = -1;
  p.vfo.epsilon = 0.02;
  return p;
}

Vehicle<double> e4_vehicle(double max_wheel_speed = 10.0) {
  return Vehicle<double>(
      TractorParams<double>{0.0293, 0.15, max_wheel_speed},
      std::vector<TrailerParams<double>>{{0.229, 0.048}, {0.229, 0.048}, {0.229, 0.032}});
}

TEST(Controller, InnerLoopGivesTheLastTrailerPhiExactly) {
  // Eq. 22: J_N ... J_1 J_1^-1 ... J_N^-1 Phi = Phi when the model is the vehicle (unscaled).
  const Vehicle<double> v = e4_vehicle(std::numeric_limits<double>::infinity());
  CascadedVfoController<double> c(v, tracking_params());
  ReferenceSampler<double> ref(LissajousTrajectory<double>{}, -1.0);
  const Eigen::Vector3d beta(0.4, -0.7, 1.1);
  const ControlOutput<double> out = c.step(ref.sample(2.0), Posture<double>{3.0, 0.1, -0.2}, beta);
  ASSERT_EQ(out.status, ControlStatus::ok);
  EXPECT_EQ(out.scale, 1.0);
  const Velocity<double> uN = propagate_from_tractor(v, beta, out.command);
  EXPECT_NEAR(uN[0], out.phi[0], 1e-12 * (1 + std::abs(out.phi[0])));
  EXPECT_NEAR(uN[1], out.phi[1], 1e-12 * (1 + std::abs(out.phi[1])));
}

TEST(Controller, GoalReachedStopsTheTractor) {
  // Eq. 43: ||W e|| <= delta -> Phi = 0 and u_0 = 0.
  ControllerParams<double> p;  // set-point, delta = 0.02, w = sqrt(0.001)
  CascadedVfoController<double> c(e4_vehicle(), p);
  const ControlOutput<double> out = c.step(ReferenceSample<double>::set_point(0.3, 0.01, 0.0),
                                           Posture<double>{0, 0, 0}, Eigen::Vector3d::Zero());
  // ||We|| = sqrt((0.0316 * 0.3)^2 + 0.01^2) = 0.01378 <= 0.02
  EXPECT_EQ(out.status, ControlStatus::goal_reached);
  EXPECT_NEAR(out.weighted_error_norm, std::hypot(0.0316227766016838 * 0.3, 0.01), 1e-15);
  EXPECT_EQ(out.command, Velocity<double>::Zero());
}

TEST(Controller, NonFiniteMeasurementGivesZeroCommandAndStatus) {
  CascadedVfoController<double> c(e4_vehicle(), tracking_params());
  ReferenceSampler<double> ref(LissajousTrajectory<double>{}, -1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ControlOutput<double> a =
      c.step(ref.sample(0), Posture<double>{nan, 0, 0}, Eigen::Vector3d::Zero());
  EXPECT_EQ(a.status, ControlStatus::invalid_input);
  EXPECT_EQ(a.command, Velocity<double>::Zero());
  const ControlOutput<double> b =
      c.step(ref.sample(0), Posture<double>{0, 0, 0},
             Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0));
  EXPECT_EQ(b.status, ControlStatus::invalid_input);
  EXPECT_FALSE(c.memory().has_theta_a);  // a rejected input leaves the memory alone
}

TEST(Controller, OverflowingChainStillGivesABoundedCommand) {
  // 500 trailers with L/L_h = 5 at beta = 0: |omega_0| = 5^500 |omega_N| ~ 1e349, past the
  // double range. The inner loop then carries the direction with a power-of-two exponent and
  // the scaling brings it back within the wheel limit: a finite, bounded, turning command.
  const std::vector<TrailerParams<double>> t(500, {0.25, 0.05});
  const Vehicle<double> v(TractorParams<double>{0.0293, 0.15, 10.0}, t);
  CascadedVfoController<double> c(v, tracking_params());
  ReferenceSample<double> r;
  r.posture = {0, 10, 10};
  const ControlOutput<double> out = c.step(r, Posture<double>{0, 0, 0}, Eigen::VectorXd::Zero(500));
  EXPECT_EQ(out.status, ControlStatus::ok);
  EXPECT_TRUE(out.command.allFinite());
  EXPECT_TRUE(out.saturated);
  EXPECT_LE(std::abs(out.wheels.right), 10.0);
  EXPECT_LE(std::abs(out.wheels.left), 10.0);
  EXPECT_NE(out.command[0], 0.0);
}

TEST(Controller, ModelMismatchUsesTheModel) {
  // The command depends on the controller's model, not on the true vehicle: with L_h = -0.032
  // in the model, Eq. 9 gives omega_0 = -(L/L_h) omega_1 + ... for one trailer at beta = 0.
  const Vehicle<double> model(TractorParams<double>{0.0293, 0.15},
                              std::vector<TrailerParams<double>>{{0.229, -0.032}});
  ControllerParams<double> p = tracking_params();
  p.vfo.sigma = 1;
  CascadedVfoController<double> c(model, p);
  ReferenceSampler<double> ref(EllipseTrajectory<double>{}, 1.0);
  const ControlOutput<double> out =
      c.step(ref.sample(0), Posture<double>{1.2, 0.3, -0.2}, Eigen::VectorXd::Zero(1));
  EXPECT_NEAR(out.command[0], -(0.229 / -0.032) * out.phi[0], 1e-12);
  EXPECT_NEAR(out.command[1], out.phi[1], 1e-15);
}

TEST(Controller, ParametersAreValidatedWithTheirPath) {
  ControllerParams<double> p;
  p.vfo.eta = 1.5;  // k_p = 1
  try {
    CascadedVfoController<double> c(e4_vehicle(), p);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_STREQ(e.what(), "controller.eta: must lie in (0, k_p) (Eq. 32) (got 1.5)");
  }
  p.vfo.eta = 0.5;
  p.vfo.sigma = 0;
  EXPECT_THROW((CascadedVfoController<double>(e4_vehicle(), p)), InvalidParameter);
}

}  // namespace
