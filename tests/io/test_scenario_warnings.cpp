// The paper's advice as warnings (src/io/scenario_warnings.cpp), checked for truth: the
// reference-speed check (A2, Eq. 34) for every reference kind, and the Eq. 36 check aware of
// the path follower's tractor guidance.
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;

const std::string kDir = NTRAILER_SCENARIO_DIR;

const std::string kTracking = R"(name: tt
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 10.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: tracking
  k_a: 2.0
  k_p: 1.0
  sigma: -1
  epsilon: 0.02
reference:
  trajectory: REFERENCE
initial: {beta: [0.0], theta: 3.6, x: 0.2, y: -0.3}
simulation: {duration: 10.0}
)";

std::string tracking(const std::string& reference, const std::string& epsilon = "0.02") {
  std::string text = kTracking;
  text.replace(text.find("REFERENCE"), 9, reference);
  text.replace(text.find("epsilon: 0.02"), 13, "epsilon: " + epsilon);
  return text;
}

std::vector<std::string> warnings_of(const std::string& text) {
  return parse_scenario(text, "test").warnings;
}

std::string joined(const std::vector<std::string>& w) {
  std::string s;
  for (const std::string& line : w) s += line + "\n";
  return s;
}

// The three showcase scenarios are sound: a sampled reference that never stops, two paths whose
// pulling segments are tractor-guided. None of them may warn.
TEST(ReferenceSpeedWarning, ShowcaseScenariosGiveNone) {
  for (const char* name : {"bay-parking", "warehouse-route", "recorded-trajectory"}) {
    const Scenario sc = load_scenario(kDir + "/" + name + ".yaml");
    EXPECT_TRUE(sc.warnings.empty()) << name << ":\n" << joined(sc.warnings);
  }
}

// Lissajous with wx = wy = 0.2 rad/s: p' = (ax wx cos(wx t), ay wy cos(wy t)) vanishes at
// wx t = pi/2, t = 7.854 s, inside the 10 s run. Sampled every 10 ms, the nearest sample is
// 0.004 s away: ||p'|| ~ 0.6 * 0.2 * 0.2 * 0.004 * sqrt(2) = 1.4e-4 m/s against a peak of
// 0.17 m/s at t = 0, below the 1e-3 ratio: the A2 warning must fire, at t ~ 7.85 s.
TEST(ReferenceSpeedWarning, AReferenceThatStopsStillWarns) {
  const std::vector<std::string> w =
      warnings_of(tracking("{type: lissajous, ax: 0.6, ay: 0.6, wx: 0.2, wy: 0.2}"));
  ASSERT_EQ(w.size(), 1u) << joined(w);
  EXPECT_EQ(w[0].rfind("reference.trajectory: its speed falls to ", 0), 0u) << w[0];
  EXPECT_NE(w[0].find(" m/s at t = 7.85 s (peak 0.16970562748477142 m/s); A2 asks v_Nr != 0"),
            std::string::npos)
      << w[0];
}

// A unicycle-driven reference at v = -0.05 m/s throughout: its speed is 0.05 m/s, so epsilon
// 0.02 is fine and epsilon 0.1 is not (Eq. 34) -- the check reads the unicycle's own speed,
// not a 0 of a kind it does not know.
TEST(ReferenceSpeedWarning, UnicycleSpeedIsItsInputs) {
  const std::string uni =
      "{type: unicycle, start: {theta: 3.14, x: 0, y: 0}, inputs: [[0, 0.0, -0.05], [10, 0.1, "
      "-0.05], [20, 0.0, -0.05]]}";
  EXPECT_TRUE(warnings_of(tracking(uni)).empty()) << joined(warnings_of(tracking(uni)));
  const std::vector<std::string> w = warnings_of(tracking(uni, "0.1"));
  ASSERT_EQ(w.size(), 1u) << joined(w);
  const std::string head = "controller.epsilon: 0.1 is not below the reference's minimum speed ";
  ASSERT_EQ(w[0].rfind(head, 0), 0u) << w[0];
  EXPECT_NEAR(std::stod(w[0].substr(head.size())), 0.05, 1e-12) << w[0];
  EXPECT_NE(w[0].find(" m/s (Eq. 34); theta_a freezes on the reference and tracking may stall"),
            std::string::npos)
      << w[0];
}

// Closed forms: a line runs at its speed, a circle at |omega| r = 0.1 * 0.5 = 0.05 m/s.
TEST(ReferenceSpeedWarning, LineAndCircleUseTheirClosedForm) {
  const std::vector<std::string> line =
      warnings_of(tracking("{type: line, x0: 0, y0: 0, heading: 0.0, speed: 0.03}", "0.04"));
  ASSERT_EQ(line.size(), 1u) << joined(line);
  EXPECT_EQ(line[0].rfind("controller.epsilon: 0.04 is not below the reference's minimum speed "
                          "0.03 m/s",
                          0),
            0u)
      << line[0];
  EXPECT_TRUE(
      warnings_of(tracking("{type: circle, cx: 0, cy: 0, radius: 0.5, omega: 0.1}", "0.049"))
          .empty());
  EXPECT_EQ(
      warnings_of(tracking("{type: circle, cx: 0, cy: 0, radius: 0.5, omega: 0.1}", "0.05")).size(),
      1u);
}

// bay-parking drives forward with positive offsets on its first segment (sigma L_h > 0, against
// Eq. 36), but the follower guides the tractor there: no Eq. 36 warning (checked above). The same
// forward drive as a set-point task is the cascade's, and does warn.
TEST(Eq36Warning, CascadeAgainstEq36StillWarns) {
  std::string text = kTracking;
  text.replace(text.find("REFERENCE"), 9, "{type: lissajous, ax: 0.6, ay: 0.6, wx: 0.2, wy: 0.1}");
  text.replace(text.find("sigma: -1"), 9, "sigma: 1");
  text.replace(text.find("theta: 3.6"), 10, "theta: 0.5");
  const std::vector<std::string> w = warnings_of(text);
  ASSERT_EQ(w.size(), 1u) << joined(w);
  EXPECT_EQ(
      w[0],
      "controller.sigma: 1 drives forward with positive hitch offsets; Eq. 36 asks sigma = -1 "
      "(-sgn(L_h)), otherwise the vehicle may fold");
}

// A path with hitch offsets of both signs has no pulling segment the tractor could take over
// (pulling needs sigma L_hi > 0 for every i): the cascade runs every segment, Remark 3 warns.
TEST(Eq36Warning, PathWithMixedOffsetsWarnsRemarkThree) {
  std::ifstream in(kDir + "/bay-parking.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "    - {length: 0.229, hitch_offset: 0.048}\ncontroller";
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "    - {length: 0.229, hitch_offset: -0.048}\ncontroller");
  const std::vector<std::string> w = parse_scenario(text, kDir + "/bay-parking.yaml").warnings;
  ASSERT_EQ(w.size(), 1u) << joined(w);
  EXPECT_EQ(w[0],
            "vehicle.trailers: hitch offsets of both signs (2 positive, 1 negative): heterogeneous "
            "hitching, no sigma satisfies Eq. 36 for every joint and the vehicle may fold "
            "(Remark 3)");
}

// Joint limits under NMPC: no guard runs, and the warnings say so instead of naming the guard.
TEST(JointLimitWarnings, NmpcSaysItsConstraintsHoldTheLimitsAndTheGuardIsUnused) {
  std::string text = kTracking;
  text.replace(text.find("REFERENCE"), 9, "{type: circle, radius: 0.5, omega: 0.2}");
  text.replace(text.find("hitch_offset: 0.048}"), 20, "hitch_offset: 0.048, joint_limit: 0.6}");
  text += "sensors:\n  vision: {period: 0.04, position_noise: 0.001}\n";
  const std::string measured =
      " the limits for the model and the measured joints; estimation, encoder and drive errors "
      "can carry the true joints past them (see summary.json joint_limits.violations)";
  const std::string prefix =
      "vehicle.trailers: joint limits with testbed models or a model that differs from the "
      "vehicle: ";
  EXPECT_EQ(warnings_of(text), std::vector<std::string>{prefix + "the guard holds" + measured});
  text.replace(text.find("controller:\n"), 12, "controller:\n  type: nmpc\n");
  EXPECT_EQ(
      warnings_of(text),
      (std::vector<std::string>{
          prefix + "NMPC's constraints hold" + measured,
          "controller.joint_guard: is not used with controller.type nmpc, which holds the "
          "joint limits as constraints of its problem (controller.nmpc.joint_limit_margin)"}));
  EXPECT_FALSE(parse_scenario(text, "test").has_joint_guard());
}

}  // namespace
