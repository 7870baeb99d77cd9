// controller.type and the comparators' blocks (controller.nmpc, .lqr, .pure_pursuit,
// .path_dwell): each broken value with the exact message it must produce, the task refusals,
// and a block of another type than the chosen one kept and written back.
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {
using namespace ntrailer;

// A valid tracking scenario; each case below adds or changes one key of its controller.
const std::string kTracking = R"(name: ok
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 1.2}
controller:
  task: tracking
  k_a: 2.0
  k_p: 1.0
  sigma: -1
  epsilon: 0.02
reference:
  trajectory: {type: circle, radius: 0.5, omega: 0.2}
initial: {beta: [0], theta: 0.0, x: 0.5, y: 0.0}
simulation: {duration: 1.0, control_period: 0.01, substeps: 10}
)";

const std::string kSetPoint = R"(name: ok
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: set_point
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: -1
  epsilon: 0.01
  w: 0.0316227766
  delta: 0.02
reference:
  set_point: {theta: 0.0, x: -0.7, y: 0.0}
initial: {beta: [0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 1.0, control_period: 0.01, substeps: 10}
)";

const std::string kPath = R"(name: ok
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: path
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: 1
  epsilon: 0.01
  w: 0.0316227766
  delta: 0.02
reference:
  path:
    waypoints: [[-0.8, 0.0, 0.0], [0.0, 0.0], [0.5, 0.1]]
initial: {beta: [0], theta: 0.0, x: -0.8, y: 0.0}
simulation: {duration: 1.0, control_period: 0.01, substeps: 10}
)";

// The base with `lines` (each "  key: value", two-space indented) added to its controller.
std::string with(const std::string& base, const std::string& lines) {
  std::string text = base;
  const std::string at = "controller:\n";
  text.insert(text.find(at) + at.size(), lines);
  return text;
}

std::string message_of(const std::string& text) {
  try {
    parse_scenario(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

struct BadCase {
  std::string text;
  const char* message;
};

TEST(ComparatorSchema, EachBrokenKeyGetsItsExactMessage) {
  const std::vector<BadCase> cases{
      {with(kTracking, "  type: nmcp\n"),
       "controller.type: must be vfo, nmpc, lqr or pure_pursuit; did you mean 'nmpc'? (got "
       "'nmcp')"},
      {with(kTracking, "  type: banana\n"),
       "controller.type: must be vfo, nmpc, lqr or pure_pursuit (got 'banana')"},
      {with(kTracking, "  type: [nmpc]\n"), "controller.type: must be a string (got a list)"},
      {with(kTracking, "  typ: nmpc\n"),
       "controller.typ: is not a known key; did you mean 'type'? (got 'typ')"},
      {with(kTracking, "  nmpc: {horizn: 10}\n"),
       "controller.nmpc.horizn: is not a known key; did you mean 'horizon'? (got 'horizn')"},
      {with(kTracking, "  nmpc: {hessian: exakt}\n"),
       "controller.nmpc.hessian: must be exact or limited_memory; did you mean 'exact'? (got "
       "'exakt')"},
      {with(kTracking, "  nmpc: {horizon: 0}\n"),
       "controller.nmpc.horizon: must be an integer in [1, 500] (got 0)"},
      {with(kTracking, "  nmpc: {horizon: 2.5}\n"),
       "controller.nmpc.horizon: must be an integer in [1, 500] (got 2.5)"},
      {with(kTracking, "  nmpc: {horizon: 501}\n"),
       "controller.nmpc.horizon: must be an integer in [1, 500] (got 501)"},
      {with(kTracking, "  nmpc: {step: 0}\n"), "controller.nmpc.step: must be > 0 (got 0)"},
      {with(kTracking, "  nmpc: {step: .nan}\n"),
       "controller.nmpc.step: must be a finite number (got .nan)"},
      {with(kTracking, "  nmpc: {rk4_substeps: 101}\n"),
       "controller.nmpc.rk4_substeps: must be an integer in [1, 100] (got 101)"},
      {with(kTracking, "  nmpc: {q_position: -1}\n"),
       "controller.nmpc.q_position: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {q_orientation: -1}\n"),
       "controller.nmpc.q_orientation: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {q_joint: -1}\n"),
       "controller.nmpc.q_joint: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {r_omega: -1}\n"),
       "controller.nmpc.r_omega: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {r_v: -1}\n"), "controller.nmpc.r_v: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {r_domega: -1}\n"),
       "controller.nmpc.r_domega: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {r_dv: -1}\n"), "controller.nmpc.r_dv: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {terminal_weight: -1}\n"),
       "controller.nmpc.terminal_weight: must be >= 0 (got -1)"},
      {with(kTracking, "  nmpc: {max_iterations: 0}\n"),
       "controller.nmpc.max_iterations: must be an integer in [1, 10000] (got 0)"},
      {with(kTracking, "  nmpc: {max_cpu_time: 0}\n"),
       "controller.nmpc.max_cpu_time: must be > 0 (got 0)"},
      {with(kTracking, "  nmpc: {tolerance: -1e-6}\n"),
       "controller.nmpc.tolerance: must be > 0 (got -1e-06)"},
      {with(kTracking, "  nmpc: {joint_limit_margin: -0.1}\n"),
       "controller.nmpc.joint_limit_margin: must be >= 0 (got -0.1)"},
      // The margin is kept inside each joint limit: a margin of the whole limit leaves nothing.
      {with(kTracking, "  nmpc: {joint_limit_margin: 1.2}\n"),
       "controller.nmpc.joint_limit_margin: must be below every joint limit "
       "(vehicle.trailers[0].joint_limit = 1.2) (got 1.2)"},
      {with(kTracking, "  nmpc: {solve_every: 0}\n"),
       "controller.nmpc.solve_every: must be an integer in [1, 1000000] (got 0)"},
      {with(kTracking, "  nmpc: 3\n"), "controller.nmpc: must be a mapping (got 3)"},
      {with(kTracking, "  lqr: {q_position: -1}\n"),
       "controller.lqr.q_position: must be >= 0 (got -1)"},
      {with(kTracking, "  lqr: {q_orientation: -1}\n"),
       "controller.lqr.q_orientation: must be >= 0 (got -1)"},
      {with(kTracking, "  lqr: {q_joint: -1}\n"), "controller.lqr.q_joint: must be >= 0 (got -1)"},
      // R must be positive definite for the Riccati equation's R^-1.
      {with(kTracking, "  lqr: {r_omega: 0}\n"), "controller.lqr.r_omega: must be > 0 (got 0)"},
      {with(kTracking, "  lqr: {r_v: 0}\n"), "controller.lqr.r_v: must be > 0 (got 0)"},
      {with(kTracking, "  lqr: {terminal_weight: -1}\n"),
       "controller.lqr.terminal_weight: must be >= 0 (got -1)"},
      {with(kTracking, "  lqr: {q_pos: 1}\n"),
       "controller.lqr.q_pos: is not a known key here; known keys: q_position, q_orientation, "
       "q_joint, r_omega, r_v, terminal_weight (got 'q_pos')"},
      {with(kTracking, "  pure_pursuit: {lookahead_time: 0}\n"),
       "controller.pure_pursuit.lookahead_time: must be > 0 (got 0)"},
      {with(kTracking, "  pure_pursuit: {min_lookahead: 0}\n"),
       "controller.pure_pursuit.min_lookahead: must be > 0 (got 0)"},
      {with(kTracking, "  pure_pursuit: {max_lookahead: 0.05}\n"),
       "controller.pure_pursuit.max_lookahead: must be >= "
       "controller.pure_pursuit.min_lookahead (0.1) (got 0.05)"},
      {with(kTracking, "  pure_pursuit: {regulated_min_radius: -1}\n"),
       "controller.pure_pursuit.regulated_min_radius: must be >= 0 (got -1)"},
      {with(kTracking, "  pure_pursuit: {k_along: -0.5}\n"),
       "controller.pure_pursuit.k_along: must be >= 0 (got -0.5)"},
      {with(kTracking, "  path_dwell: 1\n"),
       "controller.path_dwell: applies to the path task only (got 1)"},
      {with(kPath, "  path_dwell: -1\n"), "controller.path_dwell: must be >= 0 (got -1)"},
      // Brockett: no smooth static feedback stabilises a nonholonomic set-point.
      {with(kSetPoint, "  type: lqr\n"),
       "controller.type: lqr cannot do the set-point task: no smooth static feedback stabilises "
       "a nonholonomic vehicle at a point (Brockett); give a path to the goal (controller.task: "
       "path) (got 'lqr')"},
      {with(kSetPoint, "  type: pure_pursuit\n"),
       "controller.type: pure_pursuit cannot do the set-point task: it needs a path to look "
       "ahead on; give a path to the goal (controller.task: path) (got 'pure_pursuit')"},
      // The pull-up resumes the cascade's task; LQR and pure pursuit run inside k_g only.
      {with(kTracking, "  type: lqr\n"),
       "controller.joint_guard.recovery: must be false with controller.type lqr: the pull-up "
       "resumes the cascade's task only; the guard's factor k_g holds the joint limits (got "
       "true)"},
      {with(kTracking, "  type: pure_pursuit\n"),
       "controller.joint_guard.recovery: must be false with controller.type pure_pursuit: the "
       "pull-up resumes the cascade's task only; the guard's factor k_g holds the joint limits "
       "(got true)"},
  };
  for (const BadCase& c : cases) EXPECT_EQ(message_of(c.text), c.message) << c.text;
}

TEST(ComparatorSchema, EveryTaskAcceptsTheTypesThatCanDoIt) {
  for (const char* t : {"vfo", "nmpc", "lqr", "pure_pursuit"}) {
    EXPECT_EQ(message_of(with(
                  kTracking, std::string("  type: ") + t + "\n  joint_guard: {recovery: false}\n")),
              "(accepted)")
        << t;
    EXPECT_EQ(message_of(with(kPath, std::string("  type: ") + t + "\n")), "(accepted)") << t;
  }
  for (const char* t : {"vfo", "nmpc"})
    EXPECT_EQ(message_of(with(kSetPoint, std::string("  type: ") + t + "\n")), "(accepted)") << t;
}

TEST(ComparatorSchema, DefaultsAreTheStructsAndTheTypeIsVfo) {
  const Scenario sc = parse_scenario(kTracking);
  const ComparatorParams d;
  EXPECT_EQ(sc.comparator.type, ControllerType::vfo);
  EXPECT_EQ(sc.comparator.nmpc.horizon, d.nmpc.horizon);
  EXPECT_EQ(sc.comparator.lqr.q_position, d.lqr.q_position);
  EXPECT_EQ(sc.comparator.pure_pursuit.lookahead_time, d.pure_pursuit.lookahead_time);
  EXPECT_EQ(parse_scenario(kPath).comparator.path_dwell, d.path_dwell);
}

// One file carries every tuned block whichever type it runs: the blocks of the other types are
// read, kept and written back, so that a compare run that switches the type finds them.
TEST(ComparatorSchema, BlocksOfOtherTypesAreKeptAndWrittenBack) {
  const Scenario sc = parse_scenario(with(
      kPath,
      "  type: lqr\n  path_dwell: 0.5\n  nmpc: {horizon: 7, step: 0.2, hessian: limited_memory, "
      "max_cpu_time: 0.05}\n  lqr: {q_position: 3, r_v: 0.5}\n  pure_pursuit: {k_along: 0.25}\n"));
  EXPECT_EQ(sc.comparator.type, ControllerType::lqr);
  EXPECT_EQ(sc.comparator.path_dwell, 0.5);
  EXPECT_EQ(sc.comparator.nmpc.horizon, 7);
  EXPECT_EQ(sc.comparator.nmpc.step, 0.2);
  EXPECT_EQ(sc.comparator.nmpc.hessian, NmpcHessian::limited_memory);
  EXPECT_EQ(sc.comparator.nmpc.max_cpu_time, 0.05);
  EXPECT_EQ(sc.comparator.lqr.q_position, 3);
  EXPECT_EQ(sc.comparator.lqr.r_v, 0.5);
  EXPECT_EQ(sc.comparator.pure_pursuit.k_along, 0.25);
  const std::string yaml = scenario_to_yaml(sc);
  for (const char* key :
       {"type: \"lqr\"", "path_dwell: 0.5", "horizon: 7", "hessian: \"limited_memory\"",
        "max_cpu_time: 0.05", "q_position: 3", "k_along: 0.25"})
    EXPECT_NE(yaml.find(key), std::string::npos) << key << "\n" << yaml;
  const Scenario again = parse_scenario(yaml);
  EXPECT_EQ(scenario_to_yaml(again), yaml);
  EXPECT_EQ(again.comparator.nmpc.hessian, NmpcHessian::limited_memory);
  // The default CPU budget (1 s) is written like any finite value; the new NMPC keys too.
  const std::string defaults = scenario_to_yaml(parse_scenario(kTracking));
  for (const char* key : {"max_cpu_time: 1", "terminal_cost: \"riccati\"", "jackknife_limit: 1.4"})
    EXPECT_NE(defaults.find(key), std::string::npos) << key << "\n" << defaults;
  EXPECT_NE(scenario_to_json(sc).find("\"pure_pursuit\":{"), std::string::npos);
}

}  // namespace
