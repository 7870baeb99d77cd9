// The CLI's subcommands. Each file cmd_*.cpp adds its subcommands to the app and returns what
// runs them; main.cpp parses, dispatches and turns ntrailer::Error into an exit code.
#pragma once

#include <ntrailer/io/scenario.hpp>

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace ntrailer::cli {

constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;

/// A subcommand and the action that runs it once the command line has parsed.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// Each adds its subcommands, in the order `--help` lists them.
void add_run_commands(CLI::App& app,
                      std::vector<Command>& out);  // simulate, scenarios, show, new, validate
void add_plot_commands(CLI::App& app, std::vector<Command>& out);     // plot
void add_sweep_commands(CLI::App& app, std::vector<Command>& out);    // sweep, merge
void add_compare_commands(CLI::App& app, std::vector<Command>& out);  // compare
void add_plan_commands(CLI::App& app, std::vector<Command>& out);     // plan

/// A CLI11 check that the option is a finite number within [lo, hi] ((lo, hi] with open_below),
/// and a whole number with `integer`: NaN, inf, out-of-range values and non-numbers are refused
/// with one line naming the option, never clamped.
CLI::Validator finite_range(double lo, double hi, bool open_below, bool integer);

/// A one-line progress bar on stderr (sweep and compare on a terminal): runs done, total,
/// seconds since start.
void draw_progress(long done, long total, double elapsed);

/// printf "%.*f".
std::string fixed(double v, int digits);

/// Warnings go to stderr, one line each, before anything else is printed.
void print_warnings(const Scenario& sc);

}  // namespace ntrailer::cli
