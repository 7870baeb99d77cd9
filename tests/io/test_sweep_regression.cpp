// The shipped sweeps give the bytes they gave before runs became typed edits of the loaded base
// (reference files made with the release that instantiated each run from text). Small sweeps are
// compared whole (runs.csv and aggregate.json, its version line aside); the large ones by their
// first rows, run one by one through the same library calls.
#include <ntrailer/io/sweep.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ntrailer {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// aggregate.json names the release that wrote it; everything else must match.
std::string without_version(std::string json) {
  const auto at = json.find("\"ntrailer_version\"");
  if (at != std::string::npos) json.erase(at, json.find('\n', at) - at);
  return json;
}

const fs::path kData = fs::path(NTRAILER_TEST_DATA_DIR) / "sweeps";
const fs::path kSweeps = fs::path(NTRAILER_SCENARIO_DIR) / "sweeps";

class WholeSweep : public testing::TestWithParam<const char*> {};

TEST_P(WholeSweep, SameBytes) {
  const std::string name = GetParam();
  const fs::path sweep = kSweeps / (name + ".yaml");
  const SweepPlan plan = load_sweep_file(sweep.string());
  const fs::path dir = fs::path(testing::TempDir()) /
                       ("sweep-regression-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  SweepOptions opt;
  opt.jobs = 2;
  run_sweep(plan, slurp(sweep), dir.string(), opt);
  EXPECT_EQ(slurp(dir / "runs.csv"), slurp(kData / (name + ".runs.csv")));
  EXPECT_EQ(without_version(slurp(dir / "aggregate.json")),
            without_version(slurp(kData / (name + ".aggregate.json"))));
}

INSTANTIATE_TEST_SUITE_P(Shipped, WholeSweep,
                         testing::Values("fusion-weights-e3", "fusion-weights-e4",
                                         "lh-noise-gain"));

class FirstRows : public testing::TestWithParam<std::pair<const char*, int>> {};

TEST_P(FirstRows, SameBytes) {
  const auto [name, rows] = GetParam();
  const SweepPlan plan = load_sweep_file((kSweeps / (std::string(name) + ".yaml")).string());
  std::string csv = sweep_csv_header(plan);
  for (long i = 0; i < rows; ++i) csv += sweep_csv_row(run_sweep_run(plan, i));
  EXPECT_EQ(csv,
            slurp(kData / (std::string(name) + ".first" + std::to_string(rows) + ".runs.csv")));
}

INSTANTIATE_TEST_SUITE_P(Shipped, FirstRows,
                         testing::Values(std::make_pair("folding", 100),
                                         std::make_pair("e2-throughput", 200)));

}  // namespace
}  // namespace ntrailer
