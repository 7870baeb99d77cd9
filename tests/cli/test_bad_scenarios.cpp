// Broken scenario files through the CLI, table-driven: for each, `ntrailer simulate FILE -o DIR`
// exits with 2, prints exactly the expected line on stderr (and nothing else, nothing on stdout)
// and leaves no output directory behind. Then the files that are not scenarios at all (empty,
// binary, not UTF-8, deeply nested, 100 MB, 100,000 trailers), and the warnings channel.
#include "cli_runner.hpp"

#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

namespace {

using ntrailer::test::CliResult;
using ntrailer::test::read_text;
using ntrailer::test::run_cli;
using ntrailer::test::ScratchDir;
using ntrailer::test::write_text;

// A valid set-point scenario (the paper's E2A vehicle, one second long) and a valid tracking one.
const std::string kSetPoint = R"(name: sp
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
  w: 0.0316
  delta: 0.02
reference:
  set_point: {theta: 0.0, x: -0.7, y: 0.0}
initial: {beta: [0.0, 0.0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 1.0, control_period: 0.01, substeps: 10}
)";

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
  trajectory: {type: lissajous, ax: 0.6, ay: 0.6, wx: 0.2, wy: 0.1}
initial: {beta: [0.0], theta: 3.6, x: 0.2, y: -0.3}
simulation: {duration: 1.0}
)";

// `base` with its one occurrence of `from` replaced by `to`.
std::string edit(const std::string& base, const std::string& from, const std::string& to) {
  const std::size_t at = base.find(from);
  if (at == std::string::npos || base.find(from, at + 1) != std::string::npos)
    throw std::logic_error("test table: '" + from + "' must occur exactly once");
  return base.substr(0, at) + to + base.substr(at + from.size());
}
std::string sp(const std::string& from, const std::string& to) {
  return edit(kSetPoint, from, to);
}
std::string tt(const std::string& from, const std::string& to) {
  return edit(kTracking, from, to);
}

// A flow list of n trailers, the first anchored and the others aliases of it (4 bytes each).
std::string aliased_trailers(int n) {
  std::string s = "[&t {length: 0.229, hitch_offset: 0.048}";
  for (int i = 1; i < n; ++i) s += ", *t";
  return s + "]";
}

// A block mapping nested `levels` deep, one more space of indentation per level.
std::string deep_block_mapping(int levels) {
  std::string s;
  for (int i = 0; i < levels; ++i)
    s += std::string(std::size_t(i), ' ') + "k" + std::to_string(i) + ":\n";
  return s + std::string(std::size_t(levels), ' ') + "1\n";
}

struct BadCase {
  const char* name;
  std::string yaml;
  std::string message;  ///< the stderr line; "{file}" stands for the file's path
};

std::vector<BadCase> bad_cases() {
  const std::string trailers2 =
      "    - {length: 0.229, hitch_offset: 0.048}\n"
      "    - {length: 0.229, hitch_offset: 0.048}\n";
  return {
      // Files that are not a scenario mapping.
      {"empty", "", "{file}: is empty; expected a scenario mapping"},
      {"only_comments", "# nothing here\n\n", "{file}: is empty; expected a scenario mapping"},
      {"plain_text", "hello world\n",
       "{file}: must be a mapping of scenario sections (got hello world)"},
      {"csv_table", "t,x,y\n0,1,2\n",
       "{file}: must be a mapping of scenario sections (got t,x,y 0,1,2)"},
      {"top_level_list", "- 1\n- 2\n",
       "{file}: must be a mapping of scenario sections (got a list)"},
      {"unclosed_flow", "vehicle: {tractor: [1, 2\n",
       "{file}:2:1: not valid YAML: end of sequence flow not found"},
      {"bad_indentation", "name: a\n  b: c\n", "{file}:2:4: not valid YAML: illegal map value"},
      {"nul_byte", std::string("name: a\0b\n", 10),
       "{file}: is binary (a NUL byte at offset 7); expected a YAML text file"},
      {"latin1_byte", "name: caf\xe9\n", "{file}:1:10: is not UTF-8 text (byte 0xe9)"},
      {"deep_flow_nesting", "a: " + std::string(100000, '['),
       "{file}:1:36: is nested more than 32 levels deep; a scenario needs 4"},
      {"deep_block_nesting", deep_block_mapping(600),
       "{file}:499:504: not valid YAML: nested too deeply; a scenario needs 4 levels"},
      // Keys.
      {"misspelt_section", sp("vehicle:", "vehicel:"),
       "vehicel: is not a known key; did you mean 'vehicle'? (got 'vehicel')"},
      {"unknown_section", sp("name: sp\n", "name: sp\nplots: true\n"),
       "plots: is not a known key here; known keys: name, description, vehicle, controller, "
       "reference, initial, simulation, summary, seed, sensors, estimation, actuators, plant "
       "(got 'plots')"},
      {"misspelt_trailer_key",
       sp("- {length: 0.229, hitch_offset: 0.048}\n    - {length",
          "- {lenght: 0.229, hitch_offset: 0.048}\n    - {length"),
       "vehicle.trailers[0].lenght: is not a known key; did you mean 'length'? (got 'lenght')"},
      {"duplicate_key", sp("  k_p: 1.0\n", "  k_p: 1.0\n  k_p: 2.0\n"),
       "controller.k_p: is given twice; each key may appear once (got a second 'k_p')"},
      {"non_scalar_key", sp("name: sp\n", "name: sp\n[a, b]: 1\n"),
       "scenario: keys must be plain names (got a list)"},
      {"missing_vehicle", sp(kSetPoint.substr(9, kSetPoint.find("controller:") - 9), ""),
       "vehicle: is required (got nothing)"},
      {"missing_wheel_radius", sp("wheel_radius: 0.0293, ", ""),
       "vehicle.tractor.wheel_radius: is required (got nothing)"},
      {"missing_task", sp("  task: set_point\n", ""), "controller.task: is required (got nothing)"},
      {"unknown_task", sp("task: set_point", "task: parking"),
       "controller.task: must be set_point, tracking or path (got 'parking')"},
      {"eta_in_tracking", tt("  sigma: -1\n", "  sigma: -1\n  eta: 0.5\n"),
       "controller.eta: applies to the set_point task only (got 0.5)"},
      {"delta_in_tracking", tt("  sigma: -1\n", "  sigma: -1\n  delta: 0.02\n"),
       "controller.delta: applies to the set_point task only (got 0.02)"},
      {"trajectory_in_set_point",
       sp("reference:\n", "reference:\n  trajectory: {type: ellipse, ax: 1, ay: 1, omega: 1}\n"),
       "reference.trajectory: applies to the tracking task only (got a trajectory)"},
      {"set_point_in_tracking",
       tt("reference:\n", "reference:\n  set_point: {theta: 0, x: 0, y: 0}\n"),
       "reference.set_point: applies to the set_point task only (got a set-point)"},
      {"summary_w_in_set_point", sp("simulation:", "summary: {w: 0.1}\nsimulation:"),
       "summary.w: applies to the tracking task only (set-point uses controller.w and delta) "
       "(got 0.1)"},
      {"missing_initial_theta", sp("theta: 0.5, ", ""), "initial.theta: is required (got nothing)"},
      {"missing_set_point", sp("  set_point: {theta: 0.0, x: -0.7, y: 0.0}\n", "  {}\n"),
       "reference.set_point: is required (got nothing)"},
      // Types and finiteness.
      {"number_is_a_word", sp("k_a: 2.0", "k_a: fast"),
       "controller.k_a: must be a number (got 'fast')"},
      {"number_is_a_list", sp("k_a: 2.0", "k_a: [2.0]"),
       "controller.k_a: must be a number (got a list)"},
      {"number_is_empty", sp("k_a: 2.0", "k_a:"), "controller.k_a: must be a number (got nothing)"},
      {"number_is_hex", sp("k_a: 2.0", "k_a: 0x2"), "controller.k_a: must be a number (got '0x2')"},
      {"number_is_bool", sp("k_a: 2.0", "k_a: true"),
       "controller.k_a: must be a number (got 'true')"},
      {"number_is_nan", sp("k_p: 1.0", "k_p: .nan"),
       "controller.k_p: must be a finite number (got .nan)"},
      {"number_is_inf", sp("wheel_base: 0.15", "wheel_base: .inf"),
       "vehicle.tractor.wheel_base: must be a finite number (got .inf)"},
      {"number_overflows", sp("k_p: 1.0", "k_p: 1e999"),
       "controller.k_p: must be a finite number within the range of double (got '1e999')"},
      {"number_is_minus_nan", sp("k_p: 1.0", "k_p: -nan"),
       "controller.k_p: must be a finite number (got '-nan')"},
      {"name_is_a_list", sp("name: sp", "name: [a]"), "name: must be a string (got a list)"},
      {"trailers_not_a_list", sp("  trailers:\n" + trailers2, "  trailers: 2\n"),
       "vehicle.trailers: must be a list of at least 1 trailer (got 2)"},
      {"trailers_empty", sp("  trailers:\n" + trailers2, "  trailers: []\n"),
       "vehicle.trailers: must be a list of at least 1 trailer (got a list)"},
      {"beta_not_a_list", sp("beta: [0.0, 0.0]", "beta: 0.0"),
       "initial.beta: must be a list of numbers (got 0.0)"},
      // Ranges: the vehicle.
      {"wheel_radius_zero", sp("wheel_radius: 0.0293", "wheel_radius: 0"),
       "vehicle.tractor.wheel_radius: must be a finite number > 0 (got 0)"},
      {"wheel_base_negative", sp("wheel_base: 0.15", "wheel_base: -0.15"),
       "vehicle.tractor.wheel_base: must be a finite number > 0 (got -0.15)"},
      {"max_wheel_speed_zero", sp("max_wheel_speed: 6.0", "max_wheel_speed: 0"),
       "vehicle.tractor.max_wheel_speed: must be > 0 (got 0)"},
      {"trailer_length_zero",
       sp("- {length: 0.229, hitch_offset: 0.048}\n    - {length",
          "- {length: 0, hitch_offset: 0.048}\n    - {length"),
       "vehicle.trailers[0].length: must be a finite number > 0 (got 0)"},
      {"hitch_offset_zero", sp("hitch_offset: 0.048}\ncontroller", "hitch_offset: 0}\ncontroller"),
       "vehicle.trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)"},
      {"too_many_trailers",
       sp("  trailers:\n" + trailers2, "  trailers: " + aliased_trailers(1001) + "\n"),
       "vehicle.trailers: must list at most 1000 trailers (got 1001 trailers)"},
      // Ranges: the controller (the paper's necessary conditions).
      {"sigma_half", sp("sigma: -1", "sigma: 0.5"),
       "controller.sigma: must be -1 (backward) or +1 (forward) (got 0.5)"},
      {"sigma_zero", sp("sigma: -1", "sigma: 0"),
       "controller.sigma: must be -1 (backward) or +1 (forward) (got 0)"},
      {"k_p_zero", sp("k_p: 1.0", "k_p: 0"), "controller.k_p: must be a finite number > 0 (got 0)"},
      {"k_a_negative", sp("k_a: 2.0", "k_a: -2"),
       "controller.k_a: must be a finite number > 0 (got -2)"},
      {"epsilon_negative", sp("epsilon: 0.01", "epsilon: -0.01"),
       "controller.epsilon: must be a finite number >= 0 (got -0.01)"},
      {"eta_equals_k_p", sp("eta: 0.8", "eta: 1.0"),
       "controller.eta: must lie in (0, k_p) (Eq. 32) (got 1)"},
      {"eta_zero", sp("eta: 0.8", "eta: 0"),
       "controller.eta: must lie in (0, k_p) (Eq. 32) (got 0)"},
      {"w_zero", sp("w: 0.0316", "w: 0"), "controller.w: must lie in (0, 1] (Eq. 17) (got 0)"},
      {"w_above_one", sp("w: 0.0316", "w: 1.5"),
       "controller.w: must lie in (0, 1] (Eq. 17) (got 1.5)"},
      {"delta_negative", sp("delta: 0.02", "delta: -0.02"),
       "controller.delta: must be a finite number >= 0 (got -0.02)"},
      {"epsilon_above_delta", sp("epsilon: 0.01", "epsilon: 0.05"),
       "controller.epsilon: must not exceed delta for the set-point task (Eq. 33) (got 0.05)"},
      {"model_lengths_count", sp("  delta: 0.02\n", "  delta: 0.02\n  lengths: [0.2]\n"),
       "controller.lengths: must list one value per trailer (2) (got 1 values)"},
      {"model_length_negative", sp("  delta: 0.02\n", "  delta: 0.02\n  lengths: [0.2, -0.2]\n"),
       "controller.lengths[1]: must be > 0 (got -0.2)"},
      {"model_hitch_offset_zero",
       sp("  delta: 0.02\n", "  delta: 0.02\n  hitch_offsets: [0.0, 0.05]\n"),
       "controller.hitch_offsets[0]: must be non-zero for a non-standard N-trailer (got 0)"},
      // Ranges: reference, initial configuration, timing, summary.
      {"beta_count", sp("beta: [0.0, 0.0]", "beta: [0.0]"),
       "initial.beta: must list one joint angle per trailer (2) (got 1 values)"},
      {"trajectory_type_unknown", tt("type: lissajous", "type: spiral"),
       "reference.trajectory.type: must be one of: ellipse, lissajous, line, circle, unicycle, "
       "samples (got 'spiral')"},
      {"trajectory_key_of_other_type", tt("wx: 0.2", "omega: 0.2"),
       "reference.trajectory.omega: is not a known key here; known keys: type, ax, ay, wx, wy, px, "
       "py, cx, cy (got 'omega')"},
      {"ellipse_axis_zero",
       tt("{type: lissajous, ax: 0.6, ay: 0.6, wx: 0.2, wy: 0.1}",
          "{type: ellipse, ax: 0, ay: 0.4, omega: 0.1}"),
       "reference.trajectory.ax: must be > 0 (got 0)"},
      {"ellipse_omega_zero",
       tt("{type: lissajous, ax: 0.6, ay: 0.6, wx: 0.2, wy: 0.1}",
          "{type: ellipse, ax: 0.6, ay: 0.4, omega: 0}"),
       "reference.trajectory.omega: must be non-zero for a persistently exciting reference (A2) "
       "(got 0)"},
      {"lissajous_wx_zero", tt("wx: 0.2", "wx: 0"),
       "reference.trajectory.wx: must be non-zero (got 0)"},
      {"duration_zero", sp("duration: 1.0", "duration: 0"),
       "simulation.duration: must be a finite number > 0 (got 0)"},
      {"duration_not_multiple", sp("duration: 1.0", "duration: 1.005"),
       "simulation.duration: must be an integer multiple of control_period (got 1.005)"},
      {"control_period_negative", sp("control_period: 0.01", "control_period: -0.01"),
       "simulation.control_period: must be a finite number > 0 (got -0.01)"},
      {"substeps_zero", sp("substeps: 10", "substeps: 0"),
       "simulation.substeps: must be an integer in [1, 1000000] (got 0)"},
      {"substeps_fraction", sp("substeps: 10", "substeps: 2.5"),
       "simulation.substeps: must be an integer in [1, 1000000] (got 2.5)"},
      {"log_too_large", sp("duration: 1.0", "duration: 86400"),
       "simulation.duration: must keep the log within 50000000 values (instants x columns); this "
       "run would log 8640001 instants x 32 columns (got 86400)"},
      {"too_many_integration_steps",
       sp("duration: 1.0, control_period: 0.01, substeps: 10",
          "duration: 10000, control_period: 1, substeps: 1000000"),
       "simulation.substeps: must keep control periods x substeps within 1000000000 integration "
       "steps (got 1000000)"},
      {"folding_angle_zero", sp("simulation:", "summary: {folding_angle: 0}\nsimulation:"),
       "summary.folding_angle: must be > 0 (got 0)"},
      {"settling_time_beyond_run", tt("simulation:", "summary: {settling_time: 5}\nsimulation:"),
       "summary.settling_time: must lie in [0, simulation.duration] (got 5)"},
  };
}

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.name;
}

class BadScenario : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScenario, ExitsWithTwoAndOneExactLineAndWritesNothing) {
  const BadCase& c = GetParam();
  ScratchDir dir("bad");
  const auto file = dir / "scenario.yaml", out = dir / "out";
  write_text(file, c.yaml);
  const CliResult r = run_cli(dir, {"simulate", file.string(), "-o", out.string()});
  std::string expected = c.message;
  if (const auto at = expected.find("{file}"); at != std::string::npos)
    expected.replace(at, 6, file.string());
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], expected);
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(Table, BadScenario, ::testing::ValuesIn(bad_cases()),
                         [](const auto& info) { return std::string(info.param.name); });

// The bases themselves are valid: every failure above is the edit's.
TEST(BadScenarioBases, AreValid) {
  for (const std::string* base : {&kSetPoint, &kTracking}) {
    const ntrailer::Scenario sc = ntrailer::parse_scenario(*base);
    EXPECT_TRUE(sc.warnings.empty()) << sc.name;
  }
}

// Files far beyond what a scenario is: answered quickly with a clear line, nothing written.
class HugeScenario : public ::testing::Test {
 protected:
  void expect_rejected(const std::string& text, const std::string& message_tail) {
    ScratchDir dir("huge");
    const auto file = dir / "scenario.yaml", out = dir / "out";
    write_text(file, text);
    const auto start = std::chrono::steady_clock::now();
    const CliResult r = run_cli(dir, {"simulate", file.string(), "-o", out.string()});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.exit_code, 2);
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err.substr(0, 500);
    EXPECT_EQ(r.err_lines()[0], file.string() + message_tail);
    EXPECT_FALSE(std::filesystem::exists(out));
    RecordProperty("seconds", std::to_string(seconds));
  }
};

TEST(HugeScenarioFile, HundredMegabyteFileIsRefusedBeforeReading) {
  ScratchDir dir("huge");
  const auto file = dir / "scenario.yaml", out = dir / "out";
  write_text(file, kSetPoint + "description: \"");
  std::filesystem::resize_file(file, std::uintmax_t(100) << 20);  // sparse: cheap to make
  const CliResult r = run_cli(dir, {"simulate", file.string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err.substr(0, 500);
  EXPECT_EQ(r.err_lines()[0], file.string() +
                                  ": is 104857600 bytes; a scenario file may have "
                                  "at most 1048576 bytes");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(HugeScenario, HundredThousandTrailersAreRefused) {
  std::string trailers;
  for (int i = 0; i < 100000; ++i) trailers += "    - {length: 0.229, hitch_offset: 0.048}\n";
  const std::string text = edit(
      kSetPoint,
      "    - {length: 0.229, hitch_offset: 0.048}\n    - {length: 0.229, hitch_offset: 0.048}\n",
      trailers);
  expect_rejected(text, ": is " + std::to_string(text.size()) +
                            " bytes; a scenario file may have at most 1048576 bytes");
}

TEST(HugeScenarioCompact, HundredThousandAliasedTrailersHitTheTrailerLimit) {
  // Aliases make 100,000 trailers fit in 400 kB, under the size limit: the trailer limit answers.
  ScratchDir dir("alias");
  const auto file = dir / "scenario.yaml", out = dir / "out";
  const std::string text =
      edit(kSetPoint,
           "  trailers:\n    - {length: 0.229, hitch_offset: 0.048}\n    - {length: 0.229, "
           "hitch_offset: 0.048}\n",
           "  trailers: " + aliased_trailers(100000) + "\n");
  ASSERT_LT(text.size(), std::size_t(1) << 20);
  write_text(file, text);
  const CliResult r = run_cli(dir, {"simulate", file.string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err.substr(0, 500);
  EXPECT_EQ(r.err_lines()[0],
            "vehicle.trailers: must list at most 1000 trailers (got 100000 trailers)");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Warnings: one line each on stderr, the run still happens, summary.json lists them.
TEST(ScenarioWarnings, AreReportedOnStderrAndInSummary) {
  ScratchDir dir("warn");
  const auto file = dir / "scenario.yaml", out = dir / "out";
  write_text(file, sp("sigma: -1", "sigma: 1"));
  const CliResult r = run_cli(dir, {"simulate", file.string(), "-o", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  const std::string expected =
      "warning: controller.sigma: 1 drives forward with positive hitch offsets; Eq. 36 asks "
      "sigma = -1 (-sgn(L_h)), otherwise the vehicle may fold";
  EXPECT_EQ(r.err_lines()[0], expected);
  const std::string summary = read_text(out / "summary.json");
  EXPECT_NE(summary.find("\"warnings\": [\n    \"controller.sigma: 1 drives forward"),
            std::string::npos)
      << summary;
}

TEST(ScenarioWarnings, HeterogeneousHitchingAndRemarkTwo) {
  const ntrailer::Scenario sc =
      ntrailer::parse_scenario(edit(sp("k_a: 2.0", "k_a: 0.5"), "hitch_offset: 0.048}\ncontroller",
                                    "hitch_offset: -0.048}\ncontroller"));
  ASSERT_EQ(sc.warnings.size(), 2u);
  EXPECT_EQ(sc.warnings[0],
            "controller.k_a: 0.5 is below k_p = 1; Remark 2 takes k_a = 2 k_p = 2 since orienting "
            "is the crucial VFO subprocess; expect a slow, wide approach");
  EXPECT_EQ(sc.warnings[1],
            "vehicle.trailers: hitch offsets of both signs (1 positive, 1 negative): heterogeneous "
            "hitching, no sigma satisfies Eq. 36 for every joint and the vehicle may fold "
            "(Remark 3)");
}

TEST(ScenarioWarnings, EnvelopeAboveReferenceSpeed) {
  const ntrailer::Scenario sc = ntrailer::parse_scenario(tt("epsilon: 0.02", "epsilon: 0.5"));
  ASSERT_EQ(sc.warnings.size(), 1u);
  EXPECT_EQ(sc.warnings[0].rfind("controller.epsilon: 0.5 is not below the reference's minimum "
                                 "speed ",
                                 0),
            0u)
      << sc.warnings[0];
}

TEST(ScenarioWarnings, PaperScenariosHaveNone) {
  for (const auto& b : ntrailer::builtin_scenarios()) {
    const ntrailer::Scenario sc = ntrailer::parse_scenario(b.yaml, b.name);
    EXPECT_TRUE(sc.warnings.empty())
        << b.name << ": " << (sc.warnings.empty() ? "" : sc.warnings[0]);
  }
}

}  // namespace
