// No data lost, and the same input gives the same bytes: two runs of the CLI on the same
// scenario write byte-identical files; an earlier run's files are never replaced without
// --force; concurrent writers into one directory never mix their files; a write error (a
// file-size limit, a directory that cannot be written) is exit 1 with one line and leaves no
// temporary file; no temporary file survives a run.
#include "cli_runner.hpp"

#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <pwd.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <set>
#include <string>
#include <thread>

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

// What a directory holds after one run: its three files and nothing else (the lock is taken on
// the directory itself, so no lock file is left in it).
const std::set<std::string> kRunFiles{"scenario.yaml", "summary.json", "trajectory.csv"};

// A built-in scenario's text cut to one second.
std::string short_text(const std::string& name) {
  std::string text = ntrailer::find_builtin_scenario(name)->yaml;
  const std::string from = "duration: 40.0";
  text.replace(text.find(from), from.size(), "duration: 1.0");
  return text;
}

// A built-in scenario cut to one second and written to `dir`, for the tests that only need some
// run's files.
std::string short_scenario(const ScratchDir& dir, const std::string& name) {
  const auto path = dir / (name + "-1s.yaml");
  write_text(path, short_text(name));
  return path.string();
}

// Names of the temporary files (".NAME.partial-...") below `dir`.
std::vector<std::string> partial_files(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    if (e.path().filename().string().find(".partial") != std::string::npos)
      found.push_back(e.path().string());
  return found;
}

// Runs the CLI in a child process with `setup` applied first (a resource limit, another user):
// stdout and stderr go to files in `scratch`.
template <typename Setup>
CliResult run_cli_with(const ScratchDir& scratch, const std::vector<std::string>& args,
                       Setup setup) {
  const auto out = scratch / ".stdout", err = scratch / ".stderr";
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0 || dup2(o, 1) < 0 || dup2(e, 2) < 0) _exit(126);
    setup();
    std::vector<char*> argv{const_cast<char*>(NTRAILER_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(NTRAILER_CLI, argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

class Determinism : public ::testing::TestWithParam<const char*> {};

TEST_P(Determinism, TwoRunsWriteByteIdenticalFiles) {
  ScratchDir dir("det");
  const auto a = dir / "a", b = dir / "b";
  ASSERT_EQ(run_cli(dir, {"simulate", GetParam(), "-o", a.string(), "-q"}).exit_code, 0);
  ASSERT_EQ(run_cli(dir, {"simulate", GetParam(), "-o", b.string(), "-q"}).exit_code, 0);
  for (const char* f : {"trajectory.csv", "scenario.yaml", "summary.json"}) {
    const std::string x = read_text(a / f), y = read_text(b / f);
    ASSERT_GT(x.size(), 5u) << f;
    EXPECT_TRUE(x == y) << f << " differs between two runs of " << GetParam();
  }
  EXPECT_EQ(listing(a), kRunFiles);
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
  EXPECT_EQ(listing(out), kRunFiles);

  // Any one of the three files marks an earlier run.
  for (const char* f : {"trajectory.csv", "summary.json", "scenario.yaml"}) {
    ScratchDir one("clobber-one");
    std::filesystem::create_directories(one / "run");
    write_text(one / "run" / f, "mine\n");
    const CliResult q = run_cli(one, {"simulate", e1a, "-o", (one / "run").string(), "-q"});
    EXPECT_EQ(q.exit_code, 2) << f;
    EXPECT_EQ(listing(one / "run"), (std::set<std::string>{f})) << f;
  }

  // With --force all three are replaced, and nothing else is left behind.
  ASSERT_EQ(run_cli(dir, {"simulate", e1a, "-o", out.string(), "-q", "--force"}).exit_code, 0);
  EXPECT_NE(read_text(out / "summary.json").find("\"name\": \"e1a\""), std::string::npos);
  EXPECT_FALSE(read_text(out / "trajectory.csv") == csv);
  EXPECT_EQ(read_text(out / "scenario.yaml"),
            ntrailer::scenario_to_yaml(ntrailer::load_scenario_file(e1a)));
  EXPECT_EQ(listing(out), kRunFiles);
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
  std::set<std::string> expected = kRunFiles;
  expected.insert("notes.txt");
  EXPECT_EQ(listing(out), expected);
}

// An output that cannot be created is an I/O failure: exit 1 (README: 2 is for bad input only).
TEST(WriteErrors, AnOutputBelowOrAtARegularFileIsOneLineAndExitOne) {
  ScratchDir dir("unwritable");
  write_text(dir / "file", "x");
  const std::string scenario = short_scenario(dir, "e2c");
  for (const auto& out : {dir / "file" / "run", dir / "file"}) {
    const CliResult r = run_cli(dir, {"simulate", scenario, "-o", out.string(), "-q"});
    EXPECT_EQ(r.exit_code, 1) << out;
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_EQ(r.err_lines()[0].rfind("ntrailer: " + out.string() + ": cannot be created: ", 0), 0u)
        << r.err;
    EXPECT_EQ(read_text(dir / "file"), "x");
  }
}

// A file-size limit (ulimit -f) ends write(2) with EFBIG, not the process with SIGXFSZ: exit 1,
// one line naming the file, no temporary file left and no directory made for nothing.
TEST(WriteErrors, AFileSizeLimitIsAWriteErrorNotASignal) {
  ScratchDir dir("fsize");
  const std::string scenario = short_scenario(dir, "e1a");
  const auto out = dir / "run";
  const CliResult r = run_cli_with(dir, {"simulate", scenario, "-o", out.string(), "-q"}, [] {
    const rlimit limit{4096, 4096};  // bytes: enough for the messages, not for the trajectory
    setrlimit(RLIMIT_FSIZE, &limit);
  });
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0], "ntrailer: " + (out / "trajectory.csv").string() +
                                  ": cannot be written: File too large");
  EXPECT_TRUE(partial_files(dir.path()).empty());
  EXPECT_FALSE(std::filesystem::exists(out));

  // Into a directory holding an earlier run (--force): that run is kept as it was.
  ASSERT_EQ(run_cli(dir, {"simulate", scenario, "-o", out.string(), "-q"}).exit_code, 0);
  const std::string summary = read_text(out / "summary.json");
  const CliResult f = run_cli_with(
      dir, {"simulate", short_scenario(dir, "e2c"), "-o", out.string(), "-q", "-f"}, [] {
        const rlimit limit{4096, 4096};
        setrlimit(RLIMIT_FSIZE, &limit);
      });
  EXPECT_EQ(f.exit_code, 1) << f.err;
  EXPECT_EQ(f.err_lines().size(), 1u) << f.err;
  EXPECT_EQ(read_text(out / "summary.json"), summary);
  EXPECT_EQ(listing(out), kRunFiles);
}

// Permission denied on the output directory: exit 1 and one line. Run as another user when the
// test runs as root (root writes anywhere).
TEST(WriteErrors, PermissionDeniedIsExitOne) {
  ScratchDir dir("perm");
  const std::string scenario = short_scenario(dir, "e2c");
  chmod(dir.path().c_str(), 0755);
  chmod(scenario.c_str(), 0644);
  const auto locked = dir / "locked";
  std::filesystem::create_directories(locked);
  chmod(locked.c_str(), 0555);
  const passwd* nobody = getpwnam("nobody");
  if (geteuid() == 0 && !nobody) GTEST_SKIP() << "running as root and no user 'nobody'";
  const uid_t uid = geteuid() == 0 ? nobody->pw_uid : geteuid();
  const gid_t gid = geteuid() == 0 ? nobody->pw_gid : getegid();
  const auto as_user = [uid, gid] {
    if (getuid() == 0 && (setgid(gid) != 0 || setuid(uid) != 0)) _exit(125);
  };
  // Another user reaches the CLI only when no parent of the build tree is closed to others.
  if (geteuid() == 0 && run_cli_with(dir, {"--version"}, as_user).exit_code != 0)
    GTEST_SKIP() << "user 'nobody' cannot run the CLI here (a parent folder is closed to others)";
  for (const auto& out : {locked / "run", locked}) {
    const CliResult r =
        run_cli_with(dir, {"simulate", scenario, "-o", out.string(), "-q"}, as_user);
    EXPECT_EQ(r.exit_code, 1) << out << ": " << r.err;
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find("Permission denied"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(std::filesystem::is_empty(locked));
  chmod(locked.c_str(), 0755);
}

// Two writers with --force into one directory, started together many times: whatever order
// they commit in, the directory holds one run's three files, never a mixture.
TEST(Commit, ConcurrentForcedWritersNeverMixTheirFiles) {
  ScratchDir dir("race");
  const ntrailer::Scenario a = ntrailer::parse_scenario(short_text("e1a"), "a", "alpha");
  const ntrailer::Scenario b = ntrailer::parse_scenario(short_text("e2c"), "b", "beta");
  const ntrailer::RunResult ra = ntrailer::run_scenario(a), rb = ntrailer::run_scenario(b);
  const std::string csv_a = ntrailer::trajectory_csv(ra.trajectory);
  const std::string csv_b = ntrailer::trajectory_csv(rb.trajectory);
  const std::string json_a = ntrailer::summary_json(a, ra.summary);
  const std::string json_b = ntrailer::summary_json(b, rb.summary);
  ASSERT_NE(csv_a, csv_b);
  const auto out = (dir / "run").string();
  constexpr int kRounds = 60;
  int seen_a = 0, seen_b = 0;
  for (int round = 0; round < kRounds; ++round) {
    std::atomic<int> ready{0};
    const auto writer = [&](const ntrailer::Scenario& sc, const ntrailer::RunResult& r) {
      ++ready;
      while (ready.load() < 2) {
      }
      ntrailer::write_run(out, sc, r, true);
    };
    std::thread ta(writer, std::cref(a), std::cref(ra)), tb(writer, std::cref(b), std::cref(rb));
    ta.join();
    tb.join();
    const std::string csv = read_text(dir / "run" / "trajectory.csv");
    const std::string json = read_text(dir / "run" / "summary.json");
    const std::string yaml = read_text(dir / "run" / "scenario.yaml");
    const bool is_a = csv == csv_a && json == json_a && yaml == ntrailer::scenario_to_yaml(a);
    const bool is_b = csv == csv_b && json == json_b && yaml == ntrailer::scenario_to_yaml(b);
    ASSERT_TRUE(is_a || is_b) << "round " << round << ": the files of two runs are mixed";
    seen_a += is_a;
    seen_b += is_b;
    ASSERT_EQ(listing(dir / "run"), kRunFiles) << "round " << round;
  }
  EXPECT_EQ(seen_a + seen_b, kRounds);
}

// Without --force, of two writers racing into a new directory exactly one wins; the other is
// refused as an earlier run and takes nothing of the winner's away.
TEST(Commit, ConcurrentNewWritersLeaveExactlyOneRun) {
  ScratchDir dir("race-new");
  const ntrailer::Scenario a = ntrailer::parse_scenario(short_text("e1a"), "a", "alpha");
  const ntrailer::Scenario b = ntrailer::parse_scenario(short_text("e2c"), "b", "beta");
  const ntrailer::RunResult ra = ntrailer::run_scenario(a), rb = ntrailer::run_scenario(b);
  for (int round = 0; round < 30; ++round) {
    const auto out = (dir / ("run" + std::to_string(round))).string();
    std::atomic<int> ready{0}, refused{0};
    const auto writer = [&](const ntrailer::Scenario& sc, const ntrailer::RunResult& r) {
      ++ready;
      while (ready.load() < 2) {
      }
      try {
        ntrailer::write_run(out, sc, r, false);
      } catch (const ntrailer::OutputError& e) {
        EXPECT_EQ(e.kind(), ntrailer::ErrorKind::refused) << e.what();
        ++refused;
      }
    };
    std::thread ta(writer, std::cref(a), std::cref(ra)), tb(writer, std::cref(b), std::cref(rb));
    ta.join();
    tb.join();
    EXPECT_EQ(refused.load(), 1) << "round " << round;
    const std::string csv = read_text(std::filesystem::path(out) / "trajectory.csv");
    const std::string json = read_text(std::filesystem::path(out) / "summary.json");
    const bool is_a = csv == ntrailer::trajectory_csv(ra.trajectory) &&
                      json == ntrailer::summary_json(a, ra.summary);
    const bool is_b = csv == ntrailer::trajectory_csv(rb.trajectory) &&
                      json == ntrailer::summary_json(b, rb.summary);
    ASSERT_TRUE(is_a || is_b) << "round " << round;
    ASSERT_EQ(listing(out), kRunFiles) << "round " << round;
  }
}

}  // namespace

// `ntrailer simulate DIR/scenario.yaml -o DIR2` reproduces DIR's trajectory.csv byte for byte, for
// a built-in and for a scenario that reads a data file (written inline, so DIR2 needs no file).
TEST(SelfDescribing, SimulatingTheSavedScenarioReproducesTheTrajectory) {
  ScratchDir dir("self");
  const std::string recorded = std::string(NTRAILER_SCENARIO_DIR) + "/recorded-trajectory.yaml";
  for (const std::string& scenario : {std::string("e2a"), recorded}) {
    const auto a = dir / "a", b = dir / "b";
    std::filesystem::remove_all(a);
    std::filesystem::remove_all(b);
    ASSERT_EQ(run_cli(dir, {"simulate", scenario, "-o", a.string(), "-q"}).exit_code, 0);
    const CliResult r =
        run_cli(dir, {"simulate", (a / "scenario.yaml").string(), "-o", b.string(), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(read_text(b / "trajectory.csv"), read_text(a / "trajectory.csv")) << scenario;
    EXPECT_EQ(read_text(b / "scenario.yaml"), read_text(a / "scenario.yaml")) << scenario;
  }
}
