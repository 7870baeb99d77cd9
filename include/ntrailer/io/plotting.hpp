// Figures and animation of a run directory: the library side of `ntrailer plot`. The rendering
// itself is the Python package ntrailer.plot (matplotlib); this finds the interpreter and the
// package fixed at configure time, checks the run directory and spawns the renderer without a
// shell.
#pragma once

#include <ntrailer/core/error.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// A run directory that lacks trajectory.csv or summary.json (ErrorKind::refused). what() is
/// one line naming the file.
class RunDirError : public Error {
 public:
  explicit RunDirError(const std::string& what) : Error(ErrorKind::refused, what) {}
  RunDirError(const std::string& key_path, const std::string& rule, const std::string& got)
      : Error(ErrorKind::refused, key_path, rule, got) {}
};

/// What to render (the options of `python -m ntrailer.plot`).
struct PlotOptions {
  std::vector<std::string> formats{"png", "svg"};  ///< figure formats: png, svg, pdf
  bool animation{true};                            ///< also write animation.html
  bool figures{true};                              ///< write the figures (false: animation only)
  bool quiet{false};                               ///< the renderer prints nothing on success
  /// Where to write; empty: the run directory. Required for an overlay of several runs.
  std::string output;
  std::optional<int> snapshots;  ///< later instants on the task-space plot; unset: its default
  std::optional<double> dpi;     ///< resolution of raster figures; unset: its default
};

/// Bounds of the renderer's numeric options (python/ntrailer/plot/options.py), checked by both.
inline constexpr int kMaxPlotSnapshots = 100;
inline constexpr double kMinPlotDpi = 10, kMaxPlotDpi = 1200;

/// Where the renderer lives.
struct Plotter {
  std::string python;       ///< interpreter with numpy and matplotlib (absolute path)
  std::string package_dir;  ///< directory holding the `ntrailer` Python package
};

/// The figure formats the renderer knows.
const std::vector<std::string>& plot_formats();

/// The configured plotter: the interpreter chosen at configure time (the environment variable
/// NTRAILER_PYTHON overrides it) and the package of the install tree when this program runs from
/// its install prefix, else the package in the source tree.
Plotter default_plotter();

/// Throws RunDirError unless `run_dir` holds trajectory.csv and summary.json.
void check_run_dir(const std::string& run_dir);

/// The renderer's argument vector (argv[0] the interpreter). Throws Error
/// (ErrorKind::invalid_input) for a format not in plot_formats().
std::vector<std::string> plot_command(const Plotter& plotter, const std::string& run_dir,
                                      const PlotOptions& options);
/// The same for one or several run directories; several make an overlay, which needs
/// options.output (Error, ErrorKind::refused, otherwise) and writes no animation.
std::vector<std::string> plot_command(const Plotter& plotter,
                                      const std::vector<std::string>& run_dirs,
                                      const PlotOptions& options);

/// Checks the run directory (RunDirError), then runs the renderer with the package directory first
/// on PYTHONPATH, waits for it and returns its exit status (its output goes to ours). Throws
/// Error (ErrorKind::io) when the interpreter cannot be started.
int render_run(const std::string& run_dir, const PlotOptions& options,
               const Plotter& plotter = default_plotter());
/// The same for one or several run directories (an overlay, see plot_command), each checked. The
/// output directory (options.output, else the run directory) is written through a
/// DirectoryWriter (io/dir_writer.hpp): locked while the renderer runs, the figures rendered into
/// its staging folder and committed together when the renderer succeeds, nothing changed
/// otherwise.
int render_runs(const std::vector<std::string>& run_dirs, const PlotOptions& options,
                const Plotter& plotter = default_plotter());
/// The renderer alone, writing into `staged_output` (a DirectoryWriter's staging folder the
/// caller commits) and naming `shown_output` in what it prints; options.output is ignored.
int render_runs_into(const std::vector<std::string>& run_dirs, const PlotOptions& options,
                     const std::string& staged_output, const std::string& shown_output,
                     const Plotter& plotter = default_plotter());

}  // namespace ntrailer
