// No data lost, and the same input gives the same bytes: two runs of the CLI on the same
// scenario write byte-identical files; an earlier run's files are never replaced without
// --force; no temporary file survives a run.
#include "cli_runner.hpp"

#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace {

using ntrailer::test::CliResult;
using ntrailer::test::read_text;
using ntrailer::test::run_cli;
using ntrailer::test::ScratchDir;
using ntrailer::test::write_text;

std::set<std::string> listing(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.insert(e.path().filename().string());
  return names;
}

// A built-in scenario cut to one second and written to `dir`, for the tests that only need some
// run's files.
std::string short_scenario(const ScratchDir& dir, const std::string& name) {
  std::string text = ntrailer::find_builtin_scenario(name)->yaml;
  const std::string from = "duration: 40.0";
  text.replace(text.find(from), from.size(), "duration: 1.0");
  const auto path = dir / (name + "-1s.yaml");
  write_text(path, text);
  return path.string();
}

class Determinism : public ::testing::TestWithParam<const char*> {};

TEST_P(Determinism, TwoRunsWriteByteIdenticalFiles) {
  ScratchDir dir("det");
  const auto a = dir / "a", b = dir / "b";
  ASSERT_EQ(run_cli(dir, {"simulate", GetParam(), "-o", a.string(), "-q"}).exit_code, 0);
  ASSERT_EQ(run_cli(dir, {"simulate", GetParam(), "-o", b.string(), "-q"}).exit_code, 0);
  for (const char* f : {"trajectory.csv", "summary.json"}) {
    const std::string x = read_text(a / f), y = read_text(b / f);
    ASSERT_GT(x.size(), 100u) << f;
    EXPECT_TRUE(x == y) << f << " differs between two runs of " << GetParam();
  }
  EXPECT_EQ(listing(a), (std::set<std::string>{"summary.json", "trajectory.csv"}));
}

INSTANTIATE_TEST_SUITE_P(PaperScenarios, Determinism, ::testing::Values("e1a", "e4"));

TEST(NoClobber, AnEarlierRunIsKeptWithoutForceAndReplacedWithIt) {
  ScratchDir dir("clobber");
  const auto out = dir / "run";
  const std::string e2a = short_scenario(dir, "e2a"), e1a = short_scenario(dir, "e1a");
  ASSERT_EQ(run_cli(dir, {"simulate", e2a, "-o", out.string(), "-q"}).exit_code, 0);
  const std::string csv = read_text(out / "trajectory.csv");
  write_text(out / "summary.json", "{\"edited\": true}\n");  // the user's own edit

  // Another scenario into the same directory: refused, nothing touched.
  const CliResult r = run_cli(dir, {"simulate", e1a, "-o", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], "ntrailer: " + out.string() +
                                  ": holds the files of an earlier run; pass --force to replace "
                                  "them");
  EXPECT_TRUE(read_text(out / "trajectory.csv") == csv);
  EXPECT_EQ(read_text(out / "summary.json"), "{\"edited\": true}\n");
  EXPECT_EQ(listing(out), (std::set<std::string>{"summary.json", "trajectory.csv"}));

  // With --force both files are replaced, and nothing else is left behind.
  ASSERT_EQ(run_cli(dir, {"simulate", e1a, "-o", out.string(), "-q", "--force"}).exit_code, 0);
  EXPECT_NE(read_text(out / "summary.json").find("\"name\": \"e1a\""), std::string::npos);
  EXPECT_FALSE(read_text(out / "trajectory.csv") == csv);
  EXPECT_EQ(listing(out), (std::set<std::string>{"summary.json", "trajectory.csv"}));
}

TEST(NoClobber, OtherFilesInTheDirectoryAreLeftAlone) {
  ScratchDir dir("other");
  const auto out = dir / "run";
  std::filesystem::create_directories(out);
  write_text(out / "notes.txt", "mine\n");
  ASSERT_EQ(
      run_cli(dir, {"simulate", short_scenario(dir, "e2c"), "-o", out.string(), "-q"}).exit_code,
      0);
  EXPECT_EQ(read_text(out / "notes.txt"), "mine\n");
  EXPECT_EQ(listing(out), (std::set<std::string>{"notes.txt", "summary.json", "trajectory.csv"}));
}

// An output directory that cannot be created is an I/O failure (the README's exit 1), not bad
// input: the scenario is fine.
TEST(NoClobber, AnUnwritableOutputIsOneLineAndExitOne) {
  ScratchDir dir("unwritable");
  write_text(dir / "file", "x");
  const auto out = dir / "file" / "run";  // a directory below a regular file
  const CliResult r =
      run_cli(dir, {"simulate", short_scenario(dir, "e2c"), "-o", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0].rfind("ntrailer: " + out.string() + ": cannot be created: ", 0), 0u)
      << r.err;
  EXPECT_EQ(read_text(dir / "file"), "x");
}

}  // namespace
