// The scenario's one description read and written: for every shipped scenario and for seeded
// random valid ones, load -> scenario_to_yaml -> load gives the same scenario (the same text
// again) and the same run, byte for byte.
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace ntrailer {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> shipped_scenarios() {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(NTRAILER_SCENARIO_DIR)) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    if (e.path().parent_path().filename() == "sweeps") continue;  // sweep files, not scenarios
    // map_server files and planned scenarios, whose summary.json holds the planning CPU time
    // (tests/plan/test_plan_scenario.cpp reads them back)
    if (e.path().parent_path().filename() == "maps") continue;
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The run shortened to at most `seconds` (and to whole control periods), so that every shipped
// scenario can be simulated twice in the default suite.
std::string shortened(const Scenario& sc, double seconds) {
  std::string yaml = scenario_to_yaml(sc);
  if (sc.simulation.duration <= seconds) return yaml;
  const std::string key = "  duration: ";
  const auto at = yaml.find(key, yaml.find("\nsimulation:"));
  const auto end = yaml.find('\n', at);
  const double T = sc.simulation.control_period;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", std::round(seconds / T) * T);
  return yaml.substr(0, at + key.size()) + buf + yaml.substr(end);
}

void expect_round_trip(const Scenario& a, const std::string& what, double seconds) {
  const std::string text = scenario_to_yaml(a);
  Scenario b;
  ASSERT_NO_THROW(b = parse_scenario(text, what)) << what << "\n" << text;
  // The written scenario is complete: writing it again changes nothing.
  EXPECT_EQ(scenario_to_yaml(b), text) << what;
  EXPECT_EQ(scenario_to_json(b), scenario_to_json(a)) << what;
  EXPECT_EQ(b.warnings, a.warnings) << what;
  // Both give the same run, byte for byte (shortened: the loader's job ends at t = 0).
  const Scenario a_short = parse_scenario(shortened(a, seconds), what);
  const Scenario b_short = parse_scenario(shortened(b, seconds), what);
  const RunResult ra = run_scenario(a_short), rb = run_scenario(b_short);
  EXPECT_EQ(trajectory_csv(ra.trajectory), trajectory_csv(rb.trajectory)) << what;
  EXPECT_EQ(summary_json(a_short, ra.summary), summary_json(b_short, rb.summary)) << what;
}

TEST(ScenarioRoundTrip, EveryShippedScenario) {
  const std::vector<std::string> files = shipped_scenarios();
  ASSERT_GE(files.size(), 15u);
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    expect_round_trip(load_scenario_file(f), f, 3.0);
  }
}

TEST(ScenarioRoundTrip, EveryBuiltinScenario) {
  for (const BuiltinScenario& b : builtin_scenarios()) {
    SCOPED_TRACE(b.name);
    expect_round_trip(load_scenario(b.name), b.name, 3.0);
  }
}

// A data file is written inline: the written scenario no longer needs the file.
TEST(ScenarioRoundTrip, FilesAreWrittenInline) {
  const std::string f = std::string(NTRAILER_SCENARIO_DIR) + "/recorded-trajectory.yaml";
  const Scenario sc = load_scenario_file(f);
  const std::string text = scenario_to_yaml(sc);
  EXPECT_EQ(text.find("file:"), std::string::npos);
  EXPECT_NE(text.find("samples:"), std::string::npos);
  // parsed with no folder to resolve files against
  EXPECT_EQ(scenario_to_yaml(parse_scenario(text, "inline")), text);
}

// Every default is written out: a minimal scenario comes back with all sections and keys.
TEST(ScenarioRoundTrip, DefaultsAreWrittenOut) {
  const Scenario sc = parse_scenario(R"(
vehicle:
  tractor: {wheel_radius: 0.03, wheel_base: 0.2}
  trailers: [{length: 0.2, hitch_offset: -0.05}]
controller: {task: set_point, k_a: 2, k_p: 1, eta: 0.5, sigma: -1, w: 0.03, delta: 0.001}
reference: {set_point: {theta: 0, x: 0, y: 0}}
initial: {beta: [0], theta: 0, x: 1, y: 0.5}
simulation: {duration: 1}
)",
                                     "minimal");
  const std::string text = scenario_to_yaml(sc);
  for (const char* key : {"\n  control_period: 0.01\n", "\n  substeps: 10\n", "\n  epsilon: 0\n",
                          "\n  joint_guard:\n", "\n    pull_up_speed: 0.15\n",
                          "\nsummary:\n  folding_angle: ", "\nseed: 0\n",
                          "\nsensors:\n  vision:\n    enabled: false\n", "\n    period: 0.04\n",
                          "\nestimation:\n  enabled: false\n", "\n  odometry: \"pbe\"\n",
                          "\nactuators:\n  enabled: false\n", "\n  speed_factor:\n    right: 1\n"})
    EXPECT_NE(text.find(key), std::string::npos) << key << " missing in\n" << text;
  // Absent limits stay absent (they are infinite).
  EXPECT_EQ(text.find("joint_limit:"), std::string::npos);
  EXPECT_EQ(text.find("max_wheel_speed:"), text.find("max_wheel_speed:", text.find("actuators")));
}

// Seeded random valid scenarios: vehicles of 1-6 trailers, either task, any testbed models.
TEST(ScenarioRoundTrip, SeededRandomScenarios) {
  const unsigned seed = 20261215;
  std::mt19937_64 rng(seed);
  auto u = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto coin = [&] { return std::bernoulli_distribution(0.5)(rng); };
  int made = 0;
  for (int k = 0; k < 60; ++k) {
    const int n = 1 + int(rng() % 6);
    const double sigma = coin() ? 1.0 : -1.0;
    const double sign = -sigma;  // Eq. 36: L_h of the sign -sigma
    std::string y = "name: random-" + std::to_string(k) +
                    "\nvehicle:\n  tractor: {wheel_radius: " + std::to_string(u(0.02, 0.05)) +
                    ", wheel_base: " + std::to_string(u(0.1, 0.3));
    if (coin()) y += ", max_wheel_speed: " + std::to_string(u(10, 40));
    y += "}\n  trailers:\n";
    std::string beta;
    for (int i = 0; i < n; ++i) {
      y += "    - {length: " + std::to_string(u(0.1, 0.4)) +
           ", hitch_offset: " + std::to_string(sign * u(0.01, 0.08));
      if (coin()) y += ", joint_limit: " + std::to_string(u(0.8, 1.4));
      y += "}\n";
      beta += (i ? ", " : "") + std::to_string(u(-0.1, 0.1));
    }
    const bool tracking = coin();
    y += std::string("controller: {task: ") + (tracking ? "tracking" : "set_point") +
         ", k_a: " + std::to_string(u(1, 4)) + ", k_p: " + std::to_string(u(0.5, 1)) +
         ", sigma: " + std::to_string(int(sigma));
    if (!tracking) y += ", eta: 0.3, w: 0.03, delta: 0.001";
    y += "}\n";
    if (tracking)
      y += "reference: {trajectory: {type: ellipse, ax: " + std::to_string(u(0.5, 1)) +
           ", ay: " + std::to_string(u(0.3, 0.6)) + ", omega: " + std::to_string(sigma * 0.1) +
           "}}\n";
    else
      y += "reference: {set_point: {theta: 0, x: 0, y: 0}}\n";
    y += "initial: {beta: [" + beta + "], theta: " + std::to_string(u(-0.3, 0.3)) +
         ", x: " + std::to_string(u(0.5, 1)) + ", y: " + std::to_string(u(0.2, 0.6)) + "}\n";
    y += "simulation: {duration: 1, control_period: 0.01, substeps: " +
         std::to_string(1 + rng() % 10) + "}\nseed: " + std::to_string(rng() % 100000) + "\n";
    if (coin())
      y += "sensors:\n  vision: {rate: 25, latency: 0.008, position_noise: 0.001}\n"
           "  joint_encoders: {bits: 14}\n";
    if (coin()) y += "estimation: {vision_weight: " + std::to_string(u(0, 1)) + "}\n";
    if (coin()) y += "actuators: {time_constant: 0.02, speed_factor: {right: 1.01, left: 0.99}}\n";
    Scenario sc;
    try {
      sc = parse_scenario(y, "random");
    } catch (const ScenarioError& e) {
      ADD_FAILURE() << "seed " << seed << ", scenario " << k << ": " << e.what() << "\n" << y;
      continue;
    }
    SCOPED_TRACE("seed " + std::to_string(seed) + ", scenario " + std::to_string(k));
    expect_round_trip(sc, "random", 1.0);
    ++made;
  }
  EXPECT_EQ(made, 60);
}

}  // namespace
}  // namespace ntrailer

namespace ntrailer {
namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A run directory reproduces itself: its scenario.yaml, run again, gives its trajectory.csv byte
// for byte, for every shipped scenario at its full length (no data file needed: they are inline).
TEST(SelfDescribingRuns, ScenarioYamlReproducesTheTrajectory) {
  for (const std::string& f : shipped_scenarios()) {
    SCOPED_TRACE(f);
    const Scenario sc = load_scenario_file(f);
    const fs::path dir = fs::path(testing::TempDir()) /
                         ("self-" + std::to_string(::getpid()) + "-" + fs::path(f).stem().string());
    fs::remove_all(dir);
    write_run(dir.string(), sc, run_scenario(sc), false);
    const Scenario again = load_scenario_file((dir / "scenario.yaml").string());
    EXPECT_EQ(trajectory_csv(run_scenario(again).trajectory), slurp(dir / "trajectory.csv"));
    EXPECT_EQ(scenario_to_yaml(again), slurp(dir / "scenario.yaml"));
  }
}

}  // namespace
}  // namespace ntrailer
