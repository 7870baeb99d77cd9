// Waypoint paths: bad waypoint lists with their exact messages, cusp handling, the speed profile's
// limits (on the reference and in closed loop), the steady turn, and the example scenarios.
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/path/path.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

namespace ntrailer {
namespace {

using W = Waypoint<double>;
constexpr double kPi = Constants<double>::pi();

Vehicle<double> ns3t(double hitch_offset, double max_wheel_speed = 6.0) {
  return Vehicle<double>({0.0293, 0.15, max_wheel_speed},
                         std::vector<TrailerParams<double>>(3, {0.229, hitch_offset}));
}

W wp(double x, double y, std::optional<double> theta = {}, std::optional<double> time = {}) {
  return W{x, y, theta, time};
}

std::string build_error(const std::vector<W>& w, double sigma = -1.0,
                        PathLimits<double> limits = {}) {
  try {
    build_path(w, sigma, limits, ns3t(0.048));
  } catch (const PathError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PathErrors, TooFewWaypoints) {
  EXPECT_EQ(build_error({wp(0, 0)}), "waypoints: must list at least 2 waypoints (got 1)");
  EXPECT_EQ((validate_path<double, kDynamic>({wp(0, 0)}, -1.0, {}, ns3t(0.048))),
            "waypoints: must list at least 2 waypoints (got 1)");
  EXPECT_EQ((validate_path<double, kDynamic>({wp(0, 0), wp(1, 0)}, -1.0, {}, ns3t(0.048))), "");
  EXPECT_EQ(build_error({}), "waypoints: must list at least 2 waypoints (got 0)");
}

TEST(PathErrors, DuplicateWaypoint) {
  EXPECT_EQ(build_error({wp(0, 0), wp(1, 0), wp(1, 0), wp(2, 0)}),
            "waypoints[2]: must lie at least 0.001 m from waypoints[1] (min_spacing) (got a "
            "distance of 0 m)");
}

TEST(PathErrors, NonFiniteCoordinate) {
  EXPECT_EQ(build_error({wp(0, 0), wp(NAN, 0)}),
            "waypoints[1].x: must be a finite number (got nan)");
  EXPECT_EQ(build_error({wp(0, INFINITY), wp(1, 0)}),
            "waypoints[0].y: must be a finite number (got inf)");
}

TEST(PathErrors, CurvatureTheVehicleCannotFollow) {
  // A 0.1 m wiggle between waypoints 0.2 m apart: curvature far beyond the steady-turn limit.
  EXPECT_EQ(build_error({wp(0, 0), wp(0.2, 0.1), wp(0.4, 0), wp(0.6, 0.1)}),
            "waypoints[1]: the path's curvature near here must not exceed 4.9 1/m (what the "
            "vehicle can follow backward with |beta_i| <= max_joint_angle); move the waypoints "
            "apart or smooth the turn (got 9.597 1/m)");
  PathLimits<double> l;
  l.max_curvature = 0.5;
  // Natural spline through three points, h = 1: 4 M_1 = 6 (-0.3 - 0.3), |y''| = 0.9 at y' = 0.
  EXPECT_EQ(build_error({wp(0, 0), wp(1, 0.3), wp(2, 0)}, -1.0, l),
            "waypoints[1]: the path's curvature near here must not exceed 0.5 1/m (max_curvature); "
            "move the waypoints apart or smooth the turn (got 0.9 1/m)");
}

TEST(PathErrors, ThetaAgainstTheDirectionOfTravel) {
  // Backward (sigma = -1) travel along +x needs the heading theta = pi, not 0.
  EXPECT_EQ(build_error({wp(0, 0, 0.0), wp(1, 0)}),
            "waypoints[0].theta: must point along the direction of travel (backward) of "
            "segments[0]; the heading is theta_N, backward travel is along theta + pi (got 0)");
  EXPECT_EQ(build_error({wp(0, 0, kPi), wp(1, 0)}), "no error");
}

TEST(PathErrors, ThetaAtAnInteriorWaypoint) {
  EXPECT_EQ(build_error({wp(0, 0), wp(1, 0, kPi), wp(2, 0)}),
            "waypoints[1].theta: is honoured only at a segment's ends (first waypoint, cusps, last "
            "waypoint); remove it here (got 3.141592653589793)");
}

TEST(PathErrors, MixedOrBackwardTiming) {
  EXPECT_EQ(build_error({wp(0, 0, {}, 0.0), wp(1, 0)}),
            "waypoints[1].time: must be given for every waypoint or for none (waypoints[0] has) "
            "(got nothing)");
  EXPECT_EQ(build_error({wp(0, 0, {}, 0.0), wp(1, 0, {}, 5.0), wp(2, 0, {}, 5.0)}),
            "waypoints[2].time: must be later than waypoints[1].time (5) (got 5)");
}

TEST(PathErrors, BadLimitsAndSigma) {
  PathLimits<double> l;
  l.min_speed = 0;
  EXPECT_EQ(build_error({wp(0, 0), wp(1, 0)}, -1.0, l),
            "limits.min_speed: must lie in (0, max_speed] to keep v_r != 0 (A2) (got 0)");
  EXPECT_EQ(build_error({wp(0, 0), wp(1, 0)}, 0.5),
            "sigma: must be -1 (backward) or +1 (forward) (got 0.5)");
}

// A timed plan: the time law goes through the waypoints' own times, per segment from 0.
TEST(PathTiming, TimedWaypointsAreReachedAtTheirTimes) {
  const std::vector<W> w{wp(0, 0, kPi, 0.0), wp(0.5, 0.05, {}, 10.0), wp(1.0, 0.0, kPi, 20.0),
                         wp(0.5, -0.1, {}, 32.0), wp(0.0, -0.1, {}, 44.0)};
  const PathPlan<double> plan = build_path(w, -1.0, PathLimits<double>{}, ns3t(0.048));
  ASSERT_TRUE(plan.timed);
  ASSERT_EQ(plan.segments.size(), 2u);  // the cusp at waypoints[2]
  EXPECT_NEAR(plan.segments[0].trajectory.duration(), 20.0, 1e-12);
  EXPECT_NEAR(plan.segments[1].trajectory.duration(), 24.0, 1e-12);
  const PathTrajectory<double>& a = plan.segments[0].trajectory;
  EXPECT_LT((a.evaluate(10.0).position - Vec2<double>(0.5, 0.05)).norm(), 1e-12);
  EXPECT_LT((plan.segments[1].trajectory.evaluate(12.0).position - Vec2<double>(0.5, -0.1)).norm(),
            1e-12);
  // The planner's timing asks for 0.05 m/s: within the default limits, and never stopping.
  for (double t = 0; t <= 20.0; t += 0.1) EXPECT_GT(a.evaluate(t).velocity.norm(), 0.01);
  // Too fast for max_speed: refused.
  PathLimits<double> slow;
  slow.max_speed = 0.02;
  slow.min_speed = 0.01;
  EXPECT_EQ(build_error(w, -1.0, slow).rfind("waypoints[0].time: the timing asks for more than", 0),
            0u);
}

TEST(PathErrors, TimingThatStopsTheVehicle) {
  // 1 m in 1 s, then 1 m in 100 s: the interpolated time law overshoots and runs backward.
  EXPECT_EQ(build_error({wp(0, 0, {}, 0.0), wp(0.05, 0, {}, 1.0), wp(0.1, 0, {}, 100.0)})
                .rfind("waypoints[1].time: the timing must keep the vehicle moving along the path "
                       "(v_r != 0, A2)",
                       0),
            0u);
}

// Steady turn: with the joint angles it returns, the chain's forward propagation of u_0 gives
// the last trailer u_N = [kappa, sigma] (Eq. 11) and every beta_i' = omega_(i-1) - omega_i = 0.
TEST(SteadyTurn, ReproducesTheLastTrailersVelocityWithConstantJoints) {
  for (const double L_h : {0.048, -0.05})
    for (const double sigma : {1.0, -1.0})
      for (const double kappa : {-1.5, -0.3, 0.0, 0.7, 2.0}) {
        const Vehicle<double> v = ns3t(L_h);
        const SteadyTurn<double, kDynamic> s = steady_turn(v, kappa, sigma, kPi / 2);
        ASSERT_TRUE(s.feasible) << L_h << " " << sigma << " " << kappa;
        const Velocity<double> uN = propagate_from_tractor(v, s.beta, s.tractor);
        EXPECT_NEAR(uN[0], kappa, 1e-12);
        EXPECT_NEAR(uN[1], sigma, 1e-12);
        Eigen::VectorXd q(6);
        q << s.beta, 0.3, 0.0, 0.0;
        const Eigen::VectorXd qdot = state_derivative<double, kDynamic>(v, q, s.tractor);
        EXPECT_LT(qdot.head(3).norm(), 1e-12);
        const WheelSpeeds<double> w = wheel_speeds(v.tractor(), s.tractor);
        EXPECT_NEAR(s.wheel_speed, std::max(std::abs(w.right), std::abs(w.left)), 1e-12);
      }
}

// A path with one cusp: forward east, then backward to the south-west.
std::vector<W> cusp_waypoints() {
  return {wp(-0.8, 0, 0.0), wp(0, 0),      wp(0.5, 0.1),          wp(0.9, 0.35, 0.6),
          wp(0.45, -0.05),  wp(0.3, -0.5), wp(0.3, -0.9, kPi / 2)};
}

TEST(PathCusps, CuspSplitsSegmentsFlipsSigmaAndKeepsTheHeading) {
  const PathPlan<double> plan =
      build_path(cusp_waypoints(), 1.0, PathLimits<double>{}, ns3t(0.048));
  ASSERT_EQ(plan.segments.size(), 2u);
  const PathSegment<double>& a = plan.segments[0];
  const PathSegment<double>& b = plan.segments[1];
  EXPECT_EQ(a.sigma, 1.0);
  EXPECT_EQ(b.sigma, -1.0);
  EXPECT_EQ(a.first_waypoint, 0);
  EXPECT_EQ(a.last_waypoint, 3);
  EXPECT_EQ(b.first_waypoint, 3);
  EXPECT_EQ(b.last_waypoint, 6);
  // The set-point at the cusp is where the next segment starts, with the same heading.
  EXPECT_NEAR(a.end.x, 0.9, 1e-12);
  EXPECT_NEAR(a.end.y, 0.35, 1e-12);
  EXPECT_NEAR(a.end.theta, 0.6, 1e-12);
  EXPECT_NEAR(b.start.x, a.end.x, 1e-12);
  EXPECT_NEAR(b.start.y, a.end.y, 1e-12);
  EXPECT_NEAR(wrap_to_pi(b.start.theta - a.end.theta), 0.0, 1e-12);
  // The reference's heading at either side of the cusp is the set-point's (Atan2c with sigma).
  ReferenceSampler<double> sa(Reference<double>(a.trajectory), a.sigma);
  ReferenceSampler<double> sb(Reference<double>(b.trajectory), b.sigma);
  EXPECT_NEAR(wrap_to_pi(sa.sample(a.trajectory.duration()).posture.theta - 0.6), 0.0, 1e-6);
  EXPECT_NEAR(wrap_to_pi(sb.sample(0).posture.theta - 0.6), 0.0, 1e-6);
  // The goal: heading north (entered backward).
  EXPECT_NEAR(b.end.theta, kPi / 2, 1e-12);
}

TEST(PathCusps, CuspWithoutThetaCarriesTheHeadingOver) {
  const std::vector<W> w{wp(0, 0), wp(1, 0), wp(2, 0.2), wp(1.2, 0.0), wp(0.4, -0.4)};
  const PathPlan<double> plan = build_path(w, -1.0, PathLimits<double>{}, ns3t(0.048));
  ASSERT_EQ(plan.segments.size(), 2u);
  EXPECT_NEAR(wrap_to_pi(plan.segments[1].start.theta - plan.segments[0].end.theta), 0.0, 1e-12);
  // No cusp without a turn beyond cusp_angle: a gentle zig-zag stays one segment.
  const std::vector<W> zig{wp(0, 0), wp(1, 0.1), wp(2, 0), wp(3, 0.1)};
  EXPECT_EQ(build_path(zig, -1.0, PathLimits<double>{}, ns3t(0.048)).segments.size(), 1u);
}

// The profile: |v_r| in [min_speed, max_speed] with min_speed at both ends (v_r != 0 by design),
// |dv_r/dt| <= max_acceleration, steady-turn wheel speeds within the budget, on the reference.
TEST(SpeedProfile, ReferenceRespectsItsLimits) {
  PathLimits<double> l;
  l.max_speed = 0.08;
  l.min_speed = 0.01;
  l.max_acceleration = 0.02;
  const Vehicle<double> v = ns3t(0.048);
  const PathPlan<double> plan = build_path(cusp_waypoints(), 1.0, l, v);
  for (const PathSegment<double>& seg : plan.segments) {
    const PathTrajectory<double>& p = seg.trajectory;
    EXPECT_NEAR(p.evaluate(0).velocity.norm(), l.min_speed, 1e-9);
    EXPECT_NEAR(p.evaluate(p.duration()).velocity.norm(), l.min_speed, 1e-9);
    double prev = p.evaluate(0).velocity.norm();
    const double dt = 0.01;
    for (double t = dt; t <= p.duration(); t += dt) {
      const CurvePoint<double> c = p.evaluate(t);
      const double speed = c.velocity.norm();
      EXPECT_GE(speed, 0.99 * l.min_speed) << "t = " << t;
      EXPECT_LE(speed, 1.01 * l.max_speed) << "t = " << t;
      // The spline through the profile rounds its corners: 10 % over the limit at most.
      EXPECT_LE(std::abs(speed - prev) / dt, 1.10 * l.max_acceleration) << "t = " << t;
      prev = speed;
      const double kappa =
          (c.velocity.x() * c.acceleration.y() - c.velocity.y() * c.acceleration.x()) /
          std::pow(speed, 3);
      const SteadyTurn<double, kDynamic> s = steady_turn(v, kappa, seg.sigma, l.max_joint_angle);
      ASSERT_TRUE(s.feasible);
      EXPECT_LE(s.wheel_speed * speed, 1.02 * l.wheel_speed_fraction * 6.0) << "t = " << t;
    }
  }
}

Scenario example(const std::string& name) {
  return load_scenario_file(std::string(NTRAILER_SCENARIO_DIR) + "/" + name + ".yaml");
}

// Closed loop on the bay-parking example: the profile leaves the wheel-speed scaling idle
// (k_s = 1 at every instant), |v_N| stays within max_speed (+5 % for the feedback), nothing
// folds, the tractor reverses once (at the cusp) and the goal is reached within delta.
TEST(SpeedProfile, LimitsHoldInClosedLoopOnTheBayParkingExample) {
  const Scenario sc = example("bay-parking");
  const RunResult r = run_scenario(sc);
  const PathRunSummary& p = *r.summary.path;
  EXPECT_TRUE(p.goal_reached);
  EXPECT_EQ(p.cusps_passed, 1);
  EXPECT_EQ(p.cusp_timeouts, 0);
  EXPECT_EQ(r.summary.saturation_fraction, 0.0);
  EXPECT_FALSE(r.summary.folded);
  EXPECT_EQ(r.summary.tractor_reversals, 1);
  EXPECT_LE(r.summary.max_abs_wheel_speed, sc.tractor.max_wheel_speed);
  EXPECT_LT(p.rms_tracking_error, 0.02);  // measured 9.3 mm, from a 4 cm initial offset
  EXPECT_LT(p.max_tracking_error, 0.08);
  ASSERT_EQ(p.end_errors.size(), 2u);
  for (const double e : p.end_errors) EXPECT_LT(e, sc.controller.delta);
  // The log shows the phases: segment 0 then 1 (once, at the cusp), sigma flipping with it,
  // and after the initial catch-up (10 s) |v_N| within max_speed (+5 % for the feedback).
  const TrajectoryTable& tab = r.trajectory;
  const int t = tab.column("t"), seg = tab.column("segment"), sig = tab.column("sigma"),
            xN = tab.column("x_N"), yN = tab.column("y_N"), vN = tab.column("v_N");
  ASSERT_GE(tab.column("settling"), 0);
  ASSERT_EQ(tab.columns.back(), "tractor_guided");
  const int guided = tab.column("tractor_guided");
  int changes = 0;
  for (std::size_t i = 0; i < tab.rows(); ++i) {
    EXPECT_EQ(tab.at(i, sig), tab.at(i, seg) == 0 ? 1.0 : -1.0);
    // Forward with positive offsets pulls (against Eq. 36): the tractor is guided there.
    EXPECT_EQ(tab.at(i, guided), tab.at(i, seg) == 0 ? 1.0 : 0.0);
    if (i > 0 && tab.at(i, seg) != tab.at(i - 1, seg)) {
      ++changes;
      EXPECT_LT(std::hypot(tab.at(i, xN) - 0.9, tab.at(i, yN) - 0.35), sc.controller.delta);
    }
    if (tab.at(i, t) > 10.0) {
      EXPECT_LE(std::abs(tab.at(i, vN)), 1.05 * sc.path->follower.limits.max_speed)
          << "t = " << tab.at(i, t);
    }
  }
  EXPECT_EQ(changes, 1);
}

// The set-point at a cusp: held after the segment's time is up until the vehicle is within delta
// (then the next segment starts at once), or until settle_timeout (then it starts anyway).
TEST(PathCusps, SetPointAtTheCuspHoldsUntilReachedOrTimedOut) {
  const Vehicle<double> v = ns3t(-0.05);
  PathFollowerParams params;
  params.controller.vfo.k_a = 2;
  params.controller.vfo.k_p = 1;
  params.controller.vfo.eta = 0.8;
  params.first_sigma = 1;
  params.settle_timeout = 5;
  const std::vector<W> w{wp(0, 0, 0.0), wp(1, 0), wp(0.5, -0.05), wp(0, -0.2)};
  for (const bool arrive : {true, false}) {
    PathFollower f(v, params);
    f.start(w);
    ASSERT_EQ(f.plan().segments.size(), 2u);
    const PathSegment<double>& first = f.plan().segments[0];
    const Eigen::VectorXd beta = Eigen::VectorXd::Zero(3);
    const Posture<double> start{0, 0, 0}, away{0, 0.5, 0};
    EXPECT_EQ(f.step(0.0, start, beta).mode, FollowerMode::tracking);
    const double T = first.trajectory.duration();
    PathStep s = f.step(T + 1.0, away, beta);  // the segment's time is up, the vehicle is not there
    EXPECT_EQ(s.mode, FollowerMode::settling);
    EXPECT_EQ(s.segment, 0);
    EXPECT_EQ(s.reference.posture.x, first.end.x);
    EXPECT_EQ(s.reference.velocity.norm(), 0.0);  // a set-point (Eq. 13)
    EXPECT_NE(s.control.command[1], 0.0);
    if (arrive) {
      s = f.step(T + 2.0, first.end, beta);  // at the cusp: the next segment starts now
      EXPECT_EQ(s.mode, FollowerMode::tracking);
      EXPECT_EQ(s.segment, 1);
      EXPECT_EQ(s.sigma, -1.0);
      EXPECT_EQ(s.segment_time, 0.0);
      EXPECT_EQ(f.progress().cusp_timeouts, 0);
    } else {
      EXPECT_EQ(f.step(T + 5.9, away, beta).mode, FollowerMode::settling);
      s = f.step(T + 6.1, away, beta);  // settle_timeout passed
      EXPECT_EQ(s.segment, 1);
      EXPECT_EQ(f.progress().cusp_timeouts, 1);
    }
    EXPECT_EQ(f.progress().cusps_passed, 1);
  }
}

TEST(SpeedProfile, LimitsHoldInClosedLoopOnTheWarehouseExample) {
  const Scenario sc = example("warehouse-route");
  const RunResult r = run_scenario(sc);
  const PathRunSummary& p = *r.summary.path;
  EXPECT_TRUE(p.goal_reached);
  EXPECT_EQ(p.segments, 1);
  EXPECT_FALSE(r.summary.folded);
  EXPECT_EQ(r.summary.tractor_reversals, 0);
  EXPECT_LE(p.max_reference_speed, 1.01 * sc.path->follower.limits.max_speed);
  EXPECT_LT(p.rms_tracking_error, 0.05);  // measured 28.5 mm, mostly the initial catch-up
  // After the initial catch-up (20 s) the error stays small and the scaling idle.
  const TrajectoryTable& tab = r.trajectory;
  const int t = tab.column("t"), ex = tab.column("e_x"), ey = tab.column("e_y"),
            ks = tab.column("k_s"), vN = tab.column("v_N");
  for (std::size_t i = 0; i < tab.rows(); ++i) {
    if (tab.at(i, t) < 20.0) continue;
    EXPECT_LT(std::hypot(tab.at(i, ex), tab.at(i, ey)), 0.01) << "t = " << tab.at(i, t);
    EXPECT_EQ(tab.at(i, ks), 1.0) << "t = " << tab.at(i, t);
    EXPECT_LE(std::abs(tab.at(i, vN)), 1.05 * sc.path->follower.limits.max_speed);
  }
}

// Why pulling segments guide the tractor: with the cascade on the forward segment of positive
// offsets (against Eq. 36) the same manoeuvre folds the vehicle.
TEST(PathGuidance, CascadeOnAPullingSegmentFoldsTractorGuidanceDoesNot) {
  Scenario sc = example("bay-parking");
  const RunResult guided = run_scenario(sc);
  EXPECT_FALSE(guided.summary.folded);
  sc.path->follower.tractor_guidance = false;
  const RunResult cascade = run_scenario(sc);
  EXPECT_TRUE(cascade.summary.folded);
  EXPECT_GT(
      *std::max_element(cascade.summary.max_abs_beta.begin(), cascade.summary.max_abs_beta.end()),
      kPi / 2);
}

std::string scenario_error(const std::string& yaml) {
  try {
    parse_scenario(yaml, "test");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

const char* kHead = R"(
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers: [{length: 0.229, hitch_offset: 0.048}]
initial: {beta: [0.0], theta: 3.14159, x: 0.0, y: 0.0}
simulation: {duration: 10.0}
)";

TEST(PathScenario, ErrorsCarryTheKeyPath) {
  const std::string ctl =
      "controller: {task: path, k_a: 2, k_p: 1, eta: 0.8, sigma: -1, w: 0.03, delta: 0.02}\n";
  EXPECT_EQ(
      scenario_error(std::string(kHead) + ctl + "reference: {path: {waypoints: [[0, 0], [0, 0]]}}"),
      "reference.path.waypoints[1]: must lie at least 0.001 m from waypoints[0] "
      "(min_spacing) (got a distance of 0 m)");
  EXPECT_EQ(scenario_error(std::string(kHead) + ctl +
                           "reference: {path: {waypoints: [[0, 0, 1, 2, 3]]}}"),
            "reference.path.waypoints[0]: must be [x, y], [x, y, theta] or a mapping {x, y, theta, "
            "time} (got a list of 5)");
  EXPECT_EQ(
      scenario_error(std::string(kHead) + ctl +
                     "reference: {path: {waypoints: [[0, 0], [1, 0]], limits: {max_sped: 1}}}"),
      "reference.path.limits.max_sped: is not a known key; did you mean 'max_speed'? (got "
      "'max_sped')");
  EXPECT_EQ(scenario_error(std::string(kHead) +
                           "controller: {task: tracking, k_a: 2, k_p: 1, sigma: -1}\n"
                           "reference: {path: {waypoints: [[0, 0], [1, 0]]}}"),
            "reference.path: applies to the path task only (controller.task: path) (got a path)");
  EXPECT_EQ(scenario_error(std::string(kHead) + ctl + "reference: {path: {file: nowhere.csv}}"),
            "reference.path.file: names a file that cannot be opened (got 'nowhere.csv')");
}

TEST(PathScenario, NewTrajectoryKindsParse) {
  const std::string ctl = "controller: {task: tracking, k_a: 2, k_p: 1, sigma: -1}\n";
  const Scenario line = parse_scenario(
      std::string(kHead) + ctl + "reference: {trajectory: {type: line, heading: 0, speed: 0.05}}");
  EXPECT_TRUE(std::holds_alternative<LineTrajectory<double>>(line.reference));
  const Scenario circle = parse_scenario(
      std::string(kHead) + ctl +
      "reference: {trajectory: {type: circle, radius: 0.5, omega: 0.1, cx: 0, cy: 0.5}}");
  EXPECT_TRUE(std::holds_alternative<CircleTrajectory<double>>(circle.reference));
  const Scenario uni =
      parse_scenario(std::string(kHead) + ctl +
                     "reference: {trajectory: {type: unicycle, start: {theta: 3.14, x: 0, y: 0},"
                     " inputs: [[0, 0, -0.05], [5, 0.1, -0.05], [10, 0, -0.05]]}}");
  EXPECT_TRUE(std::holds_alternative<UnicycleTrajectory<double>>(uni.reference));
  EXPECT_EQ(scenario_error(std::string(kHead) + ctl +
                           "reference: {trajectory: {type: unicycle, start: {theta: 0, x: 0, y: 0},"
                           " inputs: [[0, 0, -0.05], [5, 0.1, 0.05], [10, 0, -0.05]]}}"),
            "reference.trajectory.inputs[1].v: must be non-zero with the sign of controller.sigma "
            "(-1) for a persistently exciting reference (A2, Eq. 35) (got 0.05)");
  EXPECT_EQ(scenario_error(std::string(kHead) + ctl +
                           "reference: {trajectory: {type: unicycle, start: {theta: 0, x: 0, y: 0},"
                           " inputs: [[0, 0, -0.05], [5, 0.1, -0.05]]}}"),
            "simulation.duration: must lie within the reference's samples, t in [0, 5] s, from t = "
            "0 (got 10)");
  EXPECT_EQ(scenario_error(std::string(kHead) + ctl + "reference: {trajectory: {type: spiral}}"),
            "reference.trajectory.type: must be one of: ellipse, lissajous, line, circle, "
            "unicycle, samples (got 'spiral')");
}

// A CSV file named relative to the scenario file, read at load time.
TEST(PathScenario, SampledTrajectoryFromACsvFileNextToTheScenario) {
  const Scenario sc = example("recorded-trajectory");
  const auto* m = std::get_if<SampledTrajectory<double>>(&sc.reference);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->sample_count(), 301u);
  EXPECT_EQ(m->end_time(), 60.0);
  // The smoothing spline removes the recording's 2 mm noise: the fit stays within 2 mm of the
  // noise-free curve x = 0.05 t, y = 0.3 sin(2 pi t / 60) away from the ends.
  for (double t = 5; t <= 55; t += 0.7) {
    const CurvePoint<double> p = m->evaluate(t);
    EXPECT_NEAR(p.position.x(), 0.05 * t, 2e-3);
    EXPECT_NEAR(p.position.y(), 0.3 * std::sin(2 * kPi * t / 60), 2e-3);
  }
  const RunResult r = run_scenario(sc);
  EXPECT_TRUE(r.summary.converged);
  EXPECT_LT(*r.summary.rms_position_error, 1e-3);
}

TEST(PathScenario, CsvFilesAreCheckedAtLoadTime) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ntrailer-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
  };
  const std::string ctl = "controller: {task: tracking, k_a: 2, k_p: 1, sigma: -1}\n";
  const auto load_error = [&](const std::string& yaml) -> std::string {
    write("s.yaml", std::string(kHead) + ctl + yaml);
    try {
      load_scenario_file((dir / "s.yaml").string());
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "no error";
  };
  write("inputs.csv", "t,omega,v\n0,0,-0.05\n5,0.1,-0.05\n10,0,-0.05\n");
  EXPECT_EQ(load_error("reference: {trajectory: {type: unicycle, start: {theta: 0, x: 0, y: 0}, "
                       "file: inputs.csv}}"),
            "no error");
  write("short.csv", "t,x\n0,0\n1,1\n");
  EXPECT_EQ(load_error("reference: {trajectory: {type: samples, file: short.csv}}"),
            "reference.trajectory.file: names a CSV file whose header must have the columns t, x, "
            "y (got '" +
                (dir / "short.csv").string() + "' without 'y')");
  write("bad.csv", "t,x,y\n0,0,0\n1,oops,0\n");
  EXPECT_EQ(load_error("reference: {trajectory: {type: samples, file: bad.csv}}"),
            (dir / "bad.csv").string() + ":3.x: must be a finite number (got 'oops')");
  write("back.csv", "t,x,y\n0,0,0\n2,0.1,0\n1,0.2,0\n");
  EXPECT_EQ(load_error("reference: {trajectory: {type: samples, file: back.csv}}"),
            "reference.trajectory.file[2].t: must be later than the sample before (2) (got 1)");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ntrailer
