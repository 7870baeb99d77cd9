// Regression against three closed-loop runs of an independent implementation of the same paper
// and conventions (tests/regression/data, 12 significant digits): every column, every instant,
// within 1e-6 (the README's numerical contract; agreement seen is about 1e-10).
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr double kTolerance = 1e-6;

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  Csv csv;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) csv.header.push_back(c);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::vector<double> row;
    for (std::string c; std::getline(ls, c, ',');) row.push_back(std::stod(c));
    csv.rows.push_back(row);
  }
  return csv;
}

class ReferenceRun : public ::testing::TestWithParam<std::string> {};

TEST_P(ReferenceRun, EveryColumnWithinToleranceAtEveryInstant) {
  const std::string base = std::string(NTRAILER_TEST_DATA_DIR) + "/" + GetParam();
  const Csv ref = read_csv(base + ".csv");
  ASSERT_FALSE(ref.rows.empty());
  const ntrailer::Scenario sc = ntrailer::load_scenario_file(base + ".json");
  const ntrailer::RunResult run = ntrailer::run_scenario(sc);
  const ntrailer::TrajectoryTable& tab = run.trajectory;
  ASSERT_EQ(tab.rows(), ref.rows.size());

  std::vector<int> cols;
  for (const std::string& name : ref.header) {
    cols.push_back(tab.column(name));
    ASSERT_GE(cols.back(), 0) << "missing column " << name;
  }
  double worst = 0;
  for (std::size_t r = 0; r < ref.rows.size(); ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const double diff = std::abs(tab.at(r, cols[c]) - ref.rows[r][c]);
      worst = std::max(worst, diff);
      ASSERT_LE(diff, kTolerance) << GetParam() << ": column " << ref.header[c]
                                  << " at t = " << ref.rows[r][0];
    }
  }
  RecordProperty("worst_abs_difference", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(SharedReference, ReferenceRun,
                         ::testing::Values("sp-backward-n3", "tt-eight-backward-n3",
                                           "tt-ellipse-forward-mismatch-n3"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

}  // namespace
