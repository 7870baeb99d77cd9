// Is the goal reached? Judged on the last trailer, the guided segment of the paper, whose
// posture a planner's goal describes; a robot base's own checker judges the tractor, which stops
// a whole chain length away from it. Plain math on postures, so that the test here is the test of
// any adapter (a Nav2 goal checker calls this). noexcept, no allocation.
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/types.hpp>

#include <cmath>

namespace ntrailer {

/// What the goal's yaw means.
enum class GoalYaw : unsigned char {
  heading,  ///< theta_N itself (the library's convention for waypoints)
  travel,   ///< the direction of travel on arrival: theta_N = yaw + pi when arriving backward
};

/// How close is close enough.
struct GoalTolerance {
  double xy{0.05};   ///< |P_N - P_goal| [m], > 0
  double yaw{0.25};  ///< |heading error| [rad], in (0, pi]
  /// The motion strategy on arrival: -1 backward, +1 forward (the sign of v_N on the last
  /// segment); sets the direction of travel for along_track and for GoalYaw::travel.
  double sigma{-1};
  GoalYaw yaw_meaning{GoalYaw::heading};
};

/// Checks every GoalTolerance field against its rule (the field names as a node declares them).
inline CheckResult check_goal_tolerance(const GoalTolerance& t) noexcept {
  if (!std::isfinite(t.xy) || !(t.xy > 0))
    return CheckResult::fail("", -1, "xy_goal_tolerance", t.xy, "must be a finite number > 0");
  if (!(t.yaw > 0 && t.yaw <= Constants<double>::pi()))
    return CheckResult::fail("", -1, "yaw_goal_tolerance", t.yaw, "must lie in (0, pi]");
  if (!(t.sigma == 1.0 || t.sigma == -1.0))
    return CheckResult::fail("", -1, "sigma", t.sigma, "must be -1 (backward) or +1 (forward)");
  return CheckResult::pass();
}

/// The last trailer against its goal.
struct GoalCheck {
  bool reached{false};  ///< distance <= xy and |heading_error| <= yaw
  double distance{0};   ///< |P_N - P_goal| [m]
  double along_track{
      0};  ///< still to go along the direction of travel at the goal [m]; < 0 past it
  double cross_track{0};    ///< offset to the left of the direction of travel at the goal [m]
  double heading_error{0};  ///< theta_N - theta_goal wrapped onto [-pi, pi) [rad]
  double goal_heading{0};   ///< theta_goal, the heading the trailer must have [rad]
};

/// Judges the last trailer's posture q_N against the goal (x, y and yaw, read by t.yaw_meaning).
/// A non-finite input is never reached (its figures are NaN).
inline GoalCheck check_last_trailer_goal(const Posture<double>& q_N, const Posture<double>& goal,
                                         const GoalTolerance& t) noexcept {
  GoalCheck g;
  const double pi = Constants<double>::pi();
  g.goal_heading = goal.theta + (t.yaw_meaning == GoalYaw::travel && t.sigma < 0 ? pi : 0.0);
  // Direction of travel at the goal: sigma g(theta_goal).
  const double dx = std::cos(g.goal_heading) * t.sigma, dy = std::sin(g.goal_heading) * t.sigma;
  const double ex = goal.x - q_N.x, ey = goal.y - q_N.y;
  g.distance = std::hypot(ex, ey);
  g.along_track = dx * ex + dy * ey;
  g.cross_track = dx * -ey + dy * ex;  // (q_N - goal) . left normal [-dy, dx]
  g.heading_error = wrap_to_pi(q_N.theta - g.goal_heading);
  g.reached = g.distance <= t.xy && std::abs(g.heading_error) <= t.yaw;
  return g;
}

}  // namespace ntrailer
