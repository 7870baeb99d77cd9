// Every command that writes a directory (simulate, sweep, merge, compare, plot, new) goes through
// one writer (io/dir_writer.hpp). Each is run here as a real process of the CLI: two at once into
// one directory, under a file-size limit (the full disk), and killed with SIGKILL at spread-out
// instants; every time, the output holds either its old contents or the complete new ones.
//
// The full disk: a small tmpfs needs mount rights, and an LD_PRELOAD shim would test the shim.
// RLIMIT_FSIZE on the child makes every write past the limit fail with EFBIG (the CLI, like the
// child here, ignores SIGXFSZ), which is the path ENOSPC takes through the writer: a write(2)
// that fails part-way through a staged file.
#include "cli_runner.hpp"

#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ntrailer::test::CliResult;
using ntrailer::test::read_text;
using ntrailer::test::ScratchDir;
using ntrailer::test::write_text;

// What a directory holds: each file's path below it and its bytes ("<dir>" for a folder), the
// files of `volatile_names` (timings) by name only.
using State = std::map<std::string, std::string>;

State state_of(const fs::path& root, const std::set<std::string>& volatile_names = {}) {
  State s;
  std::error_code ec;
  if (fs::is_regular_file(root, ec)) {
    s[""] = read_text(root);
    return s;
  }
  if (!fs::is_directory(root, ec)) return s;
  for (const auto& e : fs::recursive_directory_iterator(root, ec)) {
    const std::string rel = fs::relative(e.path(), root).string();
    if (e.is_directory())
      s[rel] = "<dir>";
    else if (volatile_names.count(e.path().filename().string()))
      s[rel] = "<volatile>";
    else
      s[rel] = read_text(e.path());
  }
  return s;
}

std::string describe(const State& s) {
  std::string t;
  for (const auto& [k, v] : s) t += "  " + k + " (" + std::to_string(v.size()) + " bytes)\n";
  return t.empty() ? "  (nothing)\n" : t;
}

// The hidden entries a writer of `target` stages beside it (.NAME.ntrailer-stage-...) or in it.
std::vector<std::string> debris(const fs::path& target) {
  std::vector<std::string> found;
  std::error_code ec;
  const std::string prefix = "." + target.filename().string() + ".";
  for (const auto& e : fs::directory_iterator(target.parent_path(), ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) found.push_back(e.path().string());
  for (const auto& e : fs::recursive_directory_iterator(target, ec))
    if (e.path().filename().string().rfind(".", 0) == 0) found.push_back(e.path().string());
  return found;
}

// A child process of the CLI in its own process group, stdout and stderr in files of `scratch`.
struct Child {
  pid_t pid{-1};
  fs::path out, err;
};

Child start(const fs::path& scratch, const std::string& tag, const std::vector<std::string>& args,
            long file_size_limit = -1) {
  Child c;
  c.out = scratch / (".out-" + tag);
  c.err = scratch / (".err-" + tag);
  c.pid = fork();
  if (c.pid == 0) {
    setpgid(0, 0);
    const int o = open(c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0 || dup2(o, 1) < 0 || dup2(e, 2) < 0) _exit(126);
    if (file_size_limit >= 0) {
      signal(SIGXFSZ, SIG_IGN);  // inherited across exec: writes fail with EFBIG instead
      const rlimit lim{rlim_t(file_size_limit), rlim_t(file_size_limit)};
      setrlimit(RLIMIT_FSIZE, &lim);
    }
    std::vector<char*> argv{const_cast<char*>(NTRAILER_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(NTRAILER_CLI, argv.data());
    _exit(127);
  }
  setpgid(c.pid, c.pid);
  return c;
}

CliResult finish(const Child& c) {
  int status = 0;
  while (waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
  }
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(c.out);
  r.err = read_text(c.err);
  return r;
}

CliResult run(const fs::path& scratch, const std::vector<std::string>& args,
              long file_size_limit = -1) {
  return finish(start(scratch, "run", args, file_size_limit));
}

// A built-in scenario's text cut to `seconds` and renamed.
std::string short_text(const std::string& builtin, const std::string& name, double seconds) {
  std::string text = ntrailer::find_builtin_scenario(builtin)->yaml;
  const std::string from = "duration: 40.0";
  const std::size_t at = text.find(from);
  if (at != std::string::npos)
    text.replace(at, from.size(), "duration: " + std::to_string(seconds));
  const std::size_t n = text.find("\nname:");
  if (n != std::string::npos) text.replace(n + 1, text.find('\n', n + 1) - n - 1, "name: " + name);
  return text;
}

// One command under test: how to write the old contents and the new ones into `out`, and the
// names of the files whose bytes vary from run to run (timings).
struct Case {
  std::string name;
  std::function<std::vector<std::string>(const fs::path&out)> old_args, new_args;
  std::set<std::string> volatile_names;
  // Prepares what both need (scenario files, shards) in the scratch folder.
  std::function<void(const fs::path& scratch)> setup = [](const fs::path&) {};
  // Writes the old contents when the old command alone cannot (plot: a run first).
  std::function<void(const fs::path& scratch, const fs::path& out)> before = [](const fs::path&,
                                                                                const fs::path&) {};
  int race_rounds = 4;    // two writers at once, this many times
  int kill_instants = 8;  // SIGKILL at this many instants of the run
};

const char* const kSweepA = R"(
name: alpha
base: SCN
grid:
  - path: controller.eta
    values: [0.6, 0.8, 1.0]
)";

const char* const kSweepB = R"(
name: beta
base: SCN
draws: 2
seed: 4
grid:
  - path: controller.eta
    values: [0.7, 0.9]
random:
  - {path: initial.theta, uniform: [-0.3, 0.3]}
)";

std::string with_base(const char* sweep, const fs::path& base) {
  std::string s = sweep;
  s.replace(s.find("SCN"), 3, base.string());
  return s;
}

std::vector<Case> cases(const fs::path& scratch) {
  const std::string a = (scratch / "a.yaml").string(), b = (scratch / "b.yaml").string();
  const auto scenarios = [=](const fs::path& d) {
    write_text(d / "a.yaml", short_text("e1a", "alpha", 1.0));
    write_text(d / "b.yaml", short_text("e2c", "beta", 1.5));
    write_text(d / "sa.yaml", with_base(kSweepA, d / "a.yaml"));
    write_text(d / "sb.yaml", with_base(kSweepB, d / "b.yaml"));
  };
  std::vector<Case> c;
  c.push_back({"simulate",
               [=](const fs::path& o) {
                 return std::vector<std::string>{"simulate", a, "-o", o.string(), "-q", "-f"};
               },
               [=](const fs::path& o) {
                 return std::vector<std::string>{"simulate", b, "-o", o.string(), "-q", "-f"};
               },
               {},
               scenarios});
  const std::string sa = (scratch / "sa.yaml").string(), sb = (scratch / "sb.yaml").string();
  c.push_back(
      {"sweep",
       [=](const fs::path& o) {
         return std::vector<std::string>{"sweep", sa, "-o", o.string(), "-q", "-f", "-j", "1"};
       },
       [=](const fs::path& o) {
         return std::vector<std::string>{"sweep", sb, "-o", o.string(), "-q", "-f", "-j", "1"};
       },
       {"timing.json"},
       scenarios});
  const auto shard = [](const fs::path& d, const std::string& file, const std::string& tag) {
    for (int k = 0; k < 2; ++k) {
      const CliResult r =
          run(d, {"sweep", (d / file).string(), "-o", (d / (tag + std::to_string(k))).string(),
                  "-q", "--shard", std::to_string(k) + "/2", "-j", "1"});
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  };
  c.push_back(
      {"merge",
       [=](const fs::path& o) {
         return std::vector<std::string>{
             "merge", (scratch / "A0").string(), (scratch / "A1").string(), "-o", o.string(), "-q",
             "-f"};
       },
       [=](const fs::path& o) {
         return std::vector<std::string>{
             "merge", (scratch / "B0").string(), (scratch / "B1").string(), "-o", o.string(), "-q",
             "-f"};
       },
       {"timing.json"},
       [=](const fs::path& d) {
         scenarios(d);
         shard(d, "sa.yaml", "A");
         shard(d, "sb.yaml", "B");
       }});
  c.push_back({"compare",
               [=](const fs::path& o) {
                 return std::vector<std::string>{"compare",       a,         "-o", o.string(),
                                                 "--controllers", "vfo,lqr", "-q", "--force"};
               },
               [=](const fs::path& o) {
                 return std::vector<std::string>{
                     "compare",          a,    b,        "-o", o.string(), "--controllers",
                     "vfo,pure_pursuit", "-q", "--force"};
               },
               {"timing.json", "timing.md", "comparison.md", "comparison.csv"},
               scenarios});
  // Figures take seconds each: the old contents are the animation alone, the new ones add PNG
  // figures at a low resolution, and the rounds are fewer.
  c.push_back({"plot",
               [=](const fs::path& o) {
                 return std::vector<std::string>{"plot", o.string(), "--no-figures", "-q"};
               },
               [=](const fs::path& o) {
                 return std::vector<std::string>{"plot",           o.string(), "--format", "png",
                                                 "--no-animation", "--dpi",    "40",       "-q"};
               },
               {},
               scenarios,
               [=](const fs::path& d, const fs::path& o) {
                 const CliResult r = run(d, {"simulate", a, "-o", o.string(), "-q"});
                 ASSERT_EQ(r.exit_code, 0) << r.err;
               },
               2,
               4});
  c.push_back({"new",
               [=](const fs::path& o) {
                 return std::vector<std::string>{"new", o.string(), "--from", "e2a", "--force"};
               },
               [=](const fs::path& o) {
                 return std::vector<std::string>{"new", o.string(), "--from", "e4", "--force"};
               },
               {}});
  return c;
}

class Writers : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    for (Case& c : cases(scratch_.path()))
      if (c.name == GetParam()) case_ = c;
    ASSERT_EQ(case_.name, GetParam());
    case_.setup(scratch_.path());
    // The two complete states, each written alone into a fresh place.
    old_ = reference("ref-old", false);
    new_ = reference("ref-new", true);
    ASSERT_FALSE(old_.empty());
    ASSERT_NE(old_, new_);
  }

  // Where a round writes; `new` writes one file, of the same name everywhere (its stem names the
  // scenario), each in a folder of its own.
  fs::path target(const std::string& tag) const {
    if (case_.name != "new") return scratch_ / tag;
    fs::create_directories(scratch_ / tag);
    return scratch_ / tag / "scenario.yaml";
  }

  // The state after the old command (and, with `then_new`, the new one after it).
  State reference(const std::string& tag, bool then_new) {
    const fs::path o = target(tag);
    case_.before(scratch_.path(), o);
    CliResult r = run(scratch_.path(), case_.old_args(o));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (then_new) {
      r = run(scratch_.path(), case_.new_args(o));
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    EXPECT_EQ(debris(o), std::vector<std::string>{});
    return state_of(o, case_.volatile_names);
  }

  // The old contents, or the new command's complete result over them.
  bool complete(const State& s) const { return s == old_ || s == new_; }

  ScratchDir scratch_{"writers"};
  Case case_;
  State old_, new_;
};

// Two writers started together into a directory holding the old contents: both finish, and the
// directory holds one writer's complete result (for plot, whose writers add figures, the two
// results together), never a mixture. Repeated, since the interleaving differs from run to run.
TEST_P(Writers, TwoConcurrentWritersNeverMixTheirFiles) {
  for (int round = 0; round < case_.race_rounds; ++round) {
    const fs::path o = target("race" + std::to_string(round));
    case_.before(scratch_.path(), o);
    const Child x = start(scratch_.path(), "x", case_.old_args(o));
    const Child y = start(scratch_.path(), "y", case_.new_args(o));
    const CliResult rx = finish(x), ry = finish(y);
    EXPECT_EQ(rx.exit_code, 0) << rx.err;
    EXPECT_EQ(ry.exit_code, 0) << ry.err;
    const State s = state_of(o, case_.volatile_names);
    // One writer after the other gives the new command's result over the old one's, or the old
    // one's alone (every command but plot replaces what the other wrote; plot adds to it).
    if (case_.name == "plot")
      EXPECT_EQ(s, new_) << "round " << round << ": both plots' figures expected\n" << describe(s);
    else
      EXPECT_TRUE(complete(s)) << "round " << round << ": the results of two writers are mixed:\n"
                               << describe(s);
    EXPECT_EQ(debris(o), std::vector<std::string>{}) << "round " << round;
  }
}

// The new command under a file-size limit: it fails (exit 1, one line) and the old contents stay
// as they were, with nothing staged left behind.
TEST_P(Writers, AFullDiskLeavesTheOldContents) {
  const fs::path o = target("full");
  case_.before(scratch_.path(), o);
  ASSERT_EQ(run(scratch_.path(), case_.old_args(o)).exit_code, 0);
  ASSERT_EQ(state_of(o, case_.volatile_names), old_);
  const CliResult r = run(scratch_.path(), case_.new_args(o), 512);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_EQ(state_of(o, case_.volatile_names), old_);
  EXPECT_EQ(debris(o), std::vector<std::string>{});
}

// The new command killed (SIGKILL, its whole process group) at instants spread over its run
// time: the output holds the old contents or the complete new ones; a later writer removes what
// the killed one staged and completes.
TEST_P(Writers, AKilledWriterLeavesOldOrNewContents) {
  // How long the new command takes here.
  const fs::path timed = target("timed");
  case_.before(scratch_.path(), timed);
  ASSERT_EQ(run(scratch_.path(), case_.old_args(timed)).exit_code, 0);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run(scratch_.path(), case_.new_args(timed)).exit_code, 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int instants = case_.kill_instants;
  int old_seen = 0, new_seen = 0;
  for (int k = 0; k < instants; ++k) {
    const fs::path o = target("kill" + std::to_string(k));
    case_.before(scratch_.path(), o);
    ASSERT_EQ(run(scratch_.path(), case_.old_args(o)).exit_code, 0);
    const Child c = start(scratch_.path(), "k", case_.new_args(o));
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds * (k + 0.5) / instants));
    kill(-c.pid, SIGKILL);
    finish(c);
    const State s = state_of(o, case_.volatile_names);
    ASSERT_TRUE(complete(s)) << "killed at " << (k + 0.5) / instants
                             << " of the run: neither the old nor the new contents:\n"
                             << describe(s);
    old_seen += s == old_;
    new_seen += s == new_;
    // The next writer cleans up after the killed one.
    ASSERT_EQ(run(scratch_.path(), case_.new_args(o)).exit_code, 0);
    EXPECT_EQ(state_of(o, case_.volatile_names), new_);
    EXPECT_EQ(debris(o), std::vector<std::string>{});
  }
  EXPECT_EQ(old_seen + new_seen, instants);
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, Writers,
                         ::testing::Values("simulate", "sweep", "merge", "compare", "plot", "new"),
                         [](const auto& info) { return info.param; });

// `merge -o S0 S0 S1 --force`: refused before anything is touched, the shard kept as it was.
TEST(WriterRules, AMergeIntoOneOfItsShardsIsRefused) {
  ScratchDir d("merge-self");
  write_text(d / "a.yaml", short_text("e1a", "alpha", 1.0));
  write_text(d / "s.yaml", with_base(kSweepA, d / "a.yaml"));
  for (int k = 0; k < 2; ++k)
    ASSERT_EQ(run(d.path(),
                  {"sweep", (d / "s.yaml").string(), "-o", (d / ("S" + std::to_string(k))).string(),
                   "-q", "--shard", std::to_string(k) + "/2"})
                  .exit_code,
              0);
  const State before = state_of(d / "S0");
  for (const fs::path& out : {d / "S0", d / "S0" / "merged", d.path()}) {
    const CliResult r = run(d.path(), {"merge", (d / "S0").string(), (d / "S1").string(), "-o",
                                       out.string(), "--force"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err, "ntrailer: " + out.string() + ": is the shard " + (d / "S0").string() +
                         " (or holds it, or lies inside it), which this command reads; write "
                         "into another directory\n");
    EXPECT_EQ(state_of(d / "S0"), before);
    EXPECT_FALSE(fs::exists(d / "S0" / "merged"));
  }
}

// Scenarios named "a/b" and "a_b" get two run folders, each holding its own scenario's run.
TEST(WriterRules, CompareFoldersOfCollidingNamesStayApart) {
  ScratchDir d("compare-names");
  write_text(d / "x.yaml", short_text("e1a", "\"a/b\"", 1.0));
  write_text(d / "y.yaml", short_text("e2c", "a_b", 1.0));
  const fs::path o = d / "cmp";
  const CliResult r =
      run(d.path(), {"compare", (d / "x.yaml").string(), (d / "y.yaml").string(), "-o", o.string(),
                     "--controllers", "vfo", "--no-figures", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string slash = read_text(o / "runs" / "a_b-0" / "vfo" / "summary.json");
  const std::string underscore = read_text(o / "runs" / "a_b" / "vfo" / "summary.json");
  EXPECT_NE(slash.find("\"name\": \"a/b (vfo)\""), std::string::npos) << slash.substr(0, 200);
  EXPECT_NE(underscore.find("\"name\": \"a_b (vfo)\""), std::string::npos)
      << underscore.substr(0, 200);
}

// `new FILE --force` replaces only a regular file: a character device, a FIFO, a directory and a
// symbolic link are refused (exit 2, one line) and left as they were.
TEST(WriterRules, NewReplacesOnlyARegularFile) {
  ScratchDir d("new-kinds");
  const fs::path fifo = d / "fifo.yaml", folder = d / "folder.yaml", link = d / "link.yaml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  fs::create_directory(folder);
  write_text(d / "target", "mine\n");
  fs::create_symlink(d / "target", link);
  const std::vector<std::pair<fs::path, std::string>> refused{{"/dev/null", "a character device"},
                                                              {fifo, "a FIFO"},
                                                              {folder, "a directory"},
                                                              {link, "a symbolic link"}};
  for (const auto& [path, kind] : refused) {
    const CliResult r = run(d.path(), {"new", path.string(), "--from", "e2a", "--force"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err, "ntrailer: " + path.string() + ": is " + kind +
                         "; only a regular file is replaced\n");
  }
  struct stat st {};
  ASSERT_EQ(lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_TRUE(fs::is_directory(folder));
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_text(d / "target"), "mine\n");
  const CliResult ok = run(d.path(), {"new", (d / "target").string(), "--from", "e2a", "--force"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
