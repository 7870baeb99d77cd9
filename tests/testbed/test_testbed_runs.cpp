// Closed-loop tests of the testbed through scenario files: every model off equals the core bit
// for bit; seeds; each sensor, the estimator, the drives and the r/b model errors act as
// documented; bad testbed sections are refused with the field path.
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;

std::string builtin_text(const char* name) {
  return find_builtin_scenario(name)->yaml;
}

std::string file_text(const std::string& rel) {
  std::ifstream in(std::string(NTRAILER_SCENARIO_DIR) + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scenario with(const std::string& base, const std::string& extra) {
  return parse_scenario(base + "\n" + extra, "test");
}

std::vector<double> column(const RunResult& r, const std::string& name) {
  return r.trajectory.column_values(name);
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// --- models off ------------------------------------------------------------------------------

class ModelsOff : public ::testing::TestWithParam<const char*> {};

TEST_P(ModelsOff, TestbedLoopEqualsTheCoreLoopBitForBit) {
  // Same scenario through simulate_closed_loop and through simulate_testbed with every model
  // off: every state, command and nominal command at every instant has the same bits.
  const Scenario sc = load_scenario(GetParam());
  const Vehicle<double> plant = sc.vehicle();
  std::vector<double> core, bed;
  for (int pass = 0; pass < 2; ++pass) {
    CascadedVfoController<double> ctl(sc.controller_model(), sc.controller);
    ReferenceSampler<double> ref(sc.reference, sc.controller.vfo.sigma);
    StateVector<double, kDynamic> q = sc.initial_state();
    auto keep = [](std::vector<double>& out, const SimulationSample<double, kDynamic>& x) {
      for (int i = 0; i < x.q.size(); ++i) out.push_back(x.q[i]);
      out.push_back(x.control.command[0]);
      out.push_back(x.control.command[1]);
      out.push_back(x.control.nominal[0]);
      out.push_back(x.last_trailer_velocity[1]);
    };
    if (pass == 0)
      simulate_closed_loop(plant, ctl, ref, sc.simulation, q,
                           [&](const SimulationSample<double, kDynamic>& x) { keep(core, x); });
    else
      simulate_testbed(plant, ctl, ref, sc.simulation, TestbedParams<double>{}, q,
                       [&](const TestbedSample<double, kDynamic>& x) { keep(bed, x.base); });
  }
  ASSERT_EQ(core.size(), bed.size());
  for (std::size_t i = 0; i < core.size(); ++i)
    ASSERT_TRUE(same_bits(core[i], bed[i])) << "value " << i << ": " << core[i] << " vs " << bed[i];
}

INSTANTIATE_TEST_SUITE_P(Paper, ModelsOff, ::testing::Values("e1a", "e2b", "e4"));

TEST(ModelsOff, DisabledSectionsGiveTheCoreRunAndColumns) {
  const RunResult plain = run_scenario(load_scenario("e2a"));
  const RunResult off = run_scenario(with(builtin_text("e2a"), R"(
seed: 99
sensors:
  vision: {enabled: false, position_noise: 0.01}
  joint_encoders: {enabled: false, bits: 4}
estimation: {enabled: false}
actuators: {enabled: false, time_constant: 0.5})"));
  EXPECT_EQ(off.trajectory.columns, plain.trajectory.columns);
  EXPECT_EQ(off.trajectory.values, plain.trajectory.values);
}

// --- seeds -----------------------------------------------------------------------------------

TEST(Seeds, SameSeedSameBytesOtherSeedOtherRun) {
  const std::string text = file_text("testbed/e2a-testbed.yaml");
  const Scenario a = parse_scenario(text, "a");
  const RunResult r1 = run_scenario(a), r2 = run_scenario(a);
  std::ostringstream c1, c2;
  write_trajectory_csv(c1, r1.trajectory);
  write_trajectory_csv(c2, r2.trajectory);
  EXPECT_EQ(c1.str(), c2.str());
  EXPECT_EQ(summary_json(a, r1.summary), summary_json(a, r2.summary));
  ASSERT_EQ(a.testbed.seed, 1u);
  std::string reseeded = text;
  reseeded.replace(reseeded.find("seed: 1"), 7, "seed: 2");
  const RunResult r3 = run_scenario(parse_scenario(reseeded, "c"));
  EXPECT_NE(r3.trajectory.values, r1.trajectory.values);
}

// --- sensors ---------------------------------------------------------------------------------

TEST(Vision, FramesEveryFourthPeriodDeliveredOnePeriodLater) {
  // T_d = 0.04 s = 4 T_p, latency 8 ms -> delivered at k = 1, 5, 9, ... (Section 4.2, note 5).
  const RunResult r = run_scenario(with(builtin_text("e2a"), R"(
sensors: {vision: {rate: 25, latency: 0.008}}
estimation: {vision_weight: 0.02})"));
  const std::vector<double> v = column(r, "vision");
  ASSERT_GT(v.size(), 100u);
  for (std::size_t k = 0; k < 100; ++k) EXPECT_EQ(v[k], k % 4 == 1 ? 1.0 : 0.0) << "k " << k;
}

TEST(Vision, ALatencyRoundedUpToTheCameraPeriodStillDeliversEveryFrame) {
  // T_p = T_d = 40 ms, latency 8 ms -> ceil(0.008 / 0.04) = 1 period = T_d: the frame captured
  // at k arrives at k + 1, the instant of the next capture, and must be fused before that capture
  // takes its place (it once was not: no frame ever arrived, and the noise seed changed nothing).
  for (const double latency : {0.008, 0.0}) {
    std::string text = builtin_text("e2a");
    const std::string sim = "simulation: {duration: 40.0, control_period: 0.01, substeps: 10}";
    ASSERT_NE(text.find(sim), std::string::npos);
    text.replace(text.find(sim), sim.size(),
                 "simulation: {duration: 8.0, control_period: 0.04, substeps: 4}");
    text += "\nsensors: {vision: {period: 0.04, latency: " + std::to_string(latency) +
            ", position_noise: 0.0003}}\nestimation: {vision_weight: 0.02}\n";
    const RunResult r = run_scenario(parse_scenario(text, "c"));
    const std::vector<double> v = column(r, "vision");
    ASSERT_EQ(v.size(), 201u);
    // Every instant but the first (latency: nothing captured before k = 0) delivers a frame.
    for (std::size_t k = 0; k < v.size(); ++k)
      EXPECT_EQ(v[k], k == 0 && latency > 0 ? 0.0 : 1.0) << "latency " << latency << ", k " << k;
    std::string reseeded = text + "seed: 2\n";
    EXPECT_NE(run_scenario(parse_scenario(reseeded, "c")).trajectory.values, r.trajectory.values)
        << "latency " << latency;
  }
}

TEST(Vision, DropoutsLoseTheGivenFractionOfFrames) {
  // 40 s at 25 Hz = 1001 frames, 30 % lost: the kept fraction's std is sqrt(.21/1001) = 1.4 %.
  const RunResult r = run_scenario(with(builtin_text("e2a"), R"(
seed: 4
sensors: {vision: {latency: 0, dropout: 0.3}}
estimation: {vision_weight: 0.02})"));
  const std::vector<double> v = column(r, "vision");
  double delivered = 0;
  for (double x : v) delivered += x;
  EXPECT_NEAR(delivered / 1001.0, 0.7, 0.05);
}

TEST(Vision, CameraOnlyFeedbackIsTheHeldQuantizedFrame) {
  // No estimator: the outer loop gets the last frame, constant between frames and within the
  // resolution (0.4 mm) of the true position at its capture.
  const RunResult r = run_scenario(with(builtin_text("e2a"), R"(
sensors: {vision: {latency: 0}})"));
  const std::vector<double> x_hat = column(r, "x_N_hat"), x = column(r, "x_N");
  for (std::size_t k = 0; k + 4 < x.size(); k += 4) {
    EXPECT_LE(std::abs(x_hat[k] - x[k]), 0.0002 + 1e-12) << "k " << k;
    for (std::size_t j = 1; j < 4; ++j) EXPECT_EQ(x_hat[k + j], x_hat[k]);
  }
  EXPECT_TRUE(r.summary.converged);
}

TEST(JointEncoders, ReadingsWithinHalfAnLsbOfTruthPlusOffset) {
  const RunResult r = run_scenario(with(builtin_text("e2a"), R"(
sensors: {joint_encoders: {bits: 12, offset: 0.01, offsets: [0, 0, -0.02]}})"));
  const double lsb = 2 * M_PI / 4096;
  for (int j = 1; j <= 3; ++j) {
    const std::vector<double> m = column(r, "beta_m_" + std::to_string(j));
    const std::vector<double> b = column(r, "beta_" + std::to_string(j));
    const double off = j == 3 ? -0.01 : 0.01;
    for (std::size_t k = 0; k < b.size(); k += 37)
      ASSERT_LE(std::abs(m[k] - b[k] - off), lsb / 2 + 1e-12) << "joint " << j << " k " << k;
  }
  // A biased inner loop still parks the vehicle.
  EXPECT_TRUE(r.summary.converged);
}

TEST(Estimation, MbeDeadReckoningBeatsPbeWithAWrongModel) {
  // E1A: PbE carries u_0s with the controller's -0.032 m offsets (the true ones are -0.008 m), so
  // its dead reckoning (no camera) drifts; MbE counts the last trailer's wheels and does not
  // depend on the model. 2000 pulses/rev on 29.3 mm wheels: 0.09 mm per count.
  const std::string base = builtin_text("e1a");
  const RunResult pbe = run_scenario(with(base, "estimation: {odometry: pbe}"));
  const RunResult mbe = run_scenario(with(base, R"(
sensors: {wheel_encoders: {pulses_per_revolution: 2000, wheel_radius: 0.0293, track: 0.15}}
estimation: {odometry: mbe})"));
  ASSERT_TRUE(pbe.summary.rms_estimation_position_error &&
              mbe.summary.rms_estimation_position_error);
  EXPECT_LT(*mbe.summary.rms_estimation_position_error, 0.01);
  EXPECT_GT(*pbe.summary.rms_estimation_position_error,
            3 * *mbe.summary.rms_estimation_position_error);
}

TEST(Estimation, FusionHoldsTheOrientationAcrossThePiCut) {
  // E2B parks at theta_r = pi: the camera reports angles near +-pi on both sides of the cut.
  // The wrapped fusion keeps the estimate within a few camera resolutions of the truth.
  const RunResult r = run_scenario(with(builtin_text("e2b"), R"(
sensors: {vision: {orientation_noise: 0.003, position_noise: 0.0003}}
estimation: {vision_weight: 0.05})"));
  const std::vector<double> th = column(r, "theta_N"), th_hat = column(r, "theta_N_hat");
  double worst = 0;
  bool crossed = false;
  for (std::size_t k = 0; k < th.size(); ++k) {
    worst = std::max(worst, std::abs(wrap_to_pi(th_hat[k] - th[k])));
    crossed |= std::abs(wrap_to_pi(th[k])) > 3.0;
  }
  EXPECT_TRUE(crossed);  // the run does come near the cut
  EXPECT_LT(worst, 0.05);
  EXPECT_TRUE(r.summary.converged);
}

// --- actuators and model errors --------------------------------------------------------------

TEST(Actuators, WheelsLagTheirCommand) {
  const RunResult r = run_scenario(with(builtin_text("e2a"), "actuators: {time_constant: 0.05}"));
  const std::vector<double> cmd = column(r, "omega_R"), act = column(r, "omega_R_actual");
  EXPECT_EQ(act[0], 0.0);  // at rest at t = 0
  EXPECT_NE(cmd[0], 0.0);
  // After 5 tau = 25 periods of a nearly constant command the wheel is close to it.
  EXPECT_NEAR(act[25], cmd[24], 0.05 * std::abs(cmd[24]) + 0.05);
  EXPECT_TRUE(r.summary.converged);
}

TEST(Actuators, SaturationAndSpeedErrorChangeTheMotion) {
  const std::string base = builtin_text("e2a");
  const RunResult ideal = run_scenario(load_scenario("e2a"));
  const RunResult sat = run_scenario(with(base, R"(
actuators: {time_constant: 0, max_wheel_speed: 3.0, speed_factor: {right: 1.05, left: 0.97}})"));
  double worst = 0;
  for (double w : column(sat, "omega_R_actual")) worst = std::max(worst, std::abs(w));
  EXPECT_LE(worst, 3.0);
  EXPECT_NE(sat.summary.final_state, ideal.summary.final_state);
}

TEST(ModelErrors, ControllerWheelRadiusAndBaseAreItsOwn) {
  // r 5 % too large and b 5 % too small in the controller: the wheel speeds it commands turn into
  // another tractor motion; the vehicle still parks (the loop is closed), but elsewhere in time.
  const std::string base = builtin_text("e2a");
  const Scenario sc = with(base, "");
  std::string text = base;
  text.replace(text.find("task: set_point"), 15,
               "task: set_point\n  wheel_radius: 0.030765\n  wheel_base: 0.1425");
  const Scenario wrong = parse_scenario(text, "wrong");
  EXPECT_DOUBLE_EQ(wrong.controller_model().tractor().wheel_radius, 0.030765);
  EXPECT_DOUBLE_EQ(wrong.vehicle().tractor().wheel_radius, 0.0293);
  const RunResult a = run_scenario(sc), b = run_scenario(wrong);
  EXPECT_TRUE(b.summary.converged);
  EXPECT_NE(a.summary.convergence_time, b.summary.convergence_time);
}

// --- bad input -------------------------------------------------------------------------------

struct BadCase {
  const char* extra;
  const char* message;
};

class BadTestbed : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadTestbed, IsRefusedWithThePathAndRule) {
  try {
    with(builtin_text("e2a"), GetParam().extra);
    FAIL() << "accepted: " << GetParam().extra;
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), GetParam().message);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Messages, BadTestbed,
    ::testing::Values(
        BadCase{"sensors: {vision: {period: 0.035}}",
                "sensors.vision.period: must give a period that is a positive integer multiple "
                "of simulation.control_period (got 0.035)"},
        BadCase{"sensors: {vision: {rate: 30}}",
                "sensors.vision.rate: must give a period that is a positive integer multiple "
                "of simulation.control_period (got 30)"},
        BadCase{"sensors: {vision: {rate: 25, period: 0.04}}",
                "sensors.vision.rate: excludes period (give one of them) (got 25)"},
        BadCase{"sensors: {vision: {latency: 0.04}}",
                "sensors.vision.latency: must be less than the vision period (got 0.04)"},
        BadCase{"sensors: {vision: {dropout: 1}}",
                "sensors.vision.dropout: must lie in [0, 1) (got 1)"},
        BadCase{"sensors: {vision: {noise: 1}}",
                "sensors.vision.noise: is not a known key here; known keys: enabled, period, "
                "rate, latency, position_resolution, orientation_resolution, position_noise, "
                "orientation_noise, dropout (got 'noise')"},
        BadCase{"sensors: {joint_encoders: {bits: 40}}",
                "sensors.joint_encoders.bits: must be an integer in [0, 32] (got 40)"},
        BadCase{
            "sensors: {joint_encoders: {offsets: [0, 0]}}",
            "sensors.joint_encoders.offsets: must list one value per trailer (3) (got 2 values)"},
        BadCase{"estimation: {odometry: mbe}",
                "estimation.odometry: mbe needs sensors.wheel_encoders (got 'mbe')"},
        BadCase{"estimation: {vision_weight: 1.5}",
                "estimation.vision_weight: must lie in [0, 1] (w_1 + w_2 = 1, Eq. 42) (got 1.5)"},
        BadCase{"actuators: {speed_factor: {right: -1}}",
                "actuators.speed_factor.right: must be > 0 (got -1)"},
        BadCase{"actuators: {time_constant: -0.1}",
                "actuators.time_constant: must be >= 0 (got -0.1)"},
        BadCase{"seed: -3", "seed: must be an integer in [0, 2^64) (got -3)"},
        BadCase{"seed: 1.5", "seed: must be an integer in [0, 2^64) (got 1.5)"},
        BadCase{"sensors: {vision: {enabled: maybe}}",
                "sensors.vision.enabled: must be true or false (got maybe)"}));

}  // namespace
