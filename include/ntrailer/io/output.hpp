// The files a run writes: DIR/trajectory.csv, DIR/scenario.yaml and DIR/summary.json. Each is
// written under a temporary name in DIR and renamed when complete, so a reader never sees half a
// file, and the three are committed together under a lock on DIR, so a directory never holds
// one run's file beside another's.
#pragma once

#include <ntrailer/core/error.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <ostream>
#include <string>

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
/// if missing), all or nothing: the three are written and synced under temporary names, then,
/// holding flock(2) on DIR/.ntrailer.lock, renamed (summary.json last). Concurrent writers into
/// one directory commit one after the other. Refuses, with an OutputError of ErrorKind::refused
/// and nothing touched, to replace the files of an earlier run unless `overwrite`; a write error
/// (Kind::io) leaves the earlier run as it was, no temporary file, and no directory it created.
void write_run(const std::string& dir, const Scenario& scenario, const RunResult& result,
               bool overwrite);

/// Writes `text` to `path` through a temporary file in the same directory and a rename.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace ntrailer
