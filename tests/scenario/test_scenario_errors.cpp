// Broken scenario files, each with the exact message it must produce: one line naming the key
// path, the value and the rule.
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <string>

namespace {
using namespace ntrailer;

// A valid set-point scenario (E2A-like) as text; each case below breaks one thing in it.
const std::string kValid = R"(name: ok
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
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
initial: {beta: [0, 0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 1.0, control_period: 0.01, substeps: 10}
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

struct BadCase {
  const char* label;
  std::string text;
  const char* message;
};

std::vector<BadCase> cases() {
  const std::string tracking_ctl =
      "  task: tracking\n  k_a: 2.0\n  k_p: 1.0\n  sigma: -1\n  epsilon: 0.02\n";
  const std::string sp_ctl =
      "  task: set_point\n  k_a: 2.0\n  k_p: 1.0\n  eta: 0.8\n  sigma: -1\n  epsilon: 0.01\n"
      "  w: 0.0316227766\n  delta: 0.02\n";
  return {
      {"zero hitch offset",
       replace(kValid, "- {length: 0.229, hitch_offset: 0.048}\ncontroller",
               "- {length: 0.229, hitch_offset: 0}\ncontroller"),
       "vehicle.trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)"},
      {"negative length", replace(kValid, "{length: 0.229", "{length: -0.2"),
       "vehicle.trailers[0].length: must be a finite number > 0 (got -0.2)"},
      // A subnormal length is > 0 but its inverse, which the kinematics use, is infinite.
      {"subnormal length", replace(kValid, "{length: 0.229", "{length: 4.9e-324"),
       "vehicle.trailers[0].length: must be at least 1e-06 m in magnitude (got 5e-324)"},
      {"micro hitch offset",
       replace(kValid, "- {length: 0.229, hitch_offset: 0.048}\ncontroller",
               "- {length: 0.229, hitch_offset: -1e-9}\ncontroller"),
       "vehicle.trailers[1].hitch_offset: must be at least 1e-06 m in magnitude (got -1e-09)"},
      {"subnormal wheel base", replace(kValid, "wheel_base: 0.15", "wheel_base: 1e-310"),
       "vehicle.tractor.wheel_base: must be at least 1e-06 m (got 1e-310)"},
      {"zero wheel radius", replace(kValid, "wheel_radius: 0.0293", "wheel_radius: 0"),
       "vehicle.tractor.wheel_radius: must be a finite number > 0 (got 0)"},
      {"negative wheel limit", replace(kValid, "max_wheel_speed: 6.0", "max_wheel_speed: -6"),
       "vehicle.tractor.max_wheel_speed: must be > 0 (got -6)"},
      // 0.0293 x 4.9e-324 underflows to 0: no speed would be left (Eq. 41).
      {"subnormal wheel limit",
       replace(kValid, "max_wheel_speed: 6.0", "max_wheel_speed: 4.9e-324"),
       "vehicle.tractor.max_wheel_speed: must keep the Eq. 41 limits r omega_max and 2 r "
       "omega_max / b above 0 (got 5e-324)"},
      {"text for a number", replace(kValid, "wheel_base: 0.15", "wheel_base: wide"),
       "vehicle.tractor.wheel_base: must be a number (got 'wide')"},
      {"infinite number", replace(kValid, "k_a: 2.0", "k_a: .inf"),
       "controller.k_a: must be a finite number (got .inf)"},
      {"eta above k_p", replace(kValid, "eta: 0.8", "eta: 1.0"),
       "controller.eta: must lie in (0, k_p) (Eq. 32) (got 1)"},
      {"w of zero", replace(kValid, "w: 0.0316227766", "w: 0"),
       "controller.w: must lie in (0, 1] (Eq. 17) (got 0)"},
      {"epsilon above delta", replace(kValid, "epsilon: 0.01", "epsilon: 0.05"),
       "controller.epsilon: must not exceed delta for the set-point task (Eq. 33) (got 0.05)"},
      {"sigma of 0.5", replace(kValid, "sigma: -1", "sigma: 0.5"),
       "controller.sigma: must be -1 (backward) or +1 (forward) (got 0.5)"},
      {"unknown task", replace(kValid, "task: set_point", "task: parking"),
       "controller.task: must be set_point, tracking or path (got 'parking')"},
      // A quoted value may hold any character; the message still is one printable line.
      {"task with a newline and a tab",
       replace(kValid, "task: set_point", "task: \"set\\n\\tpoint\""),
       "controller.task: must be set_point, tracking or path (got 'set??point')"},
      {"file name with an escape",
       replace(replace(kValid, sp_ctl, tracking_ctl), "set_point: {theta: 0.0, x: -0.7, y: 0.0}",
               "trajectory: {type: samples, file: \"no\\x1bsuch\\r.csv\"}"),
       "reference.trajectory.file: names a file that cannot be opened (got 'no?such?.csv')"},
      {"misspelt key", replace(kValid, "k_p: 1.0", "kp: 1.0"),
       "controller.kp: is not a known key; did you mean 'k_p'? (got 'kp')"},
      {"missing key", replace(kValid, "  k_p: 1.0\n", ""),
       "controller.k_p: is required (got nothing)"},
      {"beta of the wrong length", replace(kValid, "beta: [0, 0]", "beta: [0, 0, 0]"),
       "initial.beta: must list one joint angle per trailer (2) (got 3 values)"},
      {"model offsets of the wrong length",
       replace(kValid, "  delta: 0.02\n", "  delta: 0.02\n  hitch_offsets: [0.05]\n"),
       "controller.hitch_offsets: must list one value per trailer (2) (got 1 values)"},
      {"zero model offset",
       replace(kValid, "  delta: 0.02\n", "  delta: 0.02\n  hitch_offsets: [0.05, 0]\n"),
       "controller.hitch_offsets[1]: must be non-zero for a non-standard N-trailer (got 0)"},
      {"set-point key in tracking",
       replace(replace(kValid, sp_ctl, tracking_ctl + "  eta: 0.8\n"),
               "set_point: {theta: 0.0, x: -0.7, y: 0.0}",
               "trajectory: {type: ellipse, ax: 0.6, ay: 0.4, omega: 0.1}"),
       "controller.eta: applies to the set_point task only (got 0.8)"},
      {"trajectory in set-point",
       replace(kValid, "set_point: {theta: 0.0, x: -0.7, y: 0.0}",
               "trajectory: {type: ellipse, ax: 0.6, ay: 0.4, omega: 0.1}"),
       "reference.trajectory: applies to the tracking task only (got a trajectory)"},
      {"unknown trajectory type",
       replace(replace(kValid, sp_ctl, tracking_ctl), "set_point: {theta: 0.0, x: -0.7, y: 0.0}",
               "trajectory: {type: spiral, ax: 0.6}"),
       "reference.trajectory.type: must be one of: ellipse, lissajous, line, circle, unicycle, "
       "samples (got 'spiral')"},
      {"standing ellipse",
       replace(replace(kValid, sp_ctl, tracking_ctl), "set_point: {theta: 0.0, x: -0.7, y: 0.0}",
               "trajectory: {type: ellipse, ax: 0.6, ay: 0.4, omega: 0}"),
       "reference.trajectory.omega: must be non-zero for a persistently exciting reference (A2) "
       "(got 0)"},
      {"duration not a multiple of the period", replace(kValid, "duration: 1.0", "duration: 1.005"),
       "simulation.duration: must be an integer multiple of control_period (got 1.005)"},
      {"fractional substeps", replace(kValid, "substeps: 10", "substeps: 2.5"),
       "simulation.substeps: must be an integer in [1, 1000000] (got 2.5)"},
      {"list instead of mapping",
       replace(kValid, "initial: {beta: [0, 0], theta: 0.5, x: 0.3, y: 0.4}", "initial: [0, 0]"),
       "initial: must be a mapping (got a list)"},
      {"no trailers",
       replace(replace(kValid, "    - {length: 0.229, hitch_offset: 0.048}\n", ""),
               "    - {length: 0.229, hitch_offset: 0.048}\n", ""),
       "vehicle.trailers: must be a list of at least 1 trailer (got nothing)"},
      {"unknown estimation method", kValid + "estimation: {enabled: true, method: kalman}\n",
       "estimation.method: must be complementary or ekf (got 'kalman')"},
      {"misspelt estimation key", kValid + "estimation: {latency_compensaton: false}\n",
       "estimation.latency_compensaton: is not a known key; did you mean "
       "'latency_compensation'? (got 'latency_compensaton')"},
      {"negative EKF speed noise", kValid + "estimation: {speed_noise: -0.1}\n",
       "estimation.speed_noise: must be >= 0 (got -0.1)"},
      {"zero EKF initial position std", kValid + "estimation: {initial_position_std: 0}\n",
       "estimation.initial_position_std: must be > 0 (got 0)"},
      // 0.4 s = 40 control periods: past the 32 the delayed-fusion history holds.
      {"latency past the fusion history",
       kValid + "sensors: {vision: {period: 0.5, latency: 0.4}}\nestimation: {enabled: true}\n",
       "sensors.vision.latency: must be within 32 control periods with "
       "estimation.latency_compensation (got 0.4)"},
      {"joint encoder offset past a turn",
       kValid + "sensors: {joint_encoders: {offset: 1.7976931348623157e308}}\n",
       "sensors.joint_encoders.offset: must lie in [-2 pi, 2 pi] (got 1.7976931348623157e+308)"},
      {"empty file", "", "test.yaml: is empty; expected a scenario mapping"},
      {"not a mapping", "just text",
       "test.yaml: must be a mapping of scenario sections (got just text)"},
      {"YAML syntax", "vehicle: {tractor: [1, 2",
       "test.yaml:1:1: not valid YAML: end of sequence flow not found"},
  };
}

TEST(ScenarioErrors, TheValidBaseLoads) {
  const Scenario sc = parse_scenario(kValid, "test.yaml");
  EXPECT_EQ(sc.name, "ok");
  EXPECT_EQ(sc.trailer_count(), 2);
  EXPECT_EQ(sc.simulation.periods(), 100);
}

TEST(ScenarioErrors, EachBrokenFileGetsItsExactMessage) {
  for (const BadCase& c : cases()) {
    SCOPED_TRACE(c.label);
    try {
      parse_scenario(c.text, "test.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()), c.message);
    }
  }
}

TEST(ScenarioErrors, OptionalKeysTakeTheirDefaults) {
  const Scenario sc =
      parse_scenario(replace(replace(kValid, "max_wheel_speed: 6.0", "max_wheel_speed: 6.0"),
                             "simulation: {duration: 1.0, control_period: 0.01, substeps: 10}",
                             "simulation: {duration: 1.0}"),
                     "test.yaml");
  EXPECT_EQ(sc.simulation.control_period, 0.01);
  EXPECT_EQ(sc.simulation.substeps, 10);
  const Scenario unlimited = parse_scenario(
      replace(kValid, "{wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}",
              "{wheel_radius: 0.0293, wheel_base: 0.15}"),
      "test.yaml");
  EXPECT_FALSE(unlimited.tractor.has_wheel_limit());
}

}  // namespace
