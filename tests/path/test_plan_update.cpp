// PathFollower::update_plan: a plan handed over again and again (a planner replanning at 1 Hz)
// keeps the progress made on the old one instead of restarting the speed profile; a shifted plan
// is picked up at once; a plan that starts where the vehicle is starts at its speed; a bad plan
// keeps the old one. The closed loop is the one a ROS node runs: 100 Hz, estimate = truth.
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/path/path_follower.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ntrailer {
namespace {

Parameters two_trailers() {
  return {{"wheel_radius", 0.0293},
          {"wheel_base", 0.15},
          {"max_wheel_speed", 6.0},
          {"trailer_lengths", std::vector<double>{0.229, 0.229}},
          {"hitch_offsets", std::vector<double>{0.048, 0.048}},
          {"k_a", 2.0},
          {"k_p", 1.0},
          {"eta", 0.8},
          {"epsilon", 0.01},
          {"sigma", -1.0},
          {"max_speed", 0.08},
          {"max_acceleration", 0.04}};
}

// A precise stop: the cusp's set-point is held until settle_timeout (5 s), the goal's for good,
// so that plans arrive while a set-point is held.
Parameters two_trailers_precise() {
  Parameters p = two_trailers();
  p["epsilon"] = 1e-5;
  p["delta"] = 1e-5;
  p["settle_timeout"] = 5.0;
  return p;
}

// Backward along -x to a cusp, then forward up and to the right (tractor guidance there: positive
// offsets pulled forward run against Eq. 36).
Plan cusp_plan(double dy = 0) {
  return {{0, dy, 0.0, {}}, {-0.6, dy, {}, {}}, {-0.2, 0.1 + dy, {}, {}}, {0.3, 0.15 + dy, {}, {}}};
}

struct Loop {
  Vehicle<double> plant{{0.0293, 0.15, 6.0},
                        std::vector<TrailerParams<double>>(2, TrailerParams<double>{0.229, 0.048})};
  Eigen::VectorXd q = Eigen::VectorXd::Zero(5);
  Rk4Workspace<double, kDynamic> work{2};
  double t = 0;
  PathStep last;

  void tick(PathFollower& f) {
    last = f.step(t, {q[2], q[3], q[4]}, q.head(2));
    const Velocity<double> u0 = last.control.command;
    for (int i = 0; i < 10; ++i) rk4_step(plant, q, u0, 0.001, work);
    t += 0.01;
  }
};

PathFollower follower(const Parameters& p = two_trailers()) {
  PathFollower f;
  f.configure(p);
  f.start(cusp_plan());
  return f;
}

constexpr int kReplanEvery = 100;  // 1 Hz at 100 Hz

// The same plan handed over every second: the tracked point projects onto itself (Newton on the
// spline, exact to rounding), the time law inverted by bisection gives back the same segment
// time, the heading's branch and the controllers' memories are kept. The closed loop is the same
// as without replanning to rounding; stated tolerance 1e-6 m (and rad) on every state over the
// run (measured 3e-15 and 5e-12). set_plan every second instead restarts the profile from min_speed
// each time and falls behind by decimetres: the comparison can fail. Two tunings: the default one
// (the goal is reached at ~22 s, the cusp's set-point within the step it is reached) and a
// precise one (both set-points held, replans arrive there too).
TEST(PlanUpdate, SamePlanEverySecondGivesTheSameRunAsNoReplan) {
  struct Case {
    Parameters parameters;
    int ticks;
    bool goal_reached;
    int cusp_timeouts;
  };
  for (const Case& run :
       {Case{two_trailers(), 3000, true, 0}, Case{two_trailers_precise(), 4000, false, 1}}) {
    PathFollower a = follower(run.parameters), b = follower(run.parameters),
                 c = follower(run.parameters);
    Loop la, lb, lc;
    double max_diff = 0, max_restart_diff = 0;
    int kept = 0, held = 0;
    for (int k = 0; k < run.ticks; ++k) {
      if (k > 0 && k % kReplanEvery == 0) {
        if (b.mode() != FollowerMode::goal_reached) {
          const PlanUpdate r = b.update_plan(cusp_plan());
          EXPECT_TRUE(r.kept_progress) << "t = " << lb.t;
          EXPECT_LT(r.offset, 1e-9) << "t = " << lb.t;
          kept += r.kept_progress;
          held += r.settling;
        }
        if (c.mode() != FollowerMode::goal_reached) c.set_plan(cusp_plan());
      }
      la.tick(a);
      lb.tick(b);
      lc.tick(c);
      max_diff = std::max(max_diff, (la.q - lb.q).cwiseAbs().maxCoeff());
      max_restart_diff = std::max(max_restart_diff, (la.q - lc.q).cwiseAbs().maxCoeff());
      ASSERT_EQ(la.last.segment, lb.last.segment) << "t = " << la.t;
      ASSERT_EQ(la.last.mode, lb.last.mode) << "t = " << la.t;
    }
    EXPECT_EQ(a.mode() == FollowerMode::goal_reached, run.goal_reached);
    EXPECT_EQ(b.mode(), a.mode());
    EXPECT_EQ(b.progress().cusps_passed, 1);
    EXPECT_EQ(b.progress().cusp_timeouts, run.cusp_timeouts);
    EXPECT_GE(kept, 20);
    if (!run.goal_reached) {
      EXPECT_GE(held, 15);  // 5 s at the cusp, ~13 s at the goal
    }
    EXPECT_LT(max_diff, 1e-6);
    EXPECT_GT(max_restart_diff, 0.1);
    std::printf(
        "same plan at 1 Hz: %d kept (%d holding a set-point), max |q - q_no_replan| = "
        "%.3g; restarting instead: %.3g\n",
        kept, held, max_diff, max_restart_diff);
  }
}

// A plan moved 5 cm to the left (+y) halfway along the first, straight segment. The first
// segment is the straight line y = dy (start heading 0 along the chord, natural end), so the
// tracked point projects straight across: offset 0.05 m, the same u and so the same segment time
// and speed. The reference is on the new plan at once, and within 15 s the last trailer is
// within 1 cm of it (the straight segment lasts ~17 s; the VFO's transient is ~5 s at k_p = 1).
TEST(PlanUpdate, ShiftedPlanIsPickedUp) {
  PathFollower f = follower();
  Loop l;
  while (l.t < 6.0) l.tick(f);
  ASSERT_EQ(l.last.mode, FollowerMode::tracking);
  const double tau = l.last.segment_time, v = l.last.reference.unicycle[1];
  const PlanUpdate r = f.update_plan(cusp_plan(0.05));
  EXPECT_TRUE(r.kept_progress);
  EXPECT_EQ(r.segment, 0);
  EXPECT_NEAR(r.offset, 0.05, 1e-9);
  EXPECT_NEAR(r.segment_time, tau, 1e-6);  // resumes where the last step was
  EXPECT_EQ(r.start_speed, 0.0);
  l.tick(f);
  EXPECT_NEAR(l.last.reference.posture.y, 0.05, 1e-12);
  EXPECT_NEAR(l.last.reference.unicycle[1], v, 1e-3);  // one step further on the same profile
  while (l.t < 21.0) l.tick(f);
  ASSERT_EQ(l.last.segment, 0);
  EXPECT_NEAR(l.q[4], 0.05, 0.01);
}

// A planner replanning from where the vehicle is hands over a plan whose start is the tracked
// point. Built as usual it would start at min_speed (0.01 m/s); update_plan builds it to start at
// the current reference speed, so the speed goes on. set_plan of the same plan starts at 0.01.
TEST(PlanUpdate, PlanFromWhereTheVehicleIsKeepsTheSpeed) {
  PathFollower f = follower();
  Loop l;
  while (l.t < 6.0) l.tick(f);
  const ReferenceSample<double> now = l.last.reference;
  const double v_now = std::abs(now.unicycle[1]);
  ASSERT_GT(v_now, 0.05);  // well above min_speed, on the way to max_speed 0.08
  Plan rest{{now.posture.x, now.posture.y, now.posture.theta, {}}};
  for (std::size_t i = 1; i < cusp_plan().size(); ++i) rest.push_back(cusp_plan()[i]);
  const PlanUpdate r = f.update_plan(rest);
  EXPECT_TRUE(r.kept_progress);
  EXPECT_EQ(r.segment, 0);
  EXPECT_LT(r.offset, 1e-9);
  EXPECT_EQ(r.start_speed, v_now);
  EXPECT_LT(r.segment_time, 1e-6);
  l.tick(f);
  EXPECT_NEAR(std::abs(l.last.reference.unicycle[1]), v_now, 1e-3);

  PathFollower g = follower();
  Loop m;
  while (m.t < 6.0) m.tick(g);
  g.set_plan(rest);
  m.tick(g);
  EXPECT_NEAR(std::abs(m.last.reference.unicycle[1]), 0.01, 1e-9);
}

// Holding the cusp's set-point, the same plan again keeps holding it, with the time held so far.
TEST(PlanUpdate, AtTheCuspTheSetPointIsKeptWithItsTime) {
  PathFollower f = follower(two_trailers_precise());
  Loop l;
  while (l.last.mode != FollowerMode::settling && l.t < 60) l.tick(f);
  ASSERT_EQ(l.last.mode, FollowerMode::settling);
  l.tick(f);
  l.tick(f);
  const double held = l.last.segment_time;
  const PlanUpdate r = f.update_plan(cusp_plan());
  EXPECT_TRUE(r.settling);
  EXPECT_EQ(r.segment, 0);
  EXPECT_NEAR(r.segment_time, held, 1e-12);
  l.tick(f);
  EXPECT_EQ(l.last.mode, FollowerMode::settling);
  EXPECT_NEAR(l.last.segment_time, held + 0.01, 1e-9);
}

// At the goal, the same plan again (a replan that arrives before the goal checker has said so)
// keeps the goal reached; a plan to another goal is a new start from its first segment.
TEST(PlanUpdate, AtTheGoalTheSamePlanKeepsItAndAnotherGoalRestarts) {
  PathFollower f = follower();
  Loop l;
  while (l.last.mode != FollowerMode::goal_reached && l.t < 60) l.tick(f);
  ASSERT_EQ(l.last.mode, FollowerMode::goal_reached);
  const PlanUpdate same = f.update_plan(cusp_plan());
  EXPECT_TRUE(same.kept_progress);
  EXPECT_EQ(same.segment, 1);
  l.tick(f);
  EXPECT_EQ(l.last.mode, FollowerMode::goal_reached);
  EXPECT_EQ(l.last.control.command[1], 0.0);
  const PlanUpdate other = f.update_plan({{0.3, 0.15, 0.0, {}}, {-0.2, 0.15, 0.0, {}}});
  EXPECT_FALSE(other.kept_progress);
  EXPECT_EQ(f.mode(), FollowerMode::tracking);
  EXPECT_EQ(f.progress().segment, 0);
}

// Before the first step there is no progress to keep: update_plan is set_plan. A plan that cannot
// be built keeps the old one, which goes on.
TEST(PlanUpdate, BeforeTheFirstStepAndOnABadPlan) {
  PathFollower f = follower();
  const PlanUpdate first = f.update_plan(cusp_plan(0.05));
  EXPECT_FALSE(first.kept_progress);
  EXPECT_EQ(f.plan().segments[0].start.y, 0.05);
  Loop l;
  while (l.t < 3.0) l.tick(f);
  try {
    f.update_plan({{0, 0, {}, {}}});
    FAIL() << "a plan of one waypoint";
  } catch (const PathError& e) {
    EXPECT_STREQ(e.what(), "waypoints: must list at least 2 waypoints (got 1)");
  }
  const double tau = l.last.segment_time;
  l.tick(f);
  EXPECT_EQ(l.last.mode, FollowerMode::tracking);
  EXPECT_NEAR(l.last.segment_time, tau + 0.01, 1e-9);
  PathFollower unconfigured;
  EXPECT_THROW(unconfigured.update_plan(cusp_plan()), LifecycleError);
}

}  // namespace
}  // namespace ntrailer

namespace ntrailer {
namespace {

// A Nav2-like dense plan: 1 m east at 1 cm (forward, heading 0), then straight back 0.5 m west
// (a cusp at (1, 0)). Thinned at 0.1 m, neighbours kept lie at least 0.05 m apart and at most one
// dense step (0.01 m) past 0.1 m, or 0.15 m + a step where one gave way to the cusp or goal.
TEST(ThinPlan, KeepsEndsCuspsAndSpacing) {
  Plan dense;
  for (int i = 0; i <= 100; ++i) dense.push_back({0.01 * i, 0, {}, {}});
  for (int i = 1; i <= 50; ++i) dense.push_back({1.0 - 0.01 * i, 0, {}, {}});
  dense.front().theta = 0.0;
  const Plan thin = thin_plan(dense, 0.1);
  ASSERT_GE(thin.size(), 15u);
  EXPECT_EQ(thin.front().theta, 0.0);
  EXPECT_EQ(thin.back().x, dense.back().x);
  bool has_cusp = false;
  for (std::size_t i = 1; i < thin.size(); ++i) {
    const double d = std::hypot(thin[i].x - thin[i - 1].x, thin[i].y - thin[i - 1].y);
    EXPECT_GE(d, 0.05 - 1e-12) << "waypoint " << i;
    EXPECT_LE(d, 0.15 + 0.01 + 1e-12) << "waypoint " << i;
    has_cusp = has_cusp || (std::abs(thin[i].x - 1.0) < 1e-12 && thin[i].y == 0.0);
  }
  EXPECT_TRUE(has_cusp);
  // build_path finds the same one cusp in the thinned plan.
  const Vehicle<double> v{
      {0.0293, 0.15, 6.0},
      std::vector<TrailerParams<double>>(2, TrailerParams<double>{0.229, 0.048})};
  PathLimits<double> l;
  l.max_curvature = 5;
  EXPECT_EQ(build_path(thin, 1.0, l, v).segments.size(), 2u);
  try {
    thin_plan(dense, 0.0);
    FAIL() << "spacing 0";
  } catch (const PathError& e) {
    EXPECT_STREQ(e.what(), "plan_spacing: must be a finite number > 0 (got 0)");
  }
}

// build_path's start speed: its rule, and a first segment that starts at it.
TEST(ThinPlan, StartSpeedRuleAndEffect) {
  const Vehicle<double> v{
      {0.0293, 0.15, 6.0},
      std::vector<TrailerParams<double>>(2, TrailerParams<double>{0.229, 0.048})};
  const Plan p{{0, 0, 0.0, {}}, {-0.5, 0, {}, {}}, {-1.0, 0, 0.0, {}}};
  try {
    build_path(p, -1.0, PathLimits<double>{}, v, -1.0);
    FAIL() << "start speed -1";
  } catch (const PathError& e) {
    EXPECT_STREQ(e.what(), "start_speed: must be a finite number >= 0 (got -1)");
  }
  const PathPlan<double> from_rest = build_path(p, -1.0, PathLimits<double>{}, v);
  const PathPlan<double> moving = build_path(p, -1.0, PathLimits<double>{}, v, 0.07);
  EXPECT_NEAR(from_rest.segments[0].trajectory.evaluate(0).velocity.norm(), 0.01, 1e-9);
  EXPECT_NEAR(moving.segments[0].trajectory.evaluate(0).velocity.norm(), 0.07, 1e-9);
  // Both end at min_speed: 1 m is long enough to brake from 0.07 at 0.05 m/s^2.
  EXPECT_NEAR(moving.segments[0].trajectory.evaluate(moving.duration()).velocity.norm(), 0.01,
              1e-9);
}

// Every parameter path_follower_parameters() lists is one configure() knows, with its type.
TEST(ThinPlan, ParameterListIsWhatConfigureReads) {
  const Parameters base{{"wheel_radius", 0.0293},
                        {"wheel_base", 0.15},
                        {"trailer_lengths", std::vector<double>{0.229}},
                        {"hitch_offsets", std::vector<double>{0.048}},
                        {"k_a", 2.0},
                        {"k_p", 1.0}};
  ASSERT_EQ(path_follower_parameters().size(), 23u);
  for (const ParameterName& n : path_follower_parameters()) {
    Parameters p = base;
    if (!p.count(n.name)) {
      if (n.list)
        p[n.name] = std::vector<double>{1.0};
      else
        p[n.name] = std::string(n.name) == "sigma" ? 1.0 : 0.5;
    }
    PathFollower f;
    try {
      f.configure(p);
    } catch (const ConfigurationError& e) {
      EXPECT_EQ(std::string(e.what()).find("not a known parameter"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find("must be a"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ntrailer
