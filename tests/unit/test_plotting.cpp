// The library side of `ntrailer plot`: the renderer's command line, the run directory check and
// the spawn (no shell: an argument with a space arrives whole; the exit status comes back).
#include <ntrailer/io/plotting.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using ntrailer::PlotOptions;
using ntrailer::Plotter;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

fs::path test_root() {
  return fs::temp_directory_path() / ("ntrailer-plotting-" + std::to_string(getpid()));
}

// Removes this process's scratch directories at exit.
struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    fs::remove_all(test_root(), ec);
  }
} scratch_cleanup;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = test_root() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void touch(const fs::path& p, const std::string& text = "") {
  std::ofstream(p) << text;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(PlotCommand, DefaultsToPngAndSvgWithTheAnimation) {
  const Plotter p{"/usr/bin/python3", "/opt/x"};
  EXPECT_THAT(
      ntrailer::plot_command(p, "out/e4", PlotOptions{}),
      ElementsAre("/usr/bin/python3", "-m", "ntrailer.plot", "out/e4", "--format", "png,svg"));
}

TEST(PlotCommand, PassesFormatsAndFlags) {
  PlotOptions o;
  o.formats = {"pdf"};
  o.animation = false;
  o.quiet = true;
  EXPECT_THAT(ntrailer::plot_command({"py", "d"}, "r", o),
              ElementsAre("py", "-m", "ntrailer.plot", "r", "--format", "pdf", "--no-animation",
                          "--quiet"));
}

TEST(PlotCommand, PassesTheRenderersOptionsAndSeveralRuns) {
  PlotOptions o;
  o.formats = {"png"};
  o.output = "figs";
  o.snapshots = 3;
  o.dpi = 72.5;
  // An overlay writes no animation: the renderer is not asked to skip what it never writes.
  o.animation = false;
  EXPECT_THAT(ntrailer::plot_command({"py", "d"}, std::vector<std::string>{"a", "b", "c"}, o),
              ElementsAre("py", "-m", "ntrailer.plot", "a", "b", "c", "--format", "png", "--output",
                          "figs", "--snapshots", "3", "--dpi", "72.5"));
  o.figures = false;
  o.animation = true;
  EXPECT_THAT(ntrailer::plot_command({"py", "d"}, "r", o),
              ElementsAre("py", "-m", "ntrailer.plot", "r", "--format", "png", "--output", "figs",
                          "--snapshots", "3", "--dpi", "72.5", "--no-figures"));
}

TEST(PlotCommand, RefusesAnOverlayWithoutOutputAndOptionsOutOfRange) {
  const auto message = [](const PlotOptions& o, std::vector<std::string> dirs) {
    try {
      ntrailer::plot_command({"py", "d"}, dirs, o);
    } catch (const ntrailer::Error& e) {
      return std::string(ntrailer::to_string(e.kind())) + ": " + e.what();
    }
    return std::string("no exception");
  };
  PlotOptions o;
  EXPECT_EQ(message(o, {"a", "b"}),
            "refused: -o/--output: required with more than one run directory (the overlay's "
            "figures go there)");
  o.output = "f";
  o.figures = false;
  EXPECT_EQ(message(o, {"a", "b"}),
            "refused: --no-figures: an overlay is figures only (no animation)");
  o.animation = false;
  EXPECT_EQ(message(o, {"a"}), "refused: --no-figures and --no-animation: nothing left to render");
  o = PlotOptions{};
  o.dpi = 1e4;
  EXPECT_EQ(message(o, {"a"}),
            "invalid_input: --dpi: must be a finite number in [10, 1200] (got 10000)");
  o = PlotOptions{};
  o.snapshots = -1;
  EXPECT_EQ(message(o, {"a"}),
            "invalid_input: --snapshots: must be a whole number in [0, 100] (got -1)");
  EXPECT_EQ(message(PlotOptions{}, {}), "invalid_input: run_dir: at least one is needed");
}

TEST(PlotCommand, RejectsUnknownAndEmptyFormats) {
  PlotOptions o;
  o.formats = {"png", "gif"};
  try {
    ntrailer::plot_command({"py", "d"}, "r", o);
    FAIL() << "no exception";
  } catch (const ntrailer::Error& e) {
    EXPECT_STREQ(e.what(), "format 'gif': must be one of png, svg, pdf");
    EXPECT_EQ(e.kind(), ntrailer::ErrorKind::invalid_input);
  }
  o.formats.clear();
  EXPECT_THROW(ntrailer::plot_command({"py", "d"}, "r", o), ntrailer::Error);
}

TEST(CheckRunDir, NamesTheMissingFile) {
  const fs::path d = fresh_dir("check");
  try {
    ntrailer::check_run_dir((d / "nowhere").string());
    FAIL() << "no exception";
  } catch (const ntrailer::RunDirError& e) {
    EXPECT_EQ(std::string(e.what()),
              (d / "nowhere").string() + ": not a run directory (no such directory)");
  }
  touch(d / "summary.json", "{}");
  try {
    ntrailer::check_run_dir(d.string());
    FAIL() << "no exception";
  } catch (const ntrailer::RunDirError& e) {
    EXPECT_EQ(std::string(e.what()),
              (d / "trajectory.csv").string() +
                  ": missing (run `ntrailer simulate SCENARIO -o DIR` first)");
  }
  touch(d / "trajectory.csv", "t,status\n");
  EXPECT_NO_THROW(ntrailer::check_run_dir(d.string()));
}

TEST(RenderRun, SpawnsWithoutAShellAndReturnsTheExitStatus) {
  // A stand-in interpreter: records its arguments and PYTHONPATH, exits 3.
  const fs::path d = fresh_dir("spawn");
  const fs::path fake = d / "python";
  touch(fake,
        "#!/bin/sh\nprintf '%s\\n' \"$@\" > \"$3/args.txt\"\n"
        "printf '%s' \"$PYTHONPATH\" > \"$3/path.txt\"\nexit 3\n");
  fs::permissions(fake, fs::perms::owner_all);
  const fs::path run = d / "a run; $(echo no)";
  fs::create_directories(run);
  touch(run / "trajectory.csv");
  touch(run / "summary.json");
  setenv("PYTHONPATH", "/elsewhere", 1);
  const int rc = ntrailer::render_run(run.string(), PlotOptions{}, {fake.string(), "/pkg"});
  unsetenv("PYTHONPATH");
  EXPECT_EQ(rc, 3);
  // The figures go to the staging folder of the run directory's writer (beside it, named after
  // it), committed only when the renderer succeeds; the renderer names the run directory.
  const std::string args = read(run / "args.txt");
  const std::string staged = (d / ".a run; $(echo no).ntrailer-stage-").string();
  EXPECT_EQ(
      args.rfind("-m\nntrailer.plot\n" + run.string() + "\n--format\npng,svg\n--output\n" + staged,
                 0),
      0u)
      << args;
  EXPECT_EQ(args.substr(args.find("\n--shown-output\n")),
            "\n--shown-output\n" + run.string() + "\n");
  for (const auto& e : fs::directory_iterator(d))  // the failed render's staging folder is gone
    EXPECT_EQ(e.path().string().rfind(staged, 0), std::string::npos) << e.path();
  EXPECT_EQ(read(run / "path.txt"), "/pkg:/elsewhere");
}

TEST(RenderRun, ChecksTheRunDirectoryBeforeSpawning) {
  const fs::path d = fresh_dir("nospawn");
  EXPECT_THROW(ntrailer::render_run(d.string(), PlotOptions{}, {"/nonexistent/python", "/pkg"}),
               ntrailer::RunDirError);
}

TEST(RenderRun, ReportsAnInterpreterThatCannotStart) {
  const fs::path d = fresh_dir("noexe");
  touch(d / "trajectory.csv");
  touch(d / "summary.json");
  try {
    ntrailer::render_run(d.string(), PlotOptions{}, {"/nonexistent/python", "/pkg"});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot start /nonexistent/python: No such file or directory");
  }
}

TEST(DefaultPlotter, FindsThePackageOfTheSourceTree) {
  unsetenv("NTRAILER_PYTHON");
  const Plotter p = ntrailer::default_plotter();
  EXPECT_THAT(p.python, StartsWith("/"));
  EXPECT_TRUE(fs::is_regular_file(fs::path(p.package_dir) / "ntrailer/plot/__main__.py"))
      << p.package_dir;
  setenv("NTRAILER_PYTHON", "/opt/py/bin/python3", 1);
  EXPECT_EQ(ntrailer::default_plotter().python, "/opt/py/bin/python3");
  unsetenv("NTRAILER_PYTHON");
}
