// The paper's F (Eq. 16) and the discrete Atan2c branch rule (Eq. 27).
#include <ntrailer/core/types.hpp>

#include <gtest/gtest.h>

namespace {
using ntrailer::nearest_branch;
using ntrailer::wrap_to_pi;
constexpr double kPi = ntrailer::Constants<double>::pi();

TEST(WrapToPi, MapsOntoHalfOpenRange) {
  // F(a) = a - 2 pi floor((a + pi) / 2 pi): [-pi, pi) is closed below, open above.
  EXPECT_DOUBLE_EQ(wrap_to_pi(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_to_pi(kPi), -kPi);   // +pi is not in the range: it maps to -pi
  EXPECT_DOUBLE_EQ(wrap_to_pi(-kPi), -kPi);  // -pi is
  EXPECT_NEAR(wrap_to_pi(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_to_pi(-3 * kPi / 2), kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_to_pi(7.0), 7.0 - 2 * kPi, 1e-15);
  EXPECT_NEAR(wrap_to_pi(-100.0), -100.0 + 32 * kPi, 1e-13);
}

TEST(WrapToPi, FloatStaysInRange) {
  for (float a = -50.f; a < 50.f; a += 0.01f) {
    const float w = wrap_to_pi(a);
    ASSERT_GE(w, -ntrailer::Constants<float>::pi()) << a;
    ASSERT_LT(w, ntrailer::Constants<float>::pi()) << a;
  }
}

TEST(NearestBranch, PicksTheRepresentativeClosestToThePreviousValue) {
  // atan2 jumps from +pi to -pi; the continuous value keeps going past pi.
  EXPECT_NEAR(nearest_branch(-kPi + 0.1, kPi - 0.1), kPi + 0.1, 1e-15);
  // Several turns away: previous = 4 pi + 0.2, raw angle 0.3 -> 4 pi + 0.3.
  EXPECT_NEAR(nearest_branch(0.3, 4 * kPi + 0.2), 4 * kPi + 0.3, 1e-14);
  EXPECT_NEAR(nearest_branch(0.3, 0.2), 0.3, 1e-15);
}

}  // namespace
