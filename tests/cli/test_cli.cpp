// The ntrailer binary as a user runs it: files written, exit codes, the one-line errors and
// nothing left behind by a failed run.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {
namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ntrailer-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string(NTRAILER_CLI) + " " + args + " >" + out.string() + " 2>" +
                            err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }
  fs::path dir_;
};

TEST_F(Cli, SimulateWritesTrajectoryAndSummary) {
  const fs::path out = dir_ / "e2a";
  const Result r = run("simulate e2a -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("e2a: set-point, 3 trailers, backward"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("converged at t = "), std::string::npos) << r.out;
  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,beta_1,beta_2,beta_3,theta_N,x_N,y_N,omega_0,v_0,e_theta,e_x,e_y,", 0),
            0u)
      << header;
  EXPECT_EQ(header.substr(header.size() - 7), ",status");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 4001);  // 40 s at 100 Hz, t = 0 .. 40 inclusive
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["task"], "set_point");
  EXPECT_TRUE(s["converged"].get<bool>());
  EXPECT_LE(s["final_error_norm"].get<double>(), 0.02);
  EXPECT_EQ(s["max_abs_beta"].size(), 3u);
  EXPECT_EQ(s["scenario"]["vehicle"]["trailers"].size(), 3u);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

TEST_F(Cli, BadScenarioExitsTwoWithOneLineAndWritesNothing) {
  const fs::path file = dir_ / "bad.yaml";
  std::string text = slurp(fs::path(NTRAILER_SCENARIO_DIR) / "e2a.yaml");
  const std::string from = "- {length: 0.229, hitch_offset: 0.048}\n    - {length";
  text.replace(text.find(from), from.size(), "- {length: 0.229, hitch_offset: 0}\n    - {length");
  std::ofstream(file) << text;
  const fs::path out = dir_ / "run";
  const Result r = run("simulate " + file.string() + " -o " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "vehicle.trailers[0].hitch_offset: must be non-zero for a non-standard N-trailer "
            "(got 0)\n");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, EarlierRunIsNotClobberedWithoutForce) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(run("simulate e2a -q -o " + out.string()).code, 0);
  const std::string before = slurp(out / "summary.json");
  const Result r = run("simulate e4 -o " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("pass --force to replace them"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "summary.json"), before);
  ASSERT_EQ(run("simulate e4 -q --force -o " + out.string()).code, 0);
  EXPECT_NE(slurp(out / "summary.json"), before);
}

TEST_F(Cli, MissingFileAndUnknownNameAreBadInput) {
  const Result r = run("simulate no-such-file.yaml -o " + (dir_ / "x").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "no-such-file.yaml: cannot be opened\n");
  EXPECT_EQ(run("show e9").code, 2);
  EXPECT_EQ(run("simulate").code, 2);  // usage error
}

// Every numeric option refuses what is not a finite number within its range, with exit 2 and
// one line naming the option, before any file is read: NaN and infinity in their spellings,
// values beyond the range or beyond a double, fractions where a count is asked, non-numbers.
TEST_F(Cli, NumericOptionsRefuseNonFiniteAndOutOfRangeValues) {
  const std::string sweep = "sweep no-such-sweep.yaml -o " + (dir_ / "s").string() + " ";
  struct Case {
    const char* option;
    const char* value;
    const char* rule;
  };
  const Case cases[] = {
      {"--checkpoint", "nan", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "NaN", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "inf", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "-inf", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "1e400", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "0", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "-1", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "1e300", "must be a finite number in (0, 86400]"},
      {"--checkpoint", "ten", "must be a finite number in (0, 86400]"},
      {"--jobs", "nan", "must be a whole number in [0, 1024]"},
      {"--jobs", "-1", "must be a whole number in [0, 1024]"},
      {"--jobs", "1.5", "must be a whole number in [0, 1024]"},
      {"--jobs", "1e300", "must be a whole number in [0, 1024]"},
      {"--jobs", "99999999999999999999", "must be a whole number in [0, 1024]"},
      {"--jobs", "100000", "must be a whole number in [0, 1024]"},
  };
  for (const Case& c : cases) {
    const Result r = run(sweep + c.option + " " + c.value);
    EXPECT_EQ(r.code, 2) << c.option << " " << c.value;
    EXPECT_EQ(r.err,
              "ntrailer: " + std::string(c.option) + ": " + c.rule + " (got '" + c.value + "')\n")
        << c.option << " " << c.value;
    EXPECT_FALSE(fs::exists(dir_ / "s"));
  }
  // The bounds themselves are accepted (the sweep file is then the first thing missing).
  for (const char* ok : {"--checkpoint 86400", "--checkpoint 1e-3", "--jobs 0", "--jobs 1024"}) {
    const Result r = run(sweep + ok);
    EXPECT_EQ(r.code, 2) << ok;
    EXPECT_EQ(r.err, "no-such-sweep.yaml: does not exist\n") << ok;
  }
}

TEST_F(Cli, ScenariosListsThePaperExperiments) {
  const Result r = run("scenarios");
  ASSERT_EQ(r.code, 0);
  for (const char* name : {"e1a", "e1b", "e1c", "e2a", "e2b", "e2c", "e3", "e4"}) {
    EXPECT_NE(r.out.find(std::string(name) + " "), std::string::npos) << name;
    EXPECT_NE(r.out.find(std::string(name) + "-paper "), std::string::npos) << name;
  }
  const Result show = run("show e4");
  EXPECT_EQ(show.out, slurp(fs::path(NTRAILER_SCENARIO_DIR) / "e4.yaml"));
}

TEST_F(Cli, ReproducesTheReferenceRunFromItsFile) {
  // The shared reference scenario files run unchanged through the CLI.
  const fs::path out = dir_ / "ref";
  const Result r = run("simulate " + std::string(NTRAILER_TEST_DATA_DIR) +
                       "/tt-eight-backward-n3.json -q -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["name"], "tt-eight-backward-n3");
  EXPECT_EQ(s["samples"], 7001);
}

}  // namespace
