// ntrailer._ntrailer: sweeps (ntrailer.sweep): the runs of a sweep file or dict on a thread pool
// with the GIL released, the rows as numpy columns, the aggregate, and write() giving the bytes
// of `ntrailer sweep FILE -o DIR`. Each run is the library's run_sweep_run and each output its
// sweep_csv_header / sweep_csv_row / sweep_aggregate_json, so the numbers are the CLI's.
#include "bindings.hpp"

#include <ntrailer/io/input.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace ntrailer_python {

namespace {

/// Most threads a sweep may be asked for.
constexpr long long kMaxSweepJobs = 4096;
/// How often the waiting thread reports progress and checks for Ctrl-C.
constexpr auto kProgressInterval = std::chrono::milliseconds(200);

struct SweepResult {
  nt::SweepPlan plan;
  std::string sweep_text;  ///< sweep.yaml: the file's text, or the dict as JSON
  std::vector<nt::SweepRow> rows;
  std::string csv;
  std::string aggregate_text;
  py::dict columns;
  py::dict aggregate;
  int jobs{0};
  double seconds{0};
  long resumed{0};  ///< rows taken from a resume directory rather than run
};

// Columns of runs.csv as numpy, typed by their role (not by the values a sweep happened to give):
// run, group, draw int64; seed uint64; a varied parameter float64 when every value is a number,
// else str; every metric float64 (flags 0/1; an empty cell, as for an invalid run, NaN) but
// failure, str like error.
py::object float_column(const std::vector<std::string>& cells) {
  py::array_t<double> a(py::ssize_t(cells.size()));
  for (std::size_t k = 0; k < cells.size(); ++k)
    a.mutable_data()[k] = cells[k].empty() ? std::nan("") : std::strtod(cells[k].c_str(), nullptr);
  return std::move(a);
}

bool all_numbers(const std::vector<std::string>& cells) {
  for (const std::string& c : cells) {
    char* end = nullptr;
    std::strtod(c.c_str(), &end);
    if (c.empty() || end != c.c_str() + c.size()) return false;
  }
  return true;
}

py::object str_column(const std::vector<std::string>& cells) {
  py::list l;
  for (const std::string& c : cells) l.append(c);
  return py::module_::import("numpy").attr("array")(l, "dtype"_a = "object");
}

void build_views(SweepResult& r) {
  r.csv = nt::sweep_csv_header(r.plan);
  for (const nt::SweepRow& row : r.rows) r.csv += nt::sweep_csv_row(row);
  r.aggregate_text = nt::sweep_aggregate_json(r.plan, r.rows, true);
  r.aggregate = json_loads(r.aggregate_text);
  // The columns are read back from runs.csv's own text (Python's csv module, the CLI's quoting),
  // so they cannot disagree with the file.
  py::module_ csv = py::module_::import("csv"), io = py::module_::import("io");
  py::list table = py::list(csv.attr("reader")(io.attr("StringIO")(r.csv)));
  const py::list header = table[0];
  std::vector<std::vector<std::string>> cells(header.size());
  for (std::size_t k = 1; k < table.size(); ++k) {
    const py::list row = table[k];
    for (std::size_t c = 0; c < cells.size() && c < row.size(); ++c)
      cells[c].push_back(row[c].cast<std::string>());
  }
  const std::size_t parameters = r.plan.parameter_columns().size();
  const std::size_t n = r.rows.size();
  for (std::size_t c = 0; c < cells.size(); ++c) {
    py::object a;
    if (c < 3) {
      py::array_t<long long> ids{py::ssize_t(n)};
      for (std::size_t k = 0; k < n; ++k) {
        const nt::SweepRow& row = r.rows[k];
        ids.mutable_data()[k] = c == 0 ? row.run : c == 1 ? row.group : row.draw;
      }
      a = std::move(ids);
    } else if (c == 3) {
      py::array_t<unsigned long long> seeds{py::ssize_t(n)};
      for (std::size_t k = 0; k < n; ++k) seeds.mutable_data()[k] = r.rows[k].seed;
      a = std::move(seeds);
    } else if (c < 4 + parameters) {
      a = all_numbers(cells[c]) ? float_column(cells[c]) : str_column(cells[c]);
    } else if (c + 1 < cells.size() && header[c].cast<std::string>() != "failure") {
      a = float_column(cells[c]);
    } else {
      a = str_column(cells[c]);
    }
    r.columns[header[c]] = a;
  }
}

// A sweep file, read as the CLI reads it (a regular file, at most kMaxScenarioBytes).
std::string read_text(const std::string& path) {
  try {
    return nt::read_bounded_file(path, nt::kMaxScenarioBytes, "");
  } catch (const nt::ScenarioError& e) {
    throw nt::SweepError(e.what());
  }
}

// Calls progress(done, total, seconds) under the GIL; True prints a line on sys.stderr.
void report(const py::object& progress, long done, long total, double seconds) {
  if (progress.is_none() || (PyBool_Check(progress.ptr()) && !progress.cast<bool>())) return;
  if (PyBool_Check(progress.ptr())) {
    py::module_ sys = py::module_::import("sys");
    sys.attr("stderr").attr("write")("\r" + std::to_string(done) + "/" + std::to_string(total) +
                                     " runs, " + std::to_string(long(seconds)) + " s");
    sys.attr("stderr").attr("flush")();
    return;
  }
  progress(done, total, seconds);
}

SweepResult run(nt::SweepPlan plan, std::string text, int jobs, const py::object& progress) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const long total = plan.total_runs();
  std::vector<std::optional<nt::SweepRow>> slots(static_cast<std::size_t>(total));
  if (jobs <= 0) jobs = int(std::max(1u, std::thread::hardware_concurrency()));
  jobs = int(std::max<long>(1, std::min<long>(jobs, total)));

  std::mutex mutex;
  std::condition_variable cv;
  std::atomic<long> next{0};
  std::atomic<bool> stop{false};
  long done = 0;
  int running = jobs;
  std::exception_ptr failure;
  std::vector<std::thread> workers;
  {
    py::gil_scoped_release release;
    for (int w = 0; w < jobs; ++w)
      workers.emplace_back([&] {
        for (;;) {
          if (stop.load()) break;
          const long i = next.fetch_add(1);
          if (i >= total) break;
          try {
            nt::SweepRow row = nt::run_sweep_run(plan, i);
            std::lock_guard<std::mutex> lock(mutex);
            slots[std::size_t(i)] = std::move(row);
            ++done;
          } catch (...) {
            std::lock_guard<std::mutex> lock(mutex);
            if (!failure) failure = std::current_exception();
            stop.store(true);
          }
          cv.notify_one();
        }
        std::lock_guard<std::mutex> lock(mutex);
        --running;
        cv.notify_one();
      });
  }
  // The calling thread waits without the GIL and takes it back briefly to report progress and
  // to see a Ctrl-C; either raising stops the workers, which are joined before anything returns.
  std::exception_ptr interrupted;
  for (;;) {
    long done_now;
    bool finished;
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait_for(lock, kProgressInterval);
      done_now = done;
      finished = running == 0;
    }
    if (!interrupted) try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        report(progress, done_now, total,
               std::chrono::duration<double>(clock::now() - start).count());
      } catch (...) {
        interrupted = std::current_exception();
        stop.store(true);
      }
    if (finished) break;
  }
  {
    py::gil_scoped_release release;
    for (std::thread& t : workers) t.join();
  }
  if (interrupted) std::rethrow_exception(interrupted);
  if (failure) std::rethrow_exception(failure);
  if (!progress.is_none() && PyBool_Check(progress.ptr()) && progress.cast<bool>())
    py::module_::import("sys").attr("stderr").attr("write")("\n");

  SweepResult r;
  r.plan = std::move(plan);
  r.sweep_text = std::move(text);
  for (auto& s : slots) r.rows.push_back(std::move(*s));
  r.jobs = jobs;
  r.seconds = std::chrono::duration<double>(clock::now() - start).count();
  build_views(r);
  return r;
}

// A sweep given as a file path or a dict: its plan, its text (sweep.yaml), the source name and
// the directory its relative paths resolve against (what parse_sweep needs to read it again on
// another process).
struct SweepSource {
  nt::SweepPlan plan;
  std::string text, source, directory;
};

SweepSource read_sweep_source(py::handle sweep) {
  SweepSource s;
  if (PyDict_Check(sweep.ptr())) {
    s.text = python_to_json(sweep, "sweep");
    s.source = "sweep";
    s.directory = fspath(py::module_::import("os").attr("getcwd")());
  } else if (PyUnicode_Check(sweep.ptr()) || py::hasattr(sweep, "__fspath__")) {
    s.source = fspath(sweep);
    s.text = read_text(s.source);
    const std::string parent = std::filesystem::path(s.source).parent_path().string();
    s.directory = parent.empty() ? "." : parent;
  } else {
    throw py::type_error("sweep: must be a sweep file path or a dict (got " +
                         std::string(py::str(py::type::of(sweep).attr("__name__"))) + ")");
  }
  s.plan = nt::parse_sweep(s.text, s.source, s.directory);
  return s;
}

// Rows that travelled as runs.csv lines (from a worker, a client, a resume directory), read as
// strictly as runs.csv itself and checked against the plan (parse_sweep_csv_row), each run at
// most once: a wrong row is a ValueError naming `where` and the line, before anything is written.
std::vector<nt::SweepRow> parse_lines(const nt::SweepPlan& plan, const py::list& lines,
                                      const std::string& where = "lines") {
  std::vector<nt::SweepRow> rows;
  rows.reserve(lines.size());
  std::vector<bool> seen(std::size_t(plan.total_runs()), false);
  std::size_t k = 0;
  for (const py::handle l : lines) {
    const std::string at = where + "[" + std::to_string(k++) + "]";
    if (!PyUnicode_Check(l.ptr()))
      throw py::type_error(at + ": must be a runs.csv line (str) (got " +
                           std::string(py::str(py::type::of(l).attr("__name__"))) + ")");
    nt::SweepRow r = nt::parse_sweep_csv_row(plan, l.cast<std::string>(), at);
    if (seen[std::size_t(r.run)])
      throw nt::SweepError(at + ": run: " + std::to_string(r.run) + " is given twice");
    seen[std::size_t(r.run)] = true;
    rows.push_back(std::move(r));
  }
  return rows;
}

py::list row_lines(const std::vector<nt::SweepRow>& rows) {
  py::list out;
  for (const nt::SweepRow& r : rows) out.append(nt::sweep_csv_row(r));
  return out;
}

}  // namespace

}  // namespace ntrailer_python

NTRAILER_BOUND_CLASS(ntrailer_python::SweepResult)

namespace ntrailer_python {

void bind_sweep(py::module_& m) {
  py::class_<nt::SweepPlan>(m, "SweepPlan", "A parsed sweep: its base, grid, draws and seed.")
      .def_readonly("name", &nt::SweepPlan::name)
      .def_readonly("source", &nt::SweepPlan::source, "the sweep file ('sweep' for a dict)")
      .def_readonly("base", &nt::SweepPlan::base, "the base scenario as named in the sweep")
      .def_readonly("draws_per_point", &nt::SweepPlan::draws_per_point)
      .def_readonly("seed", &nt::SweepPlan::seed)
      .def_readonly("seed_swept", &nt::SweepPlan::seed_swept)
      .def_readonly("fingerprint", &nt::SweepPlan::fingerprint)
      .def_property_readonly("grid_points", &nt::SweepPlan::grid_points)
      .def_property_readonly("total_runs", &nt::SweepPlan::total_runs)
      .def_property_readonly("parameter_columns", &nt::SweepPlan::parameter_columns,
                             "the varied-parameter columns of runs.csv, in order")
      .def(
          "scenario", [](const nt::SweepPlan& p, long run) { return nt::sweep_scenario(p, run); },
          "run"_a, "The scenario of run `run` (0-based); ScenarioError when it is invalid.")
      .def("__repr__", [](const nt::SweepPlan& p) {
        return "SweepPlan(name='" + p.name + "', runs=" + std::to_string(p.total_runs()) + ")";
      });

  py::class_<SweepResult>(m, "SweepResult",
                          "A finished sweep: rows (runs.csv as numpy columns), the aggregate, "
                          "the plan; write() saves what `ntrailer sweep -o DIR` saves.")
      .def_readonly("rows", &SweepResult::columns,
                    "dict column -> numpy array, runs.csv's columns in order: int64 for integer "
                    "columns (uint64 seed), float64 for numbers (NaN for an empty cell), object "
                    "arrays of str otherwise")
      .def_readonly("aggregate", &SweepResult::aggregate, "aggregate.json as a dict")
      .def_readonly("plan", &SweepResult::plan)
      .def_readonly("runs_csv", &SweepResult::csv, "runs.csv's text")
      .def_readonly("aggregate_json", &SweepResult::aggregate_text, "aggregate.json's text")
      .def_readonly("jobs", &SweepResult::jobs, "threads used")
      .def_readonly("seconds", &SweepResult::seconds, "wall time")
      .def_readonly("resumed", &SweepResult::resumed,
                    "rows taken from resume_dir rather than run (0 without resume_dir)")
      .def("__len__", [](const SweepResult& r) { return r.rows.size(); })
      .def(
          "write",
          [](const SweepResult& r, py::handle dir, bool force) {
            namespace fs = std::filesystem;
            const fs::path d(fspath(dir));
            std::error_code ec;
            const bool earlier =
                fs::exists(d / "runs.csv", ec) || fs::exists(d / "aggregate.json", ec);
            if (earlier && !force)
              throw nt::OutputError(d.string() +
                                    ": holds the results of an earlier sweep; pass force=True to "
                                    "replace it");
            fs::create_directories(d, ec);
            if (ec) throw nt::OutputError(d.string() + ": cannot be created: " + ec.message());
            nt::write_file_atomically((d / "sweep.yaml").string(), r.sweep_text);
            nt::write_file_atomically((d / "runs.csv").string(), r.csv);
            nt::write_file_atomically((d / "aggregate.json").string(), r.aggregate_text);
          },
          "directory"_a, "force"_a = false,
          "Writes runs.csv, aggregate.json and sweep.yaml as `ntrailer sweep FILE -o DIR` does "
          "(the same bytes for runs.csv and aggregate.json); raises OutputError rather than "
          "replace an earlier sweep unless force.")
      .def("__repr__", [](const SweepResult& r) {
        return "SweepResult(name='" + r.plan.name + "', runs=" + std::to_string(r.rows.size()) +
               ")";
      });

  m.def(
      "load_sweep",
      [](py::handle sweep) {
        if (PyDict_Check(sweep.ptr())) {
          const std::string cwd = fspath(py::module_::import("os").attr("getcwd")());
          return nt::parse_sweep(python_to_json(sweep, "sweep"), "sweep", cwd);
        }
        return nt::load_sweep_file(fspath(sweep));
      },
      "sweep"_a,
      "Parses a sweep file (path) or a dict in the sweep schema (a relative base: resolves "
      "against the current directory). Raises ScenarioError.");

  m.def(
      "sweep",
      [](py::handle sweep, const py::object& jobs, const py::object& progress) {
        if (!progress.is_none() && !PyBool_Check(progress.ptr()) &&
            !PyCallable_Check(progress.ptr()))
          throw py::type_error("progress: must be a bool or a callable(done, total, seconds)");
        const int threads =
            jobs.is_none() ? 0 : int(checked_integer(jobs, 1, kMaxSweepJobs, "jobs"));
        SweepSource s = read_sweep_source(sweep);
        return run(std::move(s.plan), std::move(s.text), threads, progress);
      },
      "sweep"_a, py::kw_only(), "jobs"_a = py::none(), "progress"_a = false,
      "Runs a sweep (a sweep file path or a dict in the sweep schema) on `jobs` threads (None: "
      "all cores) with the GIL released, as `ntrailer sweep` does. progress: True for a line on "
      "stderr, or a callable(done, total, seconds). Returns a SweepResult. Raises ScenarioError "
      "for a bad sweep; Ctrl-C stops the runs. ntrailer.sweep() adds Dask clients, batches and "
      "resume directories on top of it.");

  // Building blocks of ntrailer.sweep's batched paths (python/ntrailer/_sweep.py): rows travel
  // as runs.csv lines, which read back to the same numbers (parse_sweep_csv_row).
  m.def(
      "_sweep_source",
      [](py::handle sweep) {
        SweepSource s = read_sweep_source(sweep);
        return py::make_tuple(std::move(s.plan), s.text, s.source, s.directory);
      },
      "sweep"_a, "(plan, text, source, directory) of a sweep file path or dict.");
  m.def(
      "_sweep_plan",
      [](const std::string& text, const std::string& source, const std::string& directory) {
        return nt::parse_sweep(text, source, directory);
      },
      "text"_a, "source"_a, "directory"_a, "parse_sweep: the plan again, on a worker.");
  m.def(
      "_sweep_batch",
      [](const nt::SweepPlan& plan, const std::vector<long>& runs, int jobs) {
        const long total = plan.total_runs();
        for (long r : runs)
          if (r < 0 || r >= total)
            throw py::value_error("runs: " + std::to_string(r) + " is not a run of " + plan.name +
                                  " (0.." + std::to_string(total - 1) + ")");
        std::vector<nt::SweepRow> rows;
        {
          py::gil_scoped_release release;
          rows = nt::run_sweep_runs(plan, runs, jobs);
        }
        return row_lines(rows);
      },
      "plan"_a, "runs"_a, "jobs"_a = 1,
      "Runs these runs on `jobs` threads with the GIL released; their runs.csv lines, in order.");
  m.def(
      "_sweep_check_batch",
      [](const nt::SweepPlan& plan, const std::vector<long>& runs, const py::handle result,
         const std::string& where) {
        // What a worker or a client returned for a batch: exactly the batch's runs, in order,
        // each row as runs.csv reads it and as the plan gives it.
        if (!PyList_Check(result.ptr()))
          throw nt::SweepError(where + ": must be the batch's list of runs.csv lines (got " +
                               std::string(py::str(py::type::of(result).attr("__name__"))) + ")");
        const py::list lines = py::reinterpret_borrow<py::list>(result);
        const std::vector<nt::SweepRow> rows = parse_lines(plan, lines, where);
        if (rows.size() != runs.size())
          throw nt::SweepError(where + ": holds " + std::to_string(rows.size()) +
                               " rows for a batch of " + std::to_string(runs.size()) + " runs");
        for (std::size_t k = 0; k < rows.size(); ++k)
          if (rows[k].run != runs[k])
            throw nt::SweepError(where + "[" + std::to_string(k) + "]: run: must be " +
                                 std::to_string(runs[k]) + ", the batch's run " +
                                 std::to_string(k) + " (got " + std::to_string(rows[k].run) + ")");
        return lines;
      },
      "plan"_a, "runs"_a, "result"_a, "where"_a,
      "The runs.csv lines a batch returned, checked: SweepError unless they are the rows of "
      "exactly these runs, in order, as the plan gives them.");
  m.def(
      "_sweep_kept",
      [](const nt::SweepPlan& plan, py::handle dir) {
        return row_lines(nt::read_sweep_results(plan, fspath(dir)));
      },
      "plan"_a, "directory"_a, "The rows an earlier sweep of the plan kept in a directory.");
  m.def(
      "_sweep_checkpoint",
      [](const nt::SweepPlan& plan, const std::string& text, const py::list& lines, py::handle dir,
         bool complete) {
        const std::string d = fspath(dir);
        // Checked before the first byte is written: a wrong row leaves the directory as it was.
        std::vector<nt::SweepRow> rows = parse_lines(plan, lines);
        nt::write_sweep_results(plan, std::move(rows), d, complete);
        nt::write_file_atomically((std::filesystem::path(d) / "sweep.yaml").string(), text);
      },
      "plan"_a, "text"_a, "lines"_a, "directory"_a, "complete"_a,
      "runs.csv, aggregate.json and sweep.yaml of these rows, as `ntrailer sweep` writes them.");
  m.def(
      "_sweep_result",
      [](const nt::SweepPlan& plan, const std::string& text, const py::list& lines, int jobs,
         double seconds, long resumed) {
        SweepResult r;
        r.plan = plan;
        r.sweep_text = text;
        r.rows = parse_lines(plan, lines);
        std::sort(r.rows.begin(), r.rows.end(),
                  [](const nt::SweepRow& x, const nt::SweepRow& y) { return x.run < y.run; });
        const long total = plan.total_runs();
        bool exact = long(r.rows.size()) == total;
        for (std::size_t k = 0; exact && k < r.rows.size(); ++k) exact = r.rows[k].run == long(k);
        if (!exact)
          throw py::value_error("lines: the rows do not cover runs 0.." +
                                std::to_string(total - 1) + " exactly once");
        r.jobs = jobs;
        r.seconds = seconds;
        r.resumed = resumed;
        build_views(r);
        return r;
      },
      "plan"_a, "text"_a, "lines"_a, "jobs"_a, "seconds"_a, "resumed"_a,
      "A SweepResult of every run's runs.csv line, in any order.");
}

}  // namespace ntrailer_python
