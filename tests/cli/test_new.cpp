// `ntrailer new FILE --from NAME`: a copy of a built-in scenario named after FILE, with its
// description marked as derived, that refuses to overwrite without --force.
#include "cli_runner.hpp"

#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <string>

namespace {
using namespace ntrailer::test;

TEST(NewScenario, CopiesTheBuiltinUnderTheFilesNameAndRunsTheSame) {
  ScratchDir dir("new");
  const auto file = dir / "my-parking.yaml";
  const CliResult r = run_cli(dir, {"new", file.string(), "--from", "e2a"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "wrote " + file.string() + " (scenario my-parking, from e2a)\n");
  ntrailer::Scenario copy = ntrailer::load_scenario(file.string());
  EXPECT_EQ(copy.name, "my-parking");
  EXPECT_EQ(copy.description,
            "derived from e2a: backward perpendicular parking, L_h = +0.048 m, reference (0, "
            "-0.7, 0)");
  // Only the two naming keys differ: the written scenarios agree once those are equal, and the
  // runs give the same trajectory bytes.
  ntrailer::Scenario original = ntrailer::load_scenario("e2a");
  original.name = copy.name;
  original.description = copy.description;
  EXPECT_EQ(ntrailer::scenario_to_yaml(copy), ntrailer::scenario_to_yaml(original));
  original.simulation.duration = copy.simulation.duration = 2.0;
  EXPECT_EQ(ntrailer::trajectory_csv(ntrailer::run_scenario(copy).trajectory),
            ntrailer::trajectory_csv(ntrailer::run_scenario(original).trajectory));
  // The first line says where the copy came from; the built-in's comments follow.
  const std::string text = read_text(file);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "# Derived from the built-in scenario e2a (ntrailer new); the notes below describe "
            "e2a.");
}

TEST(NewScenario, RefusesToOverwriteWithoutForce) {
  ScratchDir dir("new-force");
  const auto file = dir / "mine.yaml";
  write_text(file, "keep me\n");
  const CliResult r = run_cli(dir, {"new", file.string(), "--from", "e4"});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], "ntrailer: " + file.string() + ": exists; --force overwrites it");
  EXPECT_EQ(read_text(file), "keep me\n");
  const CliResult forced = run_cli(dir, {"new", file.string(), "--from", "e4", "--force"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(ntrailer::load_scenario(file.string()).name, "mine");
}

TEST(NewScenario, BadInputsExitTwoWithOneLine) {
  ScratchDir dir("new-bad");
  struct Case {
    std::vector<std::string> args;
    std::string line;
  };
  const std::string file = (dir / "x.yaml").string();
  const Case cases[] = {
      {{"new", file, "--from", "e9"},
       "--from: must name a built-in scenario (`ntrailer scenarios` lists them) (got 'e9')"},
      {{"new", (dir / "sub").string() + "/", "--from", "e2a"},
       "file: must end in a file name, whose stem names the scenario (got '" +
           (dir / "sub").string() + "/')"},
      {{"new", file}, "ntrailer: --from is required"},
  };
  for (const Case& c : cases) {
    const CliResult r = run_cli(dir, c.args);
    EXPECT_EQ(r.exit_code, 2) << c.line;
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_EQ(r.err_lines()[0], c.line);
    EXPECT_FALSE(std::filesystem::exists(file));
  }
}

}  // namespace
