// trajectory.csv's text (src/io/output.cpp): formatted in chunks from one reused buffer, it must
// be byte for byte what formatting the whole table value by value gives, across chunk borders,
// with the longest numbers and names, and bit-exact when read back.
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using ntrailer::ControlStatus;
using ntrailer::GuardMode;
using ntrailer::TrajectoryTable;

// The oracle: each field appended on its own, the text whole in one string.
std::string reference_csv(const TrajectoryTable& t) {
  std::string s;
  for (const std::string& c : t.columns) s += c + ",";
  s += t.mode.empty() ? "status\n" : "status,mode\n";
  for (std::size_t r = 0; r < t.rows(); ++r) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      char buf[64];
      const auto res = std::to_chars(buf, buf + sizeof buf, t.at(r, int(c)));
      s.append(buf, res.ptr);
      s += ',';
    }
    s += ntrailer::to_string(t.status[r]);
    if (!t.mode.empty()) s += std::string(",") + ntrailer::to_string(t.mode[r]);
    s += '\n';
  }
  return s;
}

double from_bits(std::uint64_t b) {
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}

// A table of `rows` x `cols` doubles: random bit patterns (every exponent, subnormals, NaN and
// infinities among them) mixed with the longest shortest forms and short integers.
TrajectoryTable random_table(std::uint32_t seed, std::size_t rows, std::size_t cols,
                             bool with_mode) {
  std::mt19937_64 rng(seed);
  TrajectoryTable t;
  for (std::size_t c = 0; c < cols; ++c) t.columns.push_back("c" + std::to_string(c));
  const double special[] = {-2.2250738585072014e-308,  // 24 characters, the longest
                            -1.7976931348623157e+308,
                            -4.9406564584124654e-324,
                            0.0,
                            -0.0,
                            1.0,
                            0.01,
                            1e+22,
                            123456789012345680.0,
                            std::numeric_limits<double>::quiet_NaN(),
                            -std::numeric_limits<double>::infinity()};
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const std::uint64_t k = rng() % 4;
      double v = 0;
      if (k == 0)
        v = special[rng() % std::size(special)];
      else if (k == 1)
        v = from_bits(rng());
      else
        v = std::ldexp(double(std::int64_t(rng() >> 11)) - 0x1p52, -int(rng() % 80));
      t.values.push_back(v);
    }
    t.status.push_back(ControlStatus(rng() % 4));
    if (with_mode) t.mode.push_back(GuardMode(rng() % 4));
  }
  return t;
}

TEST(TrajectoryCsv, ChunkedTextIsTheValueByValueTextAcrossChunkBorders) {
  // 3,000 rows of 40 numbers are about 2.5 MB: some 40 chunks of 64 KiB, each border inside a
  // different row and field.
  for (const bool with_mode : {false, true}) {
    const std::uint32_t seed = with_mode ? 17u : 4u;
    SCOPED_TRACE("seed " + std::to_string(seed));
    const TrajectoryTable t = random_table(seed, 3000, 40, with_mode);
    const std::string expected = reference_csv(t);
    ASSERT_GT(expected.size(), 2'000'000u);
    EXPECT_EQ(ntrailer::trajectory_csv(t), expected);
    std::ostringstream out;
    ntrailer::write_trajectory_csv(out, t);
    EXPECT_EQ(out.str(), expected);
  }
}

TEST(TrajectoryCsv, EveryNumberReadsBackBitExact) {
  const std::uint32_t seed = 99;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const TrajectoryTable t = random_table(seed, 500, 7, false);
  const std::string text = ntrailer::trajectory_csv(t);
  const char* p = text.data() + text.find('\n') + 1;
  const char* const end = text.data() + text.size();
  for (std::size_t r = 0; r < t.rows(); ++r)
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      double v = 0;
      const auto res = std::from_chars(p, end, v);
      ASSERT_EQ(res.ec, std::errc()) << "row " << r << " column " << c;
      const double want = t.at(r, int(c));
      if (std::isnan(want))
        EXPECT_TRUE(std::isnan(v));
      else
        EXPECT_EQ(std::memcmp(&v, &want, sizeof v), 0) << "row " << r << " column " << c;
      p = res.ptr + 1;  // the comma
      if (c + 1 == t.columns.size())
        p = static_cast<const char*>(std::memchr(p, '\n', end - p)) + 1;
    }
  EXPECT_EQ(p, end);
}

TEST(TrajectoryCsv, AnEmptyTableIsItsHeader) {
  TrajectoryTable t;
  t.columns = {"t", "x"};
  EXPECT_EQ(ntrailer::trajectory_csv(t), "t,x,status\n");
}

// A table whose numbers do not make whole rows (a column declared and never recorded: how an
// NMPC run with joint limits once wrote every row shifted by one field and read past the end of
// its values) is refused before a byte is formatted, and write_run leaves no directory behind.
TEST(TrajectoryCsv, ATableWithoutWholeRowsIsRefused) {
  TrajectoryTable t;
  t.columns = {"t", "x", "k_g"};
  t.values = {0.0, 1.0, 0.04, 2.0};  // 2 values short of 2 rows x 3 columns
  t.status = {ControlStatus::ok, ControlStatus::ok};
  try {
    (void)ntrailer::trajectory_csv(t);
    ADD_FAILURE() << "accepted";
  } catch (const ntrailer::Error& e) {
    EXPECT_EQ(e.kind(), ntrailer::ErrorKind::logic);
    EXPECT_STREQ(e.what(), "trajectory table: 4 values and 0 modes for 2 rows of 3 columns");
  }
  t.values = {0.0, 1.0, 1.0, 0.04, 2.0, 1.0};
  t.mode = {GuardMode::task};  // one mode for two rows
  EXPECT_THROW((void)ntrailer::trajectory_csv(t), ntrailer::Error);
  t.mode.push_back(GuardMode::guarded);
  EXPECT_EQ(ntrailer::trajectory_csv(t),
            "t,x,k_g,status,mode\n0,1,1,ok,task\n0.04,2,1,ok,guarded\n");

  ntrailer::RunResult r = ntrailer::run_scenario(ntrailer::load_scenario("e2a"));
  r.trajectory.values.pop_back();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("ntrailer-whole-rows-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  EXPECT_THROW(ntrailer::write_run(dir.string(), ntrailer::load_scenario("e2a"), r, false),
               ntrailer::Error);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
