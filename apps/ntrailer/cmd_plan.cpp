// ntrailer plan: plans a scenario's reference.plan and writes the plan, without a run.
#include "commands.hpp"

#include <ntrailer/plan/plan_output.hpp>

#include <iostream>
#include <memory>

namespace ntrailer::cli {

void add_plan_commands(CLI::App& app, std::vector<Command>& out) {
  struct Options {
    std::string scenario, dir;
    bool force = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan a scenario's path (reference.plan) only");
  cmd->add_option("scenario", o->scenario, "Scenario file with reference.plan")->required();
  cmd->add_option("-o,--output", o->dir, "Directory for plan.csv, summary.json and scenario.yaml")
      ->required();
  cmd->add_flag("-f,--force", o->force, "Replace the files of an earlier plan in the directory");
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  out.push_back({cmd, [o] {
                   const Scenario sc = load_scenario(o->scenario);
                   print_warnings(sc);
                   write_plan(o->dir, sc, o->force);
                   if (!o->quiet) {
                     const PlanResult& p = *sc.path->planned;
                     std::cout << sc.name << ": planned " << fixed(p.length, 2) << " m, " << p.cusps
                               << (p.cusps == 1 ? " cusp" : " cusps") << ", "
                               << sc.path->plan.segments.size() << " segments in "
                               << fixed(p.cpu_time, 3) << " s of CPU (" << p.expansions
                               << " expansions)\n  wrote " << o->dir << "/plan.csv, " << o->dir
                               << "/summary.json, " << o->dir << "/scenario.yaml\n";
                   }
                   return 0;
                 }});
}

}  // namespace ntrailer::cli
