// Monte Carlo and grid sweeps: one base scenario run many times over a grid of parameter values
// and/or random draws (initial configurations, any scenario parameter, noise seeds), in
// parallel, with one CSV row of summary metrics per run and an aggregate. Results do not depend
// on the number of threads: run i is a pure function of the sweep file and i.
//
// Data safety: every file is written under a temporary name and renamed; an earlier sweep's
// results are never replaced without `force`; a stop request (Ctrl-C, SIGTERM) keeps the finished
// runs and marks the result incomplete; `resume` continues an incomplete sweep.
#pragma once

#include <ntrailer/core/error.hpp>
#include <ntrailer/io/metrics.hpp>
#include <ntrailer/io/scenario.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// A sweep file, or an earlier sweep's results to resume, that cannot be used
/// (ErrorKind::invalid_input): "<key path>: <rule> (got <value>)" or "<file>: <reason>", always
/// one line (the constructors pass the message, or each part, through one_line).
class SweepError : public Error {
 public:
  explicit SweepError(const std::string& what) : Error(ErrorKind::invalid_input, one_line(what)) {}
  SweepError(const std::string& key_path, const std::string& rule, const std::string& got)
      : Error(ErrorKind::invalid_input, one_line(key_path), one_line(rule), one_line(got)) {}
};

namespace detail {
struct SweepData;
}

/// One grid axis: every value (YAML text: a number, a list...) set at every path.
struct SweepAxis {
  std::vector<std::string> paths;   ///< scenario key paths, e.g. "vehicle.trailers[*].hitch_offset"
  std::vector<std::string> values;  ///< YAML text of each value
};

/// One random parameter, drawn per draw index.
struct SweepDraw {
  enum class Kind { uniform, normal, integer };
  std::string path;  ///< a scenario key path; "[*]" draws each element on its own
  Kind kind{Kind::uniform};
  double a{0}, b{1};  ///< uniform/integer: [a, b]; normal: mean a, std. dev. b
};

/// A parsed sweep file.
struct SweepPlan {
  std::string name;
  std::string source;     ///< the sweep file
  std::string base;       ///< the base scenario as named in the file
  std::string base_text;  ///< its YAML text
  std::vector<SweepAxis> grid;
  std::vector<SweepDraw> draws;  ///< "[*]" expanded to one draw per element
  long draws_per_point{1};       ///< runs per grid point
  std::uint64_t seed{0};
  bool seed_swept{false};   ///< the file sets "seed" itself (else one per draw index)
  std::string fingerprint;  ///< hash of the sweep and base texts and of inputs' contents
  /// Every file the sweep reads, with the content hash of the bytes read when it was parsed: the
  /// sweep file, the base scenario (when it is a file), then each data file (CSV samples,
  /// waypoints) the base or a grid value names. fingerprint covers them all, so that merge and
  /// resume refuse results computed on another version of any of them, naming the file.
  struct Input {
    std::string file;  ///< as resolved when read
    std::string hash;  ///< content_hash (ntrailer/io/input.hpp)
  };
  std::vector<Input> inputs;
  /// The base scenario, loaded and validated once (its files read relative to its own folder),
  /// the grid's values parsed once, and the path plans built so far: each run is a typed edit of
  /// the base (no text round trip).
  std::shared_ptr<const detail::SweepData> data;

  long grid_points() const noexcept;
  long total_runs() const noexcept { return grid_points() * draws_per_point; }
  /// Names of the varied-parameter columns of runs.csv, in order.
  std::vector<std::string> parameter_columns() const;
};

/// Parses a sweep (YAML). `directory` resolves a relative `base:` path.
SweepPlan parse_sweep(const std::string& text, const std::string& source,
                      const std::string& directory = ".");
/// Loads a sweep file.
SweepPlan load_sweep_file(const std::string& path);

/// Run `run` of the plan: the scenario and the varied values (parameter_columns() order).
/// Throws ScenarioError when the values make the scenario invalid.
Scenario sweep_scenario(const SweepPlan& plan, long run,
                        std::vector<std::string>* values = nullptr);

/// One CSV row: the run's identity, its varied values and its figures (metrics.hpp: runs.csv's
/// metric columns are metric_table's, in its order).
struct SweepRow : RunMetrics {
  long run{0}, group{0}, draw{0};
  std::uint64_t seed{0};
  std::vector<std::string> values;
  std::string error;  ///< non-empty: the run's scenario was invalid (no metrics)
};

/// What the plan alone says of run `run` (no scenario built, no file read): its group and draw,
/// its varied values as runs.csv writes them (parameter_columns() order) and its noise seed
/// (nullopt when the sweep sets "seed" itself and the value is not a seed).
struct SweepRunIdentity {
  long group{0}, draw{0};
  std::vector<std::string> values;
  std::optional<std::uint64_t> seed;
};
SweepRunIdentity sweep_run_identity(const SweepPlan& plan, long run);

/// Checks a row read back from a file against the plan: run in [0, total), group, draw, seed and
/// varied values as sweep_run_identity gives them (an invalid run's row may carry seed 0), and
/// success as the rule derives it from converged, folded and failed_steps. Throws SweepError
/// "<where>: <column>: <rule> (got <value>)".
void check_sweep_row(const SweepPlan& plan, const SweepRow& row, const std::string& where);

/// Runs run `run` of the plan (never throws for an invalid drawn scenario: see SweepRow::error).
SweepRow run_sweep_run(const SweepPlan& plan, long run);

/// runs.csv's header and one row's text (numbers round-trip exactly).
std::string sweep_csv_header(const SweepPlan& plan);
std::string sweep_csv_row(const SweepRow& row);

/// aggregate.json for the finished rows (sorted by run): overall and per grid point.
std::string sweep_aggregate_json(const SweepPlan& plan, const std::vector<SweepRow>& rows,
                                 bool complete);

/// Shard K of M of a sweep, for batch schedulers (one job per shard, then a merge): run i
/// belongs to shard i mod M (round robin, so every shard gets every grid point and about the same
/// work; M > total leaves the shards past the last run empty).
struct SweepShard {
  long index{0};  ///< K, 0 <= K < count
  long count{1};  ///< M >= 1
  bool contains(long run) const noexcept { return run % count == index; }
};

/// Parses "K/M" (decimal integers, 0 <= K < M <= 1e6). Throws SweepError
/// "<key>: must be K/M with integers 0 <= K < M <= 1000000 (got '<text>')".
SweepShard parse_shard(const std::string& text, const std::string& key = "--shard");

/// The runs of `shard` among `total`, in increasing order.
std::vector<long> shard_runs(long total, const SweepShard& shard);

/// Runs the given runs of the plan on `jobs` threads (0: all cores; never more than runs) and
/// returns their rows in the order of `runs`. Each row is run_sweep_run's, so the rows do not
/// depend on the threads, the order or how the runs were split. `stop`, when set, ends the runs
/// early: the rows not run are then left out (the result is shorter than `runs`).
std::vector<SweepRow> run_sweep_runs(const SweepPlan& plan, const std::vector<long>& runs,
                                     int jobs = 1, const std::atomic<bool>* stop = nullptr);

/// One line of runs.csv (with or without its newline) read back into its row, each metric by its
/// column's name in the plan's header; the numbers read back exactly, so
/// sweep_csv_row(parse_sweep_csv_row(plan, line)) is the line again. Every cell is read whole and
/// strictly (parse_number_cell and friends: no "nan", no "1.01garbage"), the metric cells empty
/// exactly where the writer leaves them empty (an invalid run's row, an absent optional figure),
/// and the row is checked against the plan (check_sweep_row). Throws SweepError "<where>:
/// <column>: <rule> (got <cell>)".
SweepRow parse_sweep_csv_row(const SweepPlan& plan, const std::string& line,
                             const std::string& where = "runs.csv");

/// The rows of a runs.csv written for this plan, sorted by run: a regular file (never a FIFO or
/// a device: refused before any read), within a size bound derived from the plan, its header the
/// plan's, each row as parse_sweep_csv_row reads it, each run given once (SweepError naming the
/// file and line otherwise).
std::vector<SweepRow> read_sweep_csv(const SweepPlan& plan, const std::string& path);

/// The rows kept in a directory by an earlier, possibly interrupted, sweep of this plan
/// (runs.csv and aggregate.json): empty when the directory holds neither. SweepError when it
/// holds another sweep (fingerprint), a broken file, or an unreadable row.
std::vector<SweepRow> read_sweep_results(const SweepPlan& plan, const std::string& dir);

/// Writes runs.csv and aggregate.json of these rows (sorted by run first) into `dir`, created
/// if needed, each file atomically: the bytes of `ntrailer sweep` for the same rows.
void write_sweep_results(const SweepPlan& plan, std::vector<SweepRow> rows, const std::string& dir,
                         bool complete);

struct SweepMergeReport {
  std::string name;  ///< the sweep's name
  long shards{0};    ///< M
  long runs{0};      ///< rows written
};

/// Merges the output directories of the M shards of one sweep (`ntrailer sweep --shard K/M`)
/// into `out`: runs.csv and aggregate.json byte for byte as an unsharded sweep writes them, and
/// sweep.yaml. Every directory must hold a complete shard of the same sweep (fingerprint) and the
/// same M, each shard given once and none missing; SweepError names the directories or shards
/// otherwise, before anything is written. OutputError (refused) for an `out` holding an earlier
/// sweep unless `force`.
SweepMergeReport merge_sweep_shards(const std::vector<std::string>& dirs, const std::string& out,
                                    bool force);

struct SweepOptions {
  int jobs{0};                             ///< threads; 0: all cores
  bool force{false};                       ///< replace an earlier sweep's results
  bool resume{false};                      ///< continue an incomplete sweep in the same directory
  double checkpoint_seconds{10};           ///< finished runs are written at least this often
  const std::atomic<bool>* stop{nullptr};  ///< set (e.g. by a signal handler) to stop early
  /// Run only this shard's runs: `dir` then holds runs.csv with the shard's rows and shard.json
  /// (the sweep's fingerprint, K, M, where the sweep file was) instead of aggregate.json, and
  /// merge_sweep_shards joins the shards' directories.
  std::optional<SweepShard> shard;
  /// Called from the calling thread about 5 times a second: runs done (this sweep, resumed
  /// included), total, seconds since start.
  std::function<void(long, long, double)> progress;
};

struct SweepReport {
  long total{0}, finished{0}, resumed{0};
  bool complete{false};
  int jobs{0};
  double seconds{0};  ///< wall time of this call
  long ran{0};        ///< runs computed by this call
};

/// Runs the sweep into `dir`: runs.csv, aggregate.json (shard.json for a shard), sweep.yaml (the
/// file, for the record) and timing.json. Throws OutputError (see output.hpp) for an output that
/// must not be replaced or cannot be written, SweepError for a resume that does not match.
SweepReport run_sweep(const SweepPlan& plan, const std::string& sweep_text, const std::string& dir,
                      const SweepOptions& options);

/// The p-th percentile (p in [0, 100]) with linear interpolation between order statistics
/// (NumPy's default); `v` need not be sorted; empty gives NaN.
double percentile(std::vector<double> v, double p);

}  // namespace ntrailer
