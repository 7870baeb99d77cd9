#include <ntrailer/io/plotting.hpp>

#include <ntrailer/io/dir_writer.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

extern char** environ;

// Fixed at configure time (src/CMake: target_compile_definitions of plotting.cpp).
#ifndef NTRAILER_PLOT_PYTHON
#define NTRAILER_PLOT_PYTHON "/usr/bin/python3"
#endif
#ifndef NTRAILER_PYTHON_SOURCE_DIR
#define NTRAILER_PYTHON_SOURCE_DIR ""
#endif
#ifndef NTRAILER_PYTHON_INSTALL_DIR
#define NTRAILER_PYTHON_INSTALL_DIR "share/ntrailer/python"
#endif
#ifndef NTRAILER_INSTALL_BINDIR
#define NTRAILER_INSTALL_BINDIR "bin"
#endif

namespace ntrailer {
namespace fs = std::filesystem;

namespace {

bool has_package(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "ntrailer" / "plot" / "__main__.py", ec);
}

}  // namespace

const std::vector<std::string>& plot_formats() {
  static const std::vector<std::string> formats{"png", "svg", "pdf"};
  return formats;
}

Plotter default_plotter() {
  Plotter p;
  const char* env = std::getenv("NTRAILER_PYTHON");
  p.python = env && *env ? env : NTRAILER_PLOT_PYTHON;
  p.package_dir = NTRAILER_PYTHON_SOURCE_DIR;
  // Running from an install prefix (PREFIX/bin/ntrailer): that prefix's copy of the package.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path bindir = fs::path(NTRAILER_INSTALL_BINDIR);
    fs::path prefix = exe.parent_path();
    for (auto it = bindir.begin(); it != bindir.end(); ++it) prefix = prefix.parent_path();
    const fs::path installed = prefix / NTRAILER_PYTHON_INSTALL_DIR;
    if (has_package(installed) && fs::equivalent(exe.parent_path(), prefix / bindir, ec))
      p.package_dir = installed.string();
  }
  return p;
}

void check_run_dir(const std::string& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec))
    throw RunDirError(run_dir + ": not a run directory (no such directory)");
  for (const char* f : {"trajectory.csv", "summary.json"}) {
    const fs::path p = fs::path(run_dir) / f;
    if (fs::is_regular_file(p, ec)) continue;
    // The renderer names what else it is (a directory, a FIFO, a device); here only "missing".
    if (!fs::exists(fs::symlink_status(p, ec)))
      throw RunDirError(p.string() + ": missing (run `ntrailer simulate SCENARIO -o DIR` first)");
    throw RunDirError(p.string() + ": is not a regular file");
  }
}

std::vector<std::string> plot_command(const Plotter& plotter, const std::string& run_dir,
                                      const PlotOptions& options) {
  return plot_command(plotter, std::vector<std::string>{run_dir}, options);
}

std::vector<std::string> plot_command(const Plotter& plotter,
                                      const std::vector<std::string>& run_dirs,
                                      const PlotOptions& options) {
  if (run_dirs.empty()) throw Error(ErrorKind::invalid_input, "run_dir: at least one is needed");
  const bool overlay = run_dirs.size() > 1;
  if (overlay && options.output.empty())
    throw Error(ErrorKind::refused,
                "-o/--output: required with more than one run directory (the overlay's figures "
                "go there)");
  if (overlay && !options.figures)
    throw Error(ErrorKind::refused, "--no-figures: an overlay is figures only (no animation)");
  if (!options.figures && !options.animation)
    throw Error(ErrorKind::refused, "--no-figures and --no-animation: nothing left to render");
  if (options.snapshots && !(*options.snapshots >= 0 && *options.snapshots <= kMaxPlotSnapshots))
    throw Error(ErrorKind::invalid_input, "--snapshots",
                "must be a whole number in [0, " + std::to_string(kMaxPlotSnapshots) + "]",
                std::to_string(*options.snapshots));
  if (options.dpi && !(*options.dpi >= kMinPlotDpi && *options.dpi <= kMaxPlotDpi))
    throw Error(ErrorKind::invalid_input, "--dpi",
                "must be a finite number in [" + format_number(kMinPlotDpi) + ", " +
                    format_number(kMaxPlotDpi) + "]",
                format_number(*options.dpi));
  const auto& known = plot_formats();
  std::string formats;
  for (const std::string& f : options.formats) {
    if (std::find(known.begin(), known.end(), f) == known.end())
      throw Error(ErrorKind::invalid_input, "format '" + f + "': must be one of png, svg, pdf");
    formats += (formats.empty() ? "" : ",") + f;
  }
  if (formats.empty())
    throw Error(ErrorKind::invalid_input, "formats: must list at least one format");
  std::vector<std::string> argv{plotter.python, "-m", "ntrailer.plot"};
  argv.insert(argv.end(), run_dirs.begin(), run_dirs.end());
  argv.insert(argv.end(), {"--format", formats});
  if (!options.output.empty()) argv.insert(argv.end(), {"--output", options.output});
  if (options.snapshots)
    argv.insert(argv.end(), {"--snapshots", std::to_string(*options.snapshots)});
  if (options.dpi) argv.insert(argv.end(), {"--dpi", format_number(*options.dpi)});
  if (!options.animation && !overlay) argv.emplace_back("--no-animation");
  if (!options.figures) argv.emplace_back("--no-figures");
  if (options.quiet) argv.emplace_back("--quiet");
  return argv;
}

int render_run(const std::string& run_dir, const PlotOptions& options, const Plotter& plotter) {
  return render_runs({run_dir}, options, plotter);
}

int render_runs_into(const std::vector<std::string>& run_dirs, const PlotOptions& options,
                     const std::string& staged_output, const std::string& shown_output,
                     const Plotter& plotter) {
  for (const std::string& d : run_dirs) check_run_dir(d);
  PlotOptions staged = options;
  staged.output = staged_output;
  std::vector<std::string> args = plot_command(plotter, run_dirs, staged);
  args.insert(args.end(), {"--shown-output", shown_output});
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  // Our environment, with the package directory first on PYTHONPATH and a file-only backend.
  std::vector<std::string> env_text;
  std::string python_path = "PYTHONPATH=" + plotter.package_dir;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    if (kv.rfind("PYTHONPATH=", 0) == 0) {
      if (kv.size() > 11) python_path += ":" + kv.substr(11);
    } else if (kv.rfind("MPLBACKEND=", 0) != 0) {
      env_text.push_back(kv);
    }
  }
  env_text.push_back(python_path);
  env_text.emplace_back("MPLBACKEND=Agg");
  std::vector<char*> envp;
  for (const std::string& kv : env_text) envp.push_back(const_cast<char*>(kv.c_str()));
  envp.push_back(nullptr);

  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), envp.data());
  if (err != 0)
    throw Error(ErrorKind::io, "cannot start " + plotter.python + ": " + std::strerror(err));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(ErrorKind::io, std::string("waitpid: ") + std::strerror(errno));
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

int render_runs(const std::vector<std::string>& run_dirs, const PlotOptions& options,
                const Plotter& plotter) {
  for (const std::string& d : run_dirs) check_run_dir(d);
  (void)plot_command(plotter, run_dirs, options);  // bad options refused before any writing
  const std::string out = options.output.empty() ? run_dirs.front() : options.output;
  // The figures are rendered into the writer's staging folder and committed together, beside
  // what the directory holds (a run's own files, earlier figures of other formats).
  DirectoryWriterOptions keep;
  keep.earlier = EarlierResults::keep;
  DirectoryWriter w(out, keep);
  const int rc = render_runs_into(run_dirs, options, w.staging(), out, plotter);
  if (rc == 0) w.commit();
  return rc;
}

}  // namespace ntrailer
