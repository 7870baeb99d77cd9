// One error of each kind through the CLI binary: its exit code and its exact one line on stderr.
// The README's contract: 2 for bad input (a scenario, a sweep, a path, the command line, a run
// directory's contents: ErrorKind::invalid_input and ErrorKind::refused), 1 for I/O and other
// failures (ErrorKind::io). Bad input is printed as the library says it (the line begins with
// the key path or the file); every other error after "ntrailer: ".
#include "cli_runner.hpp"

#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <string>

namespace {

using ntrailer::test::CliResult;
using ntrailer::test::read_text;
using ntrailer::test::run_cli;
using ntrailer::test::ScratchDir;
using ntrailer::test::write_text;

// `text` with `from` replaced by `to`; `from` must occur exactly once.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A built-in scenario cut to one second, with `from` replaced by `to`, written to `dir`.
std::string scenario_file(const ScratchDir& dir, const std::string& name,
                          const std::string& from = "", const std::string& to = "") {
  std::string text =
      replaced(ntrailer::find_builtin_scenario(name)->yaml, "duration: 40.0", "duration: 1.0");
  if (!from.empty()) text = replaced(text, from, to);
  const auto path = dir / (name + ".yaml");
  write_text(path, text);
  return path.string();
}

void expect_one_line(const CliResult& r, int exit_code, const std::string& line) {
  EXPECT_EQ(r.exit_code, exit_code) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], line);
}

TEST(ExitCodes, ABadScenarioIsTwoWithTheKeyPathRuleAndValue) {
  ScratchDir dir("exit-scenario");
  const std::string two = "trailers:\n    - {length: 0.229, hitch_offset: 0.048}\n    - ";
  const std::string file = scenario_file(dir, "e2a", two + "{length: 0.229, hitch_offset: 0.048}",
                                         two + "{length: 0.229, hitch_offset: 0}");
  const CliResult r = run_cli(dir, {"simulate", file, "-o", (dir / "run").string(), "-q"});
  expect_one_line(
      r, 2,
      "vehicle.trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)");
}

TEST(ExitCodes, AScenarioFileThatCannotBeOpenedIsTwo) {
  ScratchDir dir("exit-nofile");
  const std::string file = (dir / "nowhere.yaml").string();
  expect_one_line(run_cli(dir, {"validate", file}), 2, file + ": cannot be opened");
}

TEST(ExitCodes, ABadPathIsTwoWithTheWaypoint) {
  ScratchDir dir("exit-path");
  std::string text = read_text(std::string(NTRAILER_SCENARIO_DIR) + "/bay-parking.yaml");
  text = replaced(text, "      - [0.5, 0.1]\n", "      - [0.0, 0.0]\n");
  write_text(dir / "bay.yaml", text);
  expect_one_line(run_cli(dir, {"validate", (dir / "bay.yaml").string()}), 2,
                  "reference.path.waypoints[2]: must lie at least 0.001 m from waypoints[1] "
                  "(min_spacing) (got a distance of 0 m)");
}

TEST(ExitCodes, ABadSweepIsTwoWithTheKeyPath) {
  ScratchDir dir("exit-sweep");
  write_text(dir / "s.yaml", "base: e2a\ndraws: 0\n");
  expect_one_line(
      run_cli(dir, {"sweep", (dir / "s.yaml").string(), "-o", (dir / "out").string(), "-q"}), 2,
      "draws: must be an integer in [1, 1e9] (got 0)");
}

TEST(ExitCodes, AnEarlierRunWithoutForceIsTwo) {
  ScratchDir dir("exit-clobber");
  const std::string file = scenario_file(dir, "e2c");
  const std::string out = (dir / "run").string();
  ASSERT_EQ(run_cli(dir, {"simulate", file, "-o", out, "-q"}).exit_code, 0);
  expect_one_line(run_cli(dir, {"simulate", file, "-o", out, "-q"}), 2,
                  "ntrailer: " + out +
                      ": holds the files of an earlier run; pass --force to "
                      "replace them");
}

TEST(ExitCodes, OptionsThatExcludeEachOtherAreTwo) {
  ScratchDir dir("exit-options");
  write_text(dir / "s.yaml", "base: e2a\ndraws: 1\n");
  expect_one_line(run_cli(dir, {"sweep", (dir / "s.yaml").string(), "-o", (dir / "out").string(),
                                "-q", "--force", "--resume"}),
                  2, "ntrailer: --force and --resume exclude each other");
}

TEST(ExitCodes, APlotOfADirectoryWithoutARunIsTwo) {
  ScratchDir dir("exit-plot");
  const std::string run_dir = (dir / "nowhere").string();
  expect_one_line(run_cli(dir, {"plot", run_dir}), 2,
                  "ntrailer: " + run_dir + ": not a run directory (no such directory)");
}

TEST(ExitCodes, AnUnknownOptionIsTwo) {
  ScratchDir dir("exit-usage");
  const CliResult r = run_cli(dir, {"validate", "e2a", "--bogus"});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], "ntrailer: The following argument was not expected: --bogus");
}

// A first word that names no command is refused before CLI11 parses, so `--help` after it
// cannot turn the mistake into a help page and exit 0; a near miss gets the command it resembles.
TEST(ExitCodes, AnUnknownCommandIsTwoEvenWithHelpAfterIt) {
  ScratchDir dir("exit-command");
  expect_one_line(run_cli(dir, {"simulat", "e4"}), 2,
                  "ntrailer: simulat: is not a command; did you mean 'simulate'? (ntrailer "
                  "--help lists them)");
  expect_one_line(run_cli(dir, {"simulat", "--help"}), 2,
                  "ntrailer: simulat: is not a command; did you mean 'simulate'? (ntrailer "
                  "--help lists them)");
  expect_one_line(run_cli(dir, {"frobnicate"}), 2,
                  "ntrailer: frobnicate: is not a command; the commands are simulate, "
                  "scenarios, show, new, validate, plot, sweep, merge, compare, plan (ntrailer "
                  "--help lists them)");
  // The same check leaves the real commands and the top-level options alone.
  EXPECT_EQ(run_cli(dir, {"scenarios"}).exit_code, 0);
  EXPECT_EQ(run_cli(dir, {"--version"}).exit_code, 0);
}

TEST(ExitCodes, AnOutputThatCannotBeCreatedIsOne) {
  ScratchDir dir("exit-io");
  write_text(dir / "file", "x");
  const std::string out = (dir / "file" / "run").string();  // below a regular file
  expect_one_line(run_cli(dir, {"simulate", scenario_file(dir, "e2c"), "-o", out, "-q"}), 1,
                  "ntrailer: " + out + ": cannot be created: Not a directory");
}

TEST(ExitCodes, ASweepOutputThatCannotBeCreatedIsOne) {
  ScratchDir dir("exit-sweep-io");
  write_text(dir / "file", "x");
  write_text(dir / "s.yaml", "base: e2a\ndraws: 1\n");
  const std::string out = (dir / "file" / "out").string();
  expect_one_line(run_cli(dir, {"sweep", (dir / "s.yaml").string(), "-o", out, "-q"}), 1,
                  "ntrailer: " + out + ": cannot be created: Not a directory");
}

}  // namespace
