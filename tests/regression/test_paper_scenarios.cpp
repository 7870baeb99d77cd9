// The paper's experiments (built-in scenarios) behave as the paper reports: set-point runs reach
// ||W e|| <= delta, tracking runs bring the position error under 1 cm after the transient
// (except E3, whose mismatched, overestimated offsets the paper itself reports as degrading the
// precision), every command respects Eq. 41, and nothing folds.
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace {
using namespace ntrailer;

class PaperScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperScenario, BehavesAsThePaperReports) {
  const Scenario sc = load_scenario(GetParam());
  const RunResult run = run_scenario(sc);
  const RunSummary& s = run.summary;
  // Eq. 41 bounds hold at every instant (up to the rounding of the scaling's division).
  const double slack = 1 + 1e-12;
  EXPECT_LE(s.max_abs_omega_0, s.omega_0_max * slack);
  EXPECT_LE(s.max_abs_v_0, s.v_0_max * slack);
  EXPECT_LE(s.max_abs_wheel_speed, s.max_wheel_speed * slack);
  EXPECT_FALSE(s.folded) << "max |beta| beyond pi/2";
  EXPECT_EQ(s.status_counts[int(ControlStatus::invalid_input)], 0u);
  EXPECT_EQ(s.status_counts[int(ControlStatus::numerical_failure)], 0u);
  if (s.task == Task::set_point) {
    ASSERT_TRUE(s.converged);
    EXPECT_LT(*s.convergence_time, s.duration);
    EXPECT_LE(s.final_error_norm, sc.controller.delta);
    EXPECT_GT(s.status_counts[int(ControlStatus::goal_reached)], 0u);
  } else if (sc.name == "e3") {
    // Degraded precision, bounded: the RMS position error stays within 10 cm, the vehicle keeps
    // up with the ellipse (0.6 x 0.4 m), and the oscillating tractor saturates most of the time.
    ASSERT_TRUE(s.rms_position_error.has_value());
    EXPECT_GT(*s.rms_position_error, 0.01);
    EXPECT_LT(*s.rms_position_error, 0.1);
    EXPECT_GT(s.saturation_fraction, 0.5);
  } else {
    ASSERT_TRUE(s.converged);
    EXPECT_LT(*s.convergence_time, 20.0);
    EXPECT_LT(*s.max_position_error, 0.01);
    EXPECT_LT(*s.rms_orientation_error, 0.05);
  }
}

TEST_P(PaperScenario, BuiltInTextIsTheFileUnderScenarios) {
  const BuiltinScenario* b = find_builtin_scenario(GetParam());
  ASSERT_NE(b, nullptr);
  std::ifstream in(std::string(NTRAILER_SCENARIO_DIR) + "/" + GetParam() + ".yaml");
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(file.str(), b->yaml);
  EXPECT_FALSE(std::string(b->description).empty());
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperScenario,
                         ::testing::Values("e1a", "e1b", "e1c", "e2a", "e2b", "e2c", "e3", "e4"));

// The same experiments as the paper ran them (the -paper scenarios: camera at 25 Hz with 8 ms
// latency, quantisation and noise, 14-bit joint encoders, PbE fused by Eq. 42 at each frame's
// capture instant, 20 ms drive lag): every set-point run parks within delta, E4 tracks within
// 1 mm RMS and E3 within 1 cm RMS after the transient (about 0.84 mm and 8.2 mm with seed 1,
// docs/estimation.md), and nothing folds (the E4 start is E4's, not the folding one of
// scenarios/testbed/e4-testbed.yaml).
class PaperSensingScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperSensingScenario, ConvergesAndTracksAsStated) {
  const Scenario sc = load_scenario(GetParam() + "-paper");
  ASSERT_TRUE(sc.testbed.vision.enabled);
  ASSERT_TRUE(sc.testbed.estimator.enabled);
  EXPECT_TRUE(sc.testbed.estimator.latency_compensation);
  const RunSummary s = run_scenario(sc).summary;
  EXPECT_FALSE(s.folded) << "max |beta| beyond pi/2";
  EXPECT_EQ(s.status_counts[int(ControlStatus::invalid_input)], 0u);
  ASSERT_TRUE(s.converged);
  if (s.task == Task::set_point) {
    EXPECT_LE(s.final_error_norm, sc.controller.delta);
  } else {
    ASSERT_TRUE(s.rms_position_error.has_value());
    EXPECT_LT(*s.rms_position_error, GetParam() == "e3" ? 0.01 : 0.001);
  }
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperSensingScenario,
                         ::testing::Values("e1a", "e1b", "e1c", "e2a", "e2b", "e2c", "e3", "e4"));

TEST(PaperScenarios, OverestimatedOffsetsCalmTheTractorInE1) {
  // Section 4.3: with the true -0.008 m in the controller, omega_0 oscillates and saturates;
  // the overestimated -0.032 m calms it. Compare the saturated share of E1A both ways.
  Scenario calm = load_scenario("e1a");
  Scenario raw = calm;
  raw.model_hitch_offsets.clear();  // the controller now uses the true offsets
  const RunSummary a = run_scenario(calm).summary, b = run_scenario(raw).summary;
  EXPECT_GT(b.saturation_fraction, a.saturation_fraction);
}

}  // namespace
