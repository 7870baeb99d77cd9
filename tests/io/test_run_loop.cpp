// One closed loop for every task and ingredient (run.hpp, recorder.hpp, run_controllers.hpp):
// waypoint paths run on the testbed models and inside the joint guard like any other run, every
// run is logged by the same recorder, and the path follower is a loop controller that both
// loops drive.
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/recorder.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/run_controllers.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include "../unit/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;

const std::string kDir = NTRAILER_SCENARIO_DIR;

std::string file_text(const std::string& rel) {
  std::ifstream in(kDir + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at))
    text.replace(at, from.size(), to), at += to.size();
  return text;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// The number of rows with some |beta_i| > beta_i,max, and the largest ratio |beta_i| / beta_i,max.
struct LimitCheck {
  std::size_t violations{0};
  double max_ratio{0};
};
LimitCheck check_limits(const Scenario& sc, const TrajectoryTable& tab) {
  LimitCheck c;
  for (std::size_t r = 0; r < tab.rows(); ++r) {
    bool violated = false;
    for (int i = 0; i < sc.trailer_count(); ++i) {
      const double b = std::abs(tab.at(r, tab.column("beta_" + std::to_string(i + 1))));
      violated |= b > sc.trailers[i].joint_limit;
      c.max_ratio = std::max(c.max_ratio, b / sc.trailers[i].joint_limit);
    }
    c.violations += violated;
  }
  return c;
}

// The shipped combination: a path with a cusp, camera noise and latency, PbE fused by Eq. 42,
// 14-bit encoders, 20 ms drive lag and |beta_i| <= 0.45 rad.
Scenario bay_parking_testbed() {
  return load_scenario_file(kDir + "/testbed/bay-parking-testbed.yaml");
}

TEST(PathOnTheTestbed, ReachesItsGoalThroughTheCuspWithinTheJointLimits) {
  const Scenario sc = bay_parking_testbed();
  // Every ingredient is on: this is the combination the test is about.
  ASSERT_TRUE(sc.path);
  ASSERT_TRUE(sc.testbed.vision.enabled);
  ASSERT_GT(sc.testbed.vision.position_noise, 0.0);
  ASSERT_TRUE(sc.testbed.estimator.enabled);
  ASSERT_TRUE(sc.testbed.actuators.enabled);
  ASSERT_GT(sc.testbed.actuators.time_constant, 0.0);
  ASSERT_TRUE(sc.has_joint_limits());

  const RunResult r = run_scenario(sc);
  const RunSummary& s = r.summary;
  ASSERT_TRUE(s.path);
  EXPECT_TRUE(s.path->goal_reached);
  EXPECT_EQ(s.path->cusps_passed, 1);
  EXPECT_EQ(s.path->cusp_timeouts, 0);
  EXPECT_TRUE(s.converged);
  EXPECT_FALSE(s.folded);
  EXPECT_EQ(s.tractor_reversals, 1);
  // The true error at the end, within delta although the follower saw only the estimate.
  EXPECT_LT(s.final_error_norm, sc.controller.delta);
  // The testbed's summary entries exist: the estimate was used.
  ASSERT_TRUE(s.rms_estimation_position_error);
  EXPECT_GT(*s.rms_estimation_position_error, 0.0);
  EXPECT_LT(*s.rms_estimation_position_error, 0.01);
  ASSERT_TRUE(s.rms_omega_0_feedback_error);

  // Every logged instant within every limit, checked on the table itself, and the summary agrees.
  const TrajectoryTable& tab = r.trajectory;
  const LimitCheck c = check_limits(sc, tab);
  EXPECT_EQ(c.violations, 0u);
  EXPECT_LE(c.max_ratio, 1.0);
  EXPECT_EQ(s.joint_limit_violations, 0u);
  EXPECT_EQ(s.max_joint_limit_ratio, c.max_ratio);
  // The guard did act (k_g < 1 at some instants, in mode guarded there), so the test is not
  // vacuous; without the limits the same run goes past 0.45 rad (0.51 rad measured).
  const std::vector<double> kg = tab.column_values("k_g");
  ASSERT_EQ(kg.size(), tab.rows());
  ASSERT_EQ(tab.mode.size(), tab.rows());
  std::size_t scaled = 0;
  for (std::size_t i = 0; i < kg.size(); ++i) {
    EXPECT_GE(kg[i], 0.0);
    EXPECT_LE(kg[i], 1.0);
    EXPECT_EQ(tab.mode[i], kg[i] < 1 ? GuardMode::guarded : GuardMode::task) << "row " << i;
    scaled += kg[i] < 1;
  }
  EXPECT_GT(scaled, 0u);
  EXPECT_EQ(s.guard_active_fraction, double(scaled) / double(tab.rows()));
  EXPECT_EQ(s.pull_ups, 0);

  Scenario free = sc;
  for (TrailerParams<double>& t : free.trailers) t.joint_limit = Constants<double>::infinity();
  const RunSummary unlimited = run_scenario(free).summary;
  EXPECT_GT(unlimited.max_abs_beta[0], sc.trailers[0].joint_limit);
}

TEST(PathOnTheTestbed, ColumnsAreCoreTestbedPathThenKg) {
  const Scenario sc = bay_parking_testbed();
  const TrajectoryTable tab = run_scenario(sc).trajectory;
  EXPECT_EQ(tab.columns, trajectory_columns(3, true, true, true));
  const auto at = [&](const char* name) { return tab.column(name); };
  // core < testbed < path < k_g, the last column
  EXPECT_LT(at("y_2"), at("theta_N_hat"));
  EXPECT_LT(at("e_y_true"), at("segment"));
  EXPECT_EQ(at("tractor_guided") + 1, at("k_g"));
  EXPECT_EQ(tab.columns.back(), "k_g");
  for (const char* name : {"theta_N_hat", "x_N_hat", "y_N_hat", "beta_m_1", "beta_m_2", "beta_m_3",
                           "omega_R_actual", "omega_L_actual", "vision", "e_theta_true", "e_x_true",
                           "e_y_true", "segment", "settling", "sigma", "s_r", "tractor_guided"})
    EXPECT_GE(at(name), 0) << name;
  // The estimate differs from the truth, the segments change once.
  const int seg = at("segment");
  int changes = 0;
  for (std::size_t i = 1; i < tab.rows(); ++i) changes += tab.at(i, seg) != tab.at(i - 1, seg);
  EXPECT_EQ(changes, 1);
  EXPECT_NE(tab.column_values("x_N_hat"), tab.column_values("x_N"));
}

TEST(PathOnTheTestbed, SameSeedSameBytesOtherSeedOtherRun) {
  const std::string text = file_text("testbed/bay-parking-testbed.yaml");
  const Scenario a = parse_scenario(text, "a");
  const RunResult r1 = run_scenario(a), r2 = run_scenario(a);
  std::ostringstream c1, c2;
  write_trajectory_csv(c1, r1.trajectory);
  write_trajectory_csv(c2, r2.trajectory);
  EXPECT_EQ(c1.str(), c2.str());
  EXPECT_EQ(summary_json(a, r1.summary), summary_json(a, r2.summary));
  ASSERT_EQ(a.testbed.seed, 1u);
  const RunResult r3 = run_scenario(parse_scenario(replaced(text, "seed: 1", "seed: 2"), "b"));
  EXPECT_NE(r3.trajectory.values, r1.trajectory.values);
}

// Perfect sensing and ideal drives: the guard's bound is exact for the true vehicle, so the
// limits hold with no reserve at all, on the cascade's segment, the tractor-guided one and the
// set-points at the cusp and the goal alike.
TEST(PathInsideTheGuard, HoldsTheLimitsWithoutReserveWhereTheModelIsTheVehicle) {
  std::string text = file_text("bay-parking.yaml");
  text = replaced(text, "hitch_offset: 0.048}", "hitch_offset: 0.048, joint_limit: 0.45}");
  text = replaced(text, "  delta: 0.02\n", "  delta: 0.02\n  joint_guard: {recovery: false}\n");
  const Scenario sc = parse_scenario(text, "limited");
  ASSERT_TRUE(sc.has_joint_limits());
  EXPECT_EQ(sc.joint_guard.reserve, 0.0);
  const RunResult r = run_scenario(sc);
  EXPECT_TRUE(r.summary.path->goal_reached);
  EXPECT_EQ(check_limits(sc, r.trajectory).violations, 0u);
  EXPECT_LT(r.summary.guard_active_fraction, 1.0);
  EXPECT_GT(r.summary.guard_active_fraction, 0.0);
  // Without testbed models: the core columns, the path's, then k_g.
  EXPECT_EQ(r.trajectory.columns, trajectory_columns(3, false, true, true));
}

// The pull-up resumes one task; a path has several, so a path with joint limits must turn the
// recovery off, and says which two keys clash.
TEST(PathInsideTheGuard, ThePullUpRecoveryIsRefusedWithBothKeysNamed) {
  std::string text = file_text("bay-parking.yaml");
  text = replaced(text, "hitch_offset: 0.048}", "hitch_offset: 0.048, joint_limit: 0.45}");
  ASSERT_TRUE(JointGuardParams<double>{}.recovery);  // the default
  try {
    parse_scenario(text, "limited");  // refused at load time: validate agrees with simulate
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(),
                 "controller.joint_guard.recovery: must be false with the path task "
                 "(controller.task: path): the pull-up resumes a single task, a path has "
                 "several (got true)");
  }
  JointGuardParams<double> g;
  EXPECT_FALSE(check_path_guard(g));
  g.recovery = false;
  EXPECT_TRUE(check_path_guard(g));
}

// One recorder for every run: a set-point, a tracking and a path run of the same vehicle share
// their core columns, and each ingredient only appends its own.
TEST(RunRecorder, PathAndNonPathRunsShareTheCoreColumns) {
  const std::vector<std::string> core = trajectory_columns(3, false, false, false);
  const RunResult sp = run_scenario(load_scenario("e2a"));
  const RunResult tt = run_scenario(load_scenario("e4"));
  const RunResult path = run_scenario(load_scenario_file(kDir + "/bay-parking.yaml"));
  EXPECT_EQ(sp.trajectory.columns, core);
  EXPECT_EQ(tt.trajectory.columns, core);
  ASSERT_EQ(path.trajectory.columns, trajectory_columns(3, false, true, false));
  ASSERT_GT(path.trajectory.columns.size(), core.size());
  EXPECT_TRUE(std::equal(core.begin(), core.end(), path.trajectory.columns.begin()));
  EXPECT_EQ(std::vector<std::string>(path.trajectory.columns.begin() + long(core.size()),
                                     path.trajectory.columns.end()),
            (std::vector<std::string>{"segment", "settling", "sigma", "s_r", "tractor_guided"}));
  // The summary's common accumulators run for paths too (the separate path loop left these 0).
  EXPECT_GT(path.summary.path_length, 3.0);  // the plan is 3.27 m long
  EXPECT_GT(path.summary.omega_0_variation, 0.0);
}

// The path follower is a loop controller: with every testbed model off, simulate_testbed drives
// it through exactly the operations of simulate_closed_loop.
TEST(PathLoopController, TestbedLoopWithModelsOffEqualsTheCoreLoopBitForBit) {
  const Scenario sc = load_scenario_file(kDir + "/bay-parking.yaml");
  const Vehicle<double> plant = sc.vehicle();
  std::vector<double> core, bed;
  for (int pass = 0; pass < 2; ++pass) {
    PathLoopController ctl(sc.controller_model(), sc.path->follower, sc.path->plan);
    StateVector<double, kDynamic> q = sc.initial_state();
    auto keep = [](std::vector<double>& out, const SimulationSample<double, kDynamic>& x,
                   const RunStep& step) {
      for (int i = 0; i < x.q.size(); ++i) out.push_back(x.q[i]);
      out.push_back(x.control.command[0]);
      out.push_back(x.control.command[1]);
      out.push_back(x.reference.posture.x);
      out.push_back(double(step.path->segment));
    };
    if (pass == 0)
      simulate_closed_loop(
          plant, ctl, sc.simulation, q,
          [&](const SimulationSample<double, kDynamic>& x, const RunStep& s) { keep(core, x, s); });
    else
      simulate_testbed(plant, ctl, sc.simulation, TestbedParams<double>{}, q,
                       [&](const TestbedSample<double, kDynamic>& x, const RunStep& s) {
                         keep(bed, x.base, s);
                       });
  }
  ASSERT_EQ(core.size(), bed.size());
  ASSERT_GT(core.size(), 0u);
  for (std::size_t i = 0; i < core.size(); ++i)
    ASSERT_TRUE(same_bits(core[i], bed[i])) << "value " << i << ": " << core[i] << " vs " << bed[i];
}

// The step of every loop controller is real-time: stepped along a whole run (segment changes, the
// cusp's set-point, guard factors below 1 included), it allocates nothing. Only the steps are
// counted; the RK4 step of the plant between them is not under test here.
template <typename Controller>
long allocations_in_steps(const Scenario& sc, Controller& ctl, std::size_t& guarded) {
  const Vehicle<double> plant = sc.vehicle();
  const int n = sc.trailer_count();
  StateVector<double, kDynamic> q = sc.initial_state();
  Rk4Workspace<double, kDynamic> work(n);
  const double T = sc.simulation.control_period;
  long allocations = 0;
  for (long k = 0; k <= sc.simulation.periods(); ++k) {
    const Posture<double> q_N{q[n], q[n + 1], q[n + 2]};
    ntrailer::testing::start_counting_allocations();
    const RunStep step = ctl.step(double(k) * T, q_N, q.head(n));
    allocations += ntrailer::testing::stop_counting_allocations();
    if (step.guard && step.guard->factor < 1) ++guarded;
    rk4_step(plant, q, step.control.command, T, work);
  }
  return allocations;
}

TEST(LoopControllers, StepsAllocateNothing) {
  std::string text = file_text("bay-parking.yaml");
  text = replaced(text, "hitch_offset: 0.048}", "hitch_offset: 0.048, joint_limit: 0.45}");
  text = replaced(text, "  delta: 0.02\n", "  delta: 0.02\n  joint_guard: {recovery: false}\n");
  const Scenario path = parse_scenario(text, "limited");
  std::size_t guarded = 0;
  PathLoopController p(path.controller_model(), path.path->follower, path.path->plan,
                       path.joint_guard);
  EXPECT_EQ(allocations_in_steps(path, p, guarded), 0);
  EXPECT_GT(guarded, 0u);
  EXPECT_TRUE(p.follower().is_goal_reached());

  const Scenario sp = load_scenario_file(kDir + "/e2a-joint-limits.yaml");
  guarded = 0;
  GuardedCascadeLoopController g(sp.controller_model(), sp.controller, sp.joint_guard,
                                 sp.reference);
  EXPECT_EQ(allocations_in_steps(sp, g, guarded), 0);
  EXPECT_GT(guarded, 0u);

  const Scenario tt = load_scenario("e4");
  CascadeLoopController c(tt.controller_model(), tt.controller, tt.reference);
  EXPECT_EQ(allocations_in_steps(tt, c, guarded), 0);
}

}  // namespace
