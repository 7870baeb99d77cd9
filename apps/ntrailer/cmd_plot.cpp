// ntrailer plot.
#include "commands.hpp"

#include <ntrailer/io/plotting.hpp>

#include <memory>
#include <string>
#include <vector>

namespace ntrailer::cli {

void add_plot_commands(CLI::App& app, std::vector<Command>& out) {
  struct Options {
    std::string dir;
    std::vector<std::string> formats{"png", "svg"};
    bool no_animation = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* plot =
      app.add_subcommand("plot", "Render a run directory's figures (PNG, SVG) and animation.html");
  plot->add_option("run_dir", o->dir, "Directory of a run (trajectory.csv, summary.json)")
      ->required();
  plot->add_flag("--no-animation", o->no_animation, "Skip animation.html");
  plot->add_option("--format", o->formats, "Figure formats, comma-separated (default png,svg)")
      ->delimiter(',')
      ->check(CLI::IsMember(plot_formats()));
  plot->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  out.push_back({plot, [o] {
                   PlotOptions opt;
                   opt.formats = o->formats;
                   opt.animation = !o->no_animation;
                   opt.quiet = o->quiet;
                   return render_run(o->dir, opt);
                 }});
}

}  // namespace ntrailer::cli
