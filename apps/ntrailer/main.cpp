// ntrailer: the command-line shell over the library. It parses, calls and prints; nothing else.
//
// Exit codes (the README's): 0 success; 2 bad input: a scenario, a sweep, a path, the command line,
// a run directory's contents (an earlier run without --force, a run to plot that lacks its
// files): every ntrailer::Error of kind invalid_input or refused; 1 anything else: I/O (a
// directory that cannot be created, a file that cannot be written: ErrorKind::io), a misuse
// (ErrorKind::logic), any other std::exception. An error is one line on stderr: the library's
// message as it is for invalid_input (it begins with the key path or the input file), after
// "ntrailer: " otherwise.
// `plot` passes on the renderer's exit status; a stopped sweep exits 128 + the signal.
#include "commands.hpp"

#include <ntrailer/core/error.hpp>
#include <ntrailer/io/input.hpp>
#include <ntrailer/version.hpp>

#include <algorithm>
#include <csignal>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace {

using ntrailer::cli::kExitBadInput;
using ntrailer::cli::kExitFailure;

int exit_code(ntrailer::ErrorKind kind) {
  switch (kind) {
    case ntrailer::ErrorKind::invalid_input:
    case ntrailer::ErrorKind::refused:
      return kExitBadInput;
    case ntrailer::ErrorKind::io:
    case ntrailer::ErrorKind::logic:
      return kExitFailure;
  }
  return kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  // Every message quotes an argument at most kMaxQuotedArgumentBytes long and is one line,
  // whichever layer wrote it (error_line).
  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + std::max(argc, 1));
  CLI::App app{"ntrailer " + std::string(ntrailer::kVersion) +
               ": cascaded VFO control of N-trailer robots"};
  app.set_version_flag("--version", std::string(ntrailer::kVersion));
  app.require_subcommand(1);
  std::vector<ntrailer::cli::Command> commands;
  ntrailer::cli::add_run_commands(app, commands);
  ntrailer::cli::add_plot_commands(app, commands);
  ntrailer::cli::add_sweep_commands(app, commands);
  ntrailer::cli::add_compare_commands(app, commands);
  ntrailer::cli::add_plan_commands(app, commands);

  // The first word names a command: anything else is refused here, also with --help after it
  // (CLI11 would print the help and exit 0), with the closest command's name.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      names.push_back(sub->get_name());
    const std::string word = argv[1];
    if (std::find(names.begin(), names.end(), word) == names.end()) {
      const auto best = ntrailer::closest_name(word, names);
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
      std::cerr << "ntrailer: " << ntrailer::one_line(ntrailer::shorten(word))
                << ": is not a command; "
                << (best ? "did you mean '" + *best + "'?" : "the commands are " + known)
                << " (ntrailer --help lists them)\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, whatever the argument held.
    std::cerr << "ntrailer: " << ntrailer::error_line(e.what(), args) << "\n";
    return kExitBadInput;
  }
  // A file-size limit (ulimit -f) makes write(2) fail with EFBIG, reported like any write
  // error, instead of killing the process and leaving a temporary file behind.
  std::signal(SIGXFSZ, SIG_IGN);

  try {
    for (const ntrailer::cli::Command& c : commands)
      if (*c.app) return c.run();
    return kExitFailure;
  } catch (const ntrailer::Error& e) {
    std::cerr << (e.kind() == ntrailer::ErrorKind::invalid_input ? "" : "ntrailer: ")
              << ntrailer::error_line(e.what(), args) << "\n";
    return exit_code(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "ntrailer: " << ntrailer::error_line(e.what(), args) << "\n";
    return kExitFailure;
  }
}
