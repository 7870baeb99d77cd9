// ntrailer plot: the options of `python -m ntrailer.plot`, one run or an overlay of several.
#include "commands.hpp"

#include <ntrailer/io/plotting.hpp>

#include <memory>
#include <string>
#include <vector>

namespace ntrailer::cli {

void add_plot_commands(CLI::App& app, std::vector<Command>& out) {
  struct Options {
    std::vector<std::string> dirs;
    std::vector<std::string> formats{"png", "svg"};
    std::string output;
    double snapshots = -1, dpi = -1;
    bool no_animation = false, no_figures = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* plot = app.add_subcommand(
      "plot",
      "Render a run directory's figures (PNG, SVG) and animation.html, or overlay several runs");
  plot->add_option("run_dirs", o->dirs,
                   "Directory of a run (trajectory.csv, summary.json); several: their overlay "
                   "figures, labelled by run name, into -o FIGDIR")
      ->required();
  plot->add_option("-o,--output", o->output,
                   "Where to write (default: the run directory; required for an overlay)");
  plot->add_flag("--no-animation", o->no_animation, "Skip animation.html");
  plot->add_flag("--no-figures", o->no_figures, "Only animation.html");
  plot->add_option("--format", o->formats, "Figure formats, comma-separated (default png,svg)")
      ->delimiter(',')
      ->check(CLI::IsMember(plot_formats()));
  plot->add_option("--snapshots", o->snapshots,
                   "Later instants drawn on the task-space plot (default 5)")
      ->check(finite_range(0, kMaxPlotSnapshots, false, true));
  plot->add_option("--dpi", o->dpi, "Resolution of raster figures (default 150)")
      ->check(finite_range(kMinPlotDpi, kMaxPlotDpi, false, false));
  plot->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  out.push_back({plot, [o, plot] {
                   PlotOptions opt;
                   opt.formats = o->formats;
                   opt.animation = !o->no_animation;
                   opt.figures = !o->no_figures;
                   opt.quiet = o->quiet;
                   opt.output = o->output;
                   if (plot->count("--snapshots")) opt.snapshots = int(o->snapshots);
                   if (plot->count("--dpi")) opt.dpi = o->dpi;
                   return render_runs(o->dirs, opt);
                 }});
}

}  // namespace ntrailer::cli
