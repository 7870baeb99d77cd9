// The last trailer's goal check: position and heading tolerances, the direction of travel on
// arrival (along- and cross-track), the goal's yaw read as heading or as travel, and the
// tolerances' rules with their exact messages.
#include <ntrailer/core/error.hpp>
#include <ntrailer/path/goal_check.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace ntrailer {
namespace {

constexpr double kPi = Constants<double>::pi();

// Backing in (sigma = -1) to a goal at the origin with heading 0: the direction of travel there
// is -g(0) = (-1, 0). A trailer at (0.1, 0.02) still has (-1, 0) . (goal - q) = 0.1 m to go and
// sits (q - goal) . left normal (0, -1) = -0.02 m to the left, i.e. 2 cm to the right.
TEST(GoalCheck, AlongAndCrossTrackBackingIn) {
  const GoalTolerance tol{0.05, 0.2, -1.0, GoalYaw::heading};
  GoalCheck g = check_last_trailer_goal({0.1, 0.1, 0.02}, {0, 0, 0}, tol);
  EXPECT_NEAR(g.distance, std::hypot(0.1, 0.02), 1e-15);
  EXPECT_NEAR(g.along_track, 0.1, 1e-15);
  EXPECT_NEAR(g.cross_track, -0.02, 1e-15);
  EXPECT_NEAR(g.heading_error, 0.1, 1e-15);
  EXPECT_FALSE(g.reached);  // 10 cm away
  g = check_last_trailer_goal({0.1, -0.03, 0.02}, {0, 0, 0}, tol);
  EXPECT_NEAR(g.along_track, -0.03, 1e-15);  // past the goal
  EXPECT_TRUE(g.reached);                    // 3.6 cm and 0.1 rad are within tolerance
  // Forward arrival: the same trailer is past the goal and on its left.
  const GoalCheck f = check_last_trailer_goal({0.1, 0.1, 0.02}, {0, 0, 0}, {0.05, 0.2, 1.0});
  EXPECT_NEAR(f.along_track, -0.1, 1e-15);
  EXPECT_NEAR(f.cross_track, 0.02, 1e-15);
}

// The heading is compared on the circle: theta_N = 2 pi - 0.1 against a goal heading of 0 is
// 0.1 rad off, not 6.18.
TEST(GoalCheck, HeadingWrapsAndTolerancesAreInclusive) {
  const GoalTolerance tol{0.05, 0.1, -1.0, GoalYaw::heading};
  GoalCheck g = check_last_trailer_goal({2 * kPi - 0.1, 0.05, 0}, {0, 0, 0}, tol);
  EXPECT_NEAR(g.heading_error, -0.1, 1e-12);
  EXPECT_TRUE(g.reached);  // both on the boundary
  g = check_last_trailer_goal({0.1 + 1e-9, 0, 0}, {0, 0, 0}, tol);
  EXPECT_FALSE(g.reached);
  g = check_last_trailer_goal({0, 0.0500001, 0}, {0, 0, 0}, tol);
  EXPECT_FALSE(g.reached);
}

// A goal whose yaw is the direction of travel (yaw pi: backing in towards -x) asks for the
// heading yaw + pi = 2 pi, the same as heading 0; read as a heading it would be pi off.
TEST(GoalCheck, YawAsDirectionOfTravel) {
  const Posture<double> goal{kPi, 0, 0}, q{0.0, 0.01, 0};
  const GoalCheck travel = check_last_trailer_goal(q, goal, {0.05, 0.1, -1.0, GoalYaw::travel});
  EXPECT_NEAR(travel.goal_heading, 2 * kPi, 1e-15);
  EXPECT_NEAR(travel.heading_error, 0, 1e-12);
  EXPECT_TRUE(travel.reached);
  const GoalCheck heading = check_last_trailer_goal(q, goal, {0.05, 0.1, -1.0, GoalYaw::heading});
  EXPECT_NEAR(std::abs(heading.heading_error), kPi, 1e-12);
  EXPECT_FALSE(heading.reached);
  // Forward, the direction of travel is the heading either way.
  EXPECT_NEAR(check_last_trailer_goal(q, goal, {0.05, 0.1, 1.0, GoalYaw::travel}).goal_heading, kPi,
              1e-15);
}

TEST(GoalCheck, NonFiniteIsNeverReached) {
  const GoalCheck g = check_last_trailer_goal({0, std::nan(""), 0}, {0, 0, 0}, GoalTolerance{});
  EXPECT_FALSE(g.reached);
}

TEST(GoalCheck, ToleranceRules) {
  auto message = [](const GoalTolerance& t) { return check_message(check_goal_tolerance(t)); };
  EXPECT_TRUE(check_goal_tolerance(GoalTolerance{}));
  EXPECT_EQ(message({0, 0.2, -1.0}), "xy_goal_tolerance: must be a finite number > 0 (got 0)");
  EXPECT_EQ(message({0.05, 4.0, -1.0}), "yaw_goal_tolerance: must lie in (0, pi] (got 4)");
  EXPECT_EQ(message({0.05, 0.2, 0.5}), "sigma: must be -1 (backward) or +1 (forward) (got 0.5)");
}

}  // namespace
}  // namespace ntrailer
