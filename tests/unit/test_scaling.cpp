// Wheel speeds (Eq. 37) and the velocity scaling (Eq. 38-40).
#include <ntrailer/core/scaling.hpp>

#include <gtest/gtest.h>

namespace {
using namespace ntrailer;

const TractorParams<double> kTractor{0.0293, 0.15, 6.0};

TEST(WheelSpeeds, Eq37) {
  // omega_R = (v + b omega / 2) / r, omega_L = (v - b omega / 2) / r:
  // u_0 = (2, 0.3) -> omega_R = 0.45 / 0.0293, omega_L = 0.15 / 0.0293.
  const WheelSpeeds<double> w = wheel_speeds(kTractor, Velocity<double>(2, 0.3));
  EXPECT_NEAR(w.right, 0.45 / 0.0293, 1e-12);
  EXPECT_NEAR(w.left, 0.15 / 0.0293, 1e-12);
  const Velocity<double> back = tractor_velocity(kTractor, w);
  EXPECT_NEAR(back[0], 2.0, 1e-12);
  EXPECT_NEAR(back[1], 0.3, 1e-12);
}

TEST(Scaling, SaturatedCommandKeepsCurvatureAndHitsTheLimit) {
  // omega_R = 15.358 rad/s > 6: s = 15.358 / 6 = 2.5597, k_s = 0.39067; the right wheel ends
  // exactly at the limit, the left at 6 * 0.15 / 0.45 = 2, and omega/v stays 2 / 0.3.
  const ScaledCommand<double> s = scale_command(kTractor, Velocity<double>(2, 0.3));
  EXPECT_TRUE(s.saturated);
  EXPECT_NEAR(s.scale, 6.0 / (0.45 / 0.0293), 1e-14);
  EXPECT_NEAR(s.wheels.right, 6.0, 1e-12);
  EXPECT_NEAR(s.wheels.left, 2.0, 1e-12);
  EXPECT_NEAR(s.command[0] / s.command[1], 2 / 0.3, 1e-12);
}

TEST(Scaling, CommandWithinLimitsPassesUnchanged) {
  const ScaledCommand<double> s = scale_command(kTractor, Velocity<double>(0.5, 0.05));
  EXPECT_FALSE(s.saturated);
  EXPECT_EQ(s.scale, 1.0);
  EXPECT_EQ(s.command, Velocity<double>(0.5, 0.05));
}

TEST(Scaling, NoWheelLimitMeansNoScaling) {
  const TractorParams<double> unlimited{0.0293, 0.15};
  const ScaledCommand<double> s = scale_command(unlimited, Velocity<double>(200, 30));
  EXPECT_FALSE(s.saturated);
  EXPECT_EQ(s.command, Velocity<double>(200, 30));
}

}  // namespace
