// The files a run writes: DIR/trajectory.csv, DIR/scenario.yaml and DIR/summary.json, committed
// together through a DirectoryWriter (io/dir_writer.hpp): a reader never sees half a file, and a
// directory never holds one run's file beside another's.
#pragma once

#include <ntrailer/core/error.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace ntrailer {

/// An output that cannot be written: ErrorKind::io (permissions, disk full) unless told otherwise;
/// a refusal to replace an earlier run's files, or options that exclude each other, are
/// ErrorKind::refused (the run directory's contents or the command line are the problem).
class OutputError : public Error {
 public:
  explicit OutputError(const std::string& what) : Error(ErrorKind::io, what) {}
  OutputError(ErrorKind kind, const std::string& what) : Error(kind, what) {}
  OutputError(const std::string& key_path, const std::string& rule, const std::string& got)
      : Error(ErrorKind::io, key_path, rule, got) {}
};

/// trajectory.csv: a header line, then one line per control instant; numbers in their shortest
/// round-trip form (at least 12 significant digits, bit-exact when read back).
void write_trajectory_csv(std::ostream& out, const TrajectoryTable& table);

/// The text write_trajectory_csv() writes, built in one pre-sized string.
std::string trajectory_csv(const TrajectoryTable& table);

/// summary.json: the summary, plus the whole resolved scenario under "scenario" (what
/// scenario.yaml holds) so that the run directory is self-describing (the plotting tools need
/// nothing else), and for a path run its plan's segments under "path.plan".
std::string summary_json(const Scenario& scenario, const RunSummary& summary);

/// The joint guard's parameters as the JSON object of a scenario's controller.joint_guard (what
/// summary.json echoes for a run with joint limits).
std::string joint_guard_json(const JointGuardParams<double>& guard);

/// Writes trajectory.csv, scenario.yaml (scenario_to_yaml) and summary.json into `dir` (created
/// if missing), all or nothing, through a DirectoryWriter: concurrent writers into one directory
/// commit one after the other. Refuses, with an OutputError of ErrorKind::refused and nothing
/// touched, to replace the files of an earlier run unless `overwrite`; a write error (Kind::io)
/// leaves the earlier run as it was, no staged file, and no directory it created. Other files in
/// the directory are kept.
void write_run(const std::string& dir, const Scenario& scenario, const RunResult& result,
               bool overwrite);

class DirectoryWriter;
struct DirectoryWriterOptions;

/// The three files of a run, the entries a run's DirectoryWriter owns.
const std::vector<std::string>& run_files();

/// A run directory's writer options: the run files owned, replaced when `overwrite`, else an
/// earlier run refused ("holds the files of an earlier run; pass --force to replace them").
DirectoryWriterOptions run_writer_options(bool overwrite);

/// Stages a run's three files into `relative` (a folder of the writer's staging; "" for its top).
void stage_run(DirectoryWriter& writer, const std::string& relative, const Scenario& scenario,
               const RunResult& result);

/// Writes `text` to `path` through write_file() (io/dir_writer.hpp), replacing a regular file.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace ntrailer
