// The paper's practical findings (Section 4), reproduced on the software testbed with small
// sweeps; each test prints its figures. The full-size sweeps are under scenarios/sweeps/.
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/io/sweep.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;

const std::string kDir = NTRAILER_SCENARIO_DIR;

std::vector<SweepRow> run_all(const std::string& text) {
  const SweepPlan p = parse_sweep(text, "finding.yaml", kDir);
  std::vector<SweepRow> rows;
  for (long i = 0; i < p.total_runs(); ++i) {
    rows.push_back(run_sweep_run(p, i));
    EXPECT_EQ(rows.back().error, "") << "run " << i;
  }
  return rows;
}

TEST(Findings, E1OverestimatedOffsetsCalmTheTractor) {
  // Section 4.3, E1: with the true offsets -0.008 m in the inner loop and PbE, omega_0 oscillates
  // and stays saturated and the vehicle is sluggish; the overestimated -0.032 m calm it.
  const RunSummary over = run_scenario(load_scenario(kDir + "/testbed/e1a-testbed.yaml")).summary;
  const RunSummary truth =
      run_scenario(load_scenario(kDir + "/testbed/e1a-testbed-true-offsets.yaml")).summary;
  std::printf(
      "E1A testbed        saturated  omega_0 variation  converged at\n"
      "  L_h -0.032 (ctl)  %5.1f %%   %6.2f rad/s^2      %s s\n"
      "  L_h -0.008 (ctl)  %5.1f %%   %6.2f rad/s^2      %s\n",
      100 * over.saturation_fraction, over.omega_0_variation,
      over.convergence_time ? std::to_string(*over.convergence_time).c_str() : "never",
      100 * truth.saturation_fraction, truth.omega_0_variation,
      truth.convergence_time ? std::to_string(*truth.convergence_time).c_str() : "not within 40 s");
  EXPECT_GT(truth.saturation_fraction, 0.8);
  EXPECT_LT(over.saturation_fraction, 0.5);
  EXPECT_GT(truth.omega_0_variation, 2 * over.omega_0_variation);
  ASSERT_TRUE(over.converged);
  EXPECT_TRUE(!truth.converged || *truth.convergence_time > *over.convergence_time);
}

TEST(Findings, SmallHitchOffsetsAmplifyFeedbackNoiseIntoOmega0) {
  // Eq. 9: the inverse joint matrices scale omega by L_i / L_hi, so the part of u_0c caused by
  // the feedback error grows as |L_h| shrinks. Gain = RMS(omega_0c - twin) / RMS(position error).
  const std::vector<SweepRow> rows = run_all(R"(
base: testbed/e2a-testbed.yaml
seed: 5
grid:
  - {path: "vehicle.trailers[*].hitch_offset", values: [0.008, 0.016, 0.048]}
  - {paths: [sensors.vision.position_noise], values: [0.001]}
  - {paths: [sensors.vision.orientation_noise], values: [0.01]}
  - {paths: [simulation.duration], values: [20.0]}
)");
  ASSERT_EQ(rows.size(), 3u);
  std::vector<double> gain;
  for (const SweepRow& r : rows) {
    ASSERT_TRUE(r.rms_omega_0c_feedback_error && r.rms_estimation_position_error);
    gain.push_back(*r.rms_omega_0c_feedback_error / *r.rms_estimation_position_error);
    std::printf(
        "L_h %s m: RMS feedback error %.2f mm, RMS omega_0c share %.3f rad/s, gain %.0f "
        "rad/s per m\n",
        r.values[0].c_str(), 1000 * *r.rms_estimation_position_error,
        *r.rms_omega_0c_feedback_error, gain.back());
  }
  EXPECT_GT(gain[0], gain[1]);
  EXPECT_GT(gain[1], gain[2]);
  EXPECT_GT(gain[0], 20 * gain[2]);
}

TEST(Findings, MixedHitchingOrWrongSigmaFoldsTheVehicle) {
  // Remark 3, Eq. 36: no folding only for homogeneous hitching with sigma = -sgn(L_hi).
  const std::vector<SweepRow> rows = run_all(R"(
base: e2a
draws: 6
seed: 11
grid:
  - paths: [vehicle.trailers]
    values:
      - [{length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: 0.048}]
      - [{length: 0.229, hitch_offset: -0.032}, {length: 0.229, hitch_offset: -0.032}, {length: 0.229, hitch_offset: -0.032}]
      - [{length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: -0.032}, {length: 0.229, hitch_offset: 0.048}]
  - {paths: [controller.sigma], values: [-1, 1]}
  - {paths: [summary.folding_angle], values: [2.6]}
random:
  - {path: initial.theta, uniform: [-0.6, 0.6]}
  - {path: initial.x, uniform: [0.1, 0.6]}
  - {path: initial.y, uniform: [-0.5, 0.6]}
  - {path: "initial.beta[*]", uniform: [-0.15, 0.15]}
)");
  // Groups: (+,-1) (+,+1) (-,-1) (-,+1) (mixed,-1) (mixed,+1).
  std::map<long, int> folds, success;
  for (const SweepRow& r : rows) {
    folds[r.group] += r.folded;
    success[r.group] += r.success;
  }
  const char* names[] = {"L_h > 0, sigma -1", "L_h > 0, sigma +1", "L_h < 0, sigma -1",
                         "L_h < 0, sigma +1", "mixed,   sigma -1", "mixed,   sigma +1"};
  for (long g = 0; g < 6; ++g)
    std::printf("%s: %d of 6 folded, %d of 6 parked\n", names[g], folds[g], success[g]);
  EXPECT_EQ(folds[0], 0);  // sigma = -sgn(L_h) = -1
  EXPECT_EQ(success[0], 6);
  EXPECT_EQ(folds[3], 0);  // sigma = -sgn(L_h) = +1
  for (long g : {1, 2, 4, 5}) EXPECT_GE(folds[g], 5) << names[g];
}

TEST(Findings, FusionWeightsTradeCameraNoiseAgainstOdometryDrift) {
  // Section 4.2: small w_2 lets the odometry drift, large w_2 lets the camera noise into the
  // estimate and into omega_0. E4 on the testbed, camera noise 1 mm / 0.01 rad.
  const std::vector<SweepRow> rows = run_all(R"(
base: testbed/e4-testbed.yaml
seed: 3
grid:
  - {paths: [estimation.vision_weight], values: [0.0, 0.02, 0.2, 1.0]}
  - {paths: [sensors.vision.position_noise], values: [0.001]}
  - {paths: [sensors.vision.orientation_noise], values: [0.01]}
)");
  ASSERT_EQ(rows.size(), 4u);
  std::vector<double> est, var;
  for (const SweepRow& r : rows) {
    est.push_back(*r.rms_estimation_position_error);
    var.push_back(r.omega_0_variation);
    std::printf(
        "E4 w_2 = %-4s: RMS estimation error %6.2f mm, omega_0 variation %6.2f rad/s^2, "
        "RMS tracking error %s mm\n",
        r.values[0].c_str(), 1000 * est.back(), var.back(),
        r.rms_position_error ? std::to_string(1000 * *r.rms_position_error).c_str() : "-");
  }
  EXPECT_GT(est[0], est[1]);  // drift without the camera
  EXPECT_GT(est[1], est[2]);
  EXPECT_LT(est[2], est[3]);  // noise with the camera alone
  for (int i = 0; i < 3; ++i) EXPECT_LT(var[i], var[i + 1]) << "w_2 index " << i;
}

TEST(Findings, E3NeedsTheCameraToCorrectAWrongOdometryModel) {
  // E3 (paper: w_2 = 0.05): PbE runs on the overestimated offsets, so without the camera the
  // estimate drifts and the tracking fails; with the paper's weight it converges.
  const std::vector<SweepRow> rows = run_all(R"(
base: testbed/e3-testbed.yaml
seed: 3
grid:
  - {paths: [estimation.vision_weight], values: [0.0, 0.05]}
)");
  std::printf(
      "E3 w_2 = 0: RMS estimation error %.1f mm, converged %d; w_2 = 0.05: %.1f mm, "
      "converged %d\n",
      1000 * *rows[0].rms_estimation_position_error, int(rows[0].converged),
      1000 * *rows[1].rms_estimation_position_error, int(rows[1].converged));
  EXPECT_GT(*rows[0].rms_estimation_position_error, 10 * *rows[1].rms_estimation_position_error);
  EXPECT_FALSE(rows[0].converged);
  EXPECT_TRUE(rows[1].converged);
}

TEST(Findings, FusingAtCaptureTimeAndTheEkfBeatEq42AsPublishedOnE4) {
  // docs/estimation.md, a small version of the shipped sweep estimation-e4 (100 seeds per point):
  // three of its noise seeds at the paper's point (25 Hz, 8 ms). Eq. 42 as published fuses each
  // frame one period late, as if current (about 1.35 mm RMS); fused at its capture instant the
  // error falls to about 0.85 mm; the EKF, whose gain follows the covariances, about 0.5 mm.
  const SweepPlan plan = load_sweep_file(kDir + "/sweeps/estimation-e4.yaml");
  ASSERT_EQ(plan.grid_points(), 48);
  // Group ((method x 2 + compensation) x 3 + period) x 4 + latency; run = group x draws + draw.
  auto run_of = [&](int method, int compensation, int draw) {
    return long((((method * 2 + compensation) * 3 + 1) * 4 + 1) * plan.draws_per_point + draw);
  };
  EXPECT_EQ(sweep_scenario(plan, run_of(1, 1, 0)).testbed.estimator.method, EstimationMethod::ekf);
  for (int d = 0; d < 3; ++d) {
    const SweepRow published = run_sweep_run(plan, run_of(0, 0, d));
    const SweepRow compensated = run_sweep_run(plan, run_of(0, 1, d));
    const SweepRow ekf = run_sweep_run(plan, run_of(1, 1, d));
    ASSERT_EQ(ekf.values[0], "ekf");
    ASSERT_EQ(published.values[1], "false");
    const double a = *published.rms_position_error, b = *compensated.rms_position_error,
                 c = *ekf.rms_position_error;
    std::printf(
        "E4 seed %d: RMS tracking error %.3f (Eq. 42) / %.3f (at capture) / %.3f (EKF) mm\n", d,
        1000 * a, 1000 * b, 1000 * c);
    EXPECT_LT(b, 0.75 * a);
    EXPECT_LT(c, b);
    EXPECT_LT(*ekf.rms_estimation_position_error, *compensated.rms_estimation_position_error);
  }
}

TEST(Findings, ShippedSweepsAndTestbedScenariosLoad) {
  namespace fs = std::filesystem;
  int sweeps = 0, scenarios = 0;
  for (const auto& e : fs::directory_iterator(kDir + "/sweeps")) {
    EXPECT_NO_THROW(load_sweep_file(e.path().string())) << e.path();
    ++sweeps;
  }
  for (const auto& e : fs::directory_iterator(kDir + "/testbed")) {
    const Scenario sc = load_scenario_file(e.path().string());
    EXPECT_TRUE(sc.testbed.any_enabled()) << e.path();
    ++scenarios;
  }
  EXPECT_GE(sweeps, 5);
  EXPECT_GE(scenarios, 5);
}

}  // namespace
