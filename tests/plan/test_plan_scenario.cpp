// reference.plan in the scenario: the keys' exact refusals, the planner's refusals naming
// reference.plan.goal or initial, the written scenario read back, and planned runs tracked with
// every body's footprint and every joint checked at every logged instant.
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/plan/planner.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

namespace {
using namespace ntrailer;

// Obstacles only (no map file): a lane with a bay between two boxes, reversed into.
const std::string kValid = R"(name: plan-ok
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0,
            footprint: {front: 0.10, rear: 0.06, width: 0.20}}
  trailers:
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.8,
       footprint: {front: 0.05, rear: 0.10, width: 0.18}}
controller:
  task: path
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  epsilon: 0.01
  w: 0.0316227766016838
  delta: 0.02
  joint_guard: {recovery: false}
reference:
  plan:
    obstacles: [[[1.0, -1.5], [1.25, -1.5], [1.25, -0.7], [1.0, -0.7]],
                [[1.75, -1.5], [2.0, -1.5], [2.0, -0.7], [1.75, -0.7]],
                [[-1.5, -1.6], [3.0, -1.6], [3.0, -1.5], [-1.5, -1.5]]]
    goal: {x: 1.5, y: -1.1, theta: 1.5707963267948966}
    clearance: 0.03
    limits: {max_speed: 0.08, min_speed: 0.01, max_acceleration: 0.03}
    time_limit: 5.0
initial: {beta: [0.0], theta: 0.0, x: -0.8, y: 0.3}
simulation: {duration: 110.0, control_period: 0.01, substeps: 10}
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

std::string message_of(const std::string& text) {
  try {
    parse_scenario(text, "plan.yaml");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
    return e.what();
  }
  return "(loaded)";
}

TEST(PlanScenario, ValidPlanLoadsAndSetsSigmaFromThePlan) {
  const Scenario sc = parse_scenario(kValid, "plan.yaml");
  ASSERT_TRUE(sc.path && sc.path->planned);
  EXPECT_EQ(sc.controller.vfo.sigma, sc.path->planned->first_direction());
  EXPECT_GE(sc.path->plan.segments.size(), 2u);  // forward, cusp, backward into the bay
  const Posture<double> end = sc.path->plan.segments.back().end;
  const PlannerParams defaults;  // within the goal tolerances (exactly on it after a shot)
  EXPECT_LE(std::hypot(end.x - 1.5, end.y + 1.1), defaults.goal_position_tolerance + 1e-9);
  EXPECT_LE(std::abs(end.theta - 1.5707963267948966), defaults.goal_heading_tolerance + 1e-9);
}

TEST(PlanScenario, EachBrokenKeyGetsItsExactMessage) {
  const struct {
    std::string text;
    const char* message;
  } cases[] = {
      {replace(kValid, "footprint: {front: 0.10, rear: 0.06, width: 0.20}",
               "footprint: {front: 0.10, rear: 0.06, width: 0}"),
       "vehicle.tractor.footprint.width: must be > 0 (got 0)"},
      {replace(kValid, "footprint: {front: 0.10, rear: 0.06, width: 0.20}",
               "footprint: {front: -0.10, rear: 0.06, width: 0.2}"),
       "vehicle.tractor.footprint.front: must lie ahead of the rear end (front + rear > 0, rear = "
       "0.06) (got -0.1)"},
      {replace(kValid, "footprint: {front: 0.05, rear: 0.10, width: 0.18}",
               "footprint: {front: 0.05, width: 0.18}"),
       "vehicle.trailers[0].footprint.rear: is required (got nothing)"},
      {replace(kValid, ",\n       footprint: {front: 0.05, rear: 0.10, width: 0.18}}", "}"),
       "vehicle.trailers[0].footprint: is required with reference.plan (the planner checks every "
       "body) (got nothing)"},
      {replace(kValid, "    clearance: 0.03\n", "    clearance: -0.01\n"),
       "reference.plan.clearance: must be >= 0 (got -0.01)"},
      {replace(kValid, "    time_limit: 5.0\n", "    time_limit: 0\n"),
       "reference.plan.time_limit: must lie in (0, 3600] (got 0)"},
      {replace(kValid, "    goal: {x: 1.5, y: -1.1, theta: 1.5707963267948966}\n", ""),
       "reference.plan.goal: is required (got nothing)"},
      {replace(kValid, "    time_limit: 5.0\n", "    time_limits: 5.0\n"),
       "reference.plan.time_limits: is not a known key; did you mean 'time_limit'? (got "
       "'time_limits')"},
      {replace(kValid, "[[-1.5, -1.6], [3.0, -1.6], [3.0, -1.5], [-1.5, -1.5]]",
               "[[-1.5, -1.6], [3.0, -1.6]]"),
       "reference.plan.obstacles[2]: must be a polygon of at least 3 vertices [x, y] (got a list)"},
      {replace(kValid, "  plan:\n    obstacles:", "  plan:\n    map: nowhere.yaml\n    obstacles:"),
       "reference.plan.map: names a file that does not exist (got 'nowhere.yaml')"},
      {replace(kValid, "  plan:\n    obstacles:", "  plan:\n    clearance_: 1\n    obstacles:"),
       "reference.plan.clearance_: is not a known key; did you mean 'clearance'? (got "
       "'clearance_')"},
  };
  for (const auto& c : cases) EXPECT_EQ(message_of(c.text), c.message);
}

TEST(PlanScenario, GoalInAnObstacleIsRefusedNamingTheGoal) {
  EXPECT_EQ(message_of(replace(kValid, "goal: {x: 1.5, y: -1.1", "goal: {x: 1.1, y: -1.1")),
            "reference.plan.goal: must leave room for the last trailer's footprint with 0.03 m "
            "clearance (got an obstacle at x = 1.1, y = -1.1)");
}

TEST(PlanScenario, StartInAnObstacleIsRefusedNamingInitial) {
  EXPECT_EQ(message_of(replace(kValid, "x: -0.8, y: 0.3}", "x: 1.1, y: -0.9}")),
            "initial: must keep every body's footprint 0.03 m (clearance) from the map's obstacles "
            "(got a body in collision at x = 1.1, y = -0.9)");
}

TEST(PlanScenario, UnreachableGoalIsRefusedNamingTheGoal) {
  // The bay closed by a wall across its mouth: the goal is free but no corridor leads there.
  const std::string closed =
      replace(kValid, "[[-1.5, -1.6], [3.0, -1.6]",
              "[[1.0, -0.75], [2.0, -0.75], [2.0, -0.6], [1.0, -0.6]], [[-1.5, -1.6], [3.0, -1.6]");
  EXPECT_EQ(message_of(closed),
            "reference.plan.goal: cannot be reached from initial: no free corridor joins them (got "
            "no 2-D path for the last trailer)");
}

TEST(PlanScenario, TheWrittenScenarioReadsBackToTheSamePlan) {
  const Scenario a = parse_scenario(kValid, "plan.yaml");
  const std::string yaml = scenario_to_yaml(a);
  EXPECT_NE(yaml.find("footprint:"), std::string::npos);
  EXPECT_NE(yaml.find("plan:"), std::string::npos);
  const Scenario b = parse_scenario(yaml, "again.yaml");
  EXPECT_EQ(scenario_to_yaml(b), yaml);
  ASSERT_EQ(a.path->waypoints.size(), b.path->waypoints.size());
  for (std::size_t i = 0; i < a.path->waypoints.size(); ++i) {
    EXPECT_EQ(a.path->waypoints[i].x, b.path->waypoints[i].x);
    EXPECT_EQ(a.path->waypoints[i].y, b.path->waypoints[i].y);
  }
}

TEST(PlanScenario, PlanningIsDeterministic) {
  const Scenario a = parse_scenario(kValid, "plan.yaml");
  const Scenario b = parse_scenario(kValid, "plan.yaml");
  ASSERT_EQ(a.path->planned->states.size(), b.path->planned->states.size());
  for (std::size_t k = 0; k < a.path->planned->states.size(); ++k)
    EXPECT_EQ(a.path->planned->states[k], b.path->planned->states[k]);
  EXPECT_EQ(a.path->planned->expansions, b.path->planned->expansions);
}

// Every logged instant of a run: every body's footprint against the obstacles (clearance 0: the
// plan's clearance is what the tracking error may use) and every joint against its limit.
void expect_run_collision_free(const Scenario& sc, const RunResult& r) {
  const int n = sc.trailer_count();
  const PlanSpec& spec = *sc.path->plan_spec;
  OccupancyGrid grid(-3, -3, 0.01, 800, 700);
  for (const auto& p : spec.obstacles) grid.fill_polygon(p);
  grid.compute_distance_field();
  PlanRequest rq{sc.vehicle(), *sc.tractor_footprint, {}, grid, {}, {}};
  for (const auto& f : sc.trailer_footprints) rq.trailers.push_back(*f);
  const TrajectoryTable& t = r.trajectory;
  std::vector<int> cols;
  for (int i = 1; i <= n; ++i) cols.push_back(t.column("beta_" + std::to_string(i)));
  for (const char* c : {"theta_N", "x_N", "y_N"}) cols.push_back(t.column(c));
  Eigen::VectorXd q(n + 3);
  std::size_t collisions = 0, excess = 0;
  for (std::size_t row = 0; row < t.rows(); ++row) {
    for (int i = 0; i < n + 3; ++i) q[i] = t.at(row, cols[std::size_t(i)]);
    collisions += !configuration_free(rq, q, 0.0);
    for (int i = 0; i < n; ++i) excess += std::abs(q[i]) > sc.trailers[std::size_t(i)].joint_limit;
  }
  EXPECT_EQ(collisions, 0u);
  EXPECT_EQ(excess, 0u);
}

TEST(PlanScenario, PlannedRunsReachTheGoalWithoutCollisionForOneAndTwoTrailers) {
  for (int n = 1; n <= 2; ++n) {
    SCOPED_TRACE(n);
    std::string text = kValid;
    if (n == 2)
      text = replace(replace(text, "initial: {beta: [0.0]", "initial: {beta: [0.0, 0.0]"),
                     "controller:\n",
                     "    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.8,\n"
                     "       footprint: {front: 0.05, rear: 0.10, width: 0.18}}\ncontroller:\n");
    const Scenario sc = parse_scenario(text, "plan.yaml");
    ASSERT_EQ(sc.trailer_count(), n);
    const RunResult r = run_scenario(sc);
    ASSERT_TRUE(r.summary.path);
    EXPECT_TRUE(r.summary.path->goal_reached);
    expect_run_collision_free(sc, r);
  }
}

}  // namespace
