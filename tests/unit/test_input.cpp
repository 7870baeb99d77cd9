// The input helpers every layer uses: the bounded file reader, strict UTF-8, the one-line
// message sanitiser, shorten() and the checked numeric conversions. Each table below is the
// class of input, not one example of it.
#include <ntrailer/io/input.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ntrailer::check_utf8;
using ntrailer::checked_integer;
using ntrailer::checked_periods;
using ntrailer::closest_name;
using ntrailer::one_line;
using ntrailer::read_bounded_file;
using ntrailer::ScenarioError;
using ntrailer::shorten;

namespace {

fs::path test_root() {
  return fs::temp_directory_path() / ("ntrailer-input-" + std::to_string(getpid()));
}

struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    fs::remove_all(test_root(), ec);
  }
} scratch_cleanup;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = test_root() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// The message read_bounded_file throws, or "" when it returns.
std::string read_error(const std::string& path, std::size_t max_bytes, const std::string& key) {
  try {
    read_bounded_file(path, max_bytes, key);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// --- read_bounded_file ---------------------------------------------------------------------

TEST(ReadBoundedFile, ReadsARegularFileUpToAndIncludingTheCap) {
  const fs::path d = fresh_dir("regular");
  write_file(d / "a.csv", "t,x\n0,1\n");
  EXPECT_EQ(read_bounded_file((d / "a.csv").string(), 8, "reference.file"), "t,x\n0,1\n");
  write_file(d / "empty", "");
  EXPECT_EQ(read_bounded_file((d / "empty").string(), 0, ""), "");
  // Binary content is returned as it is: the reader bounds, the caller judges the text.
  write_file(d / "bin", std::string("a\0b", 3));
  EXPECT_EQ(read_bounded_file((d / "bin").string(), 3, ""), std::string("a\0b", 3));
}

TEST(ReadBoundedFile, RefusesAFileOneByteOverTheCap) {
  const fs::path d = fresh_dir("large");
  write_file(d / "a.csv", "123456789");
  EXPECT_EQ(
      read_error((d / "a.csv").string(), 8, "reference.file"),
      "reference.file: names a file larger than 8 bytes (got '" + (d / "a.csv").string() + "')");
  EXPECT_EQ(read_error((d / "a.csv").string(), 8, ""),
            (d / "a.csv").string() + ": is larger than 8 bytes");
}

TEST(ReadBoundedFile, ASparseHugeFileIsRefusedBySizeWithoutReadingIt) {
  const fs::path d = fresh_dir("sparse");
  write_file(d / "big", "");
  fs::resize_file(d / "big", std::uintmax_t(1) << 40);  // 1 TiB of holes
  EXPECT_EQ(read_error((d / "big").string(), 1u << 20, ""),
            (d / "big").string() + ": is larger than 1048576 bytes");
}

TEST(ReadBoundedFile, DevZeroIsRefusedWithoutReadingIt) {
  // A character device is refused by its type before it is opened, so this returns at once.
  EXPECT_EQ(read_error("/dev/zero", 1u << 20, "base"),
            "base: names a character device, not a file (got '/dev/zero')");
  EXPECT_EQ(read_error("/dev/null", 1u << 20, ""), "/dev/null: is a character device, not a file");
}

TEST(ReadBoundedFile, ADirectoryIsNamedAsOneNotAsASize) {
  const fs::path d = fresh_dir("dir");
  EXPECT_EQ(read_error(d.string(), 1u << 20, "scenario"),
            "scenario: names a directory, not a file (got '" + d.string() + "')");
  const std::string m = read_error(d.string(), 1u << 20, "");
  EXPECT_EQ(m, d.string() + ": is a directory, not a file");
  EXPECT_THAT(m, ::testing::Not(::testing::HasSubstr("9223372036854775807")));
}

TEST(ReadBoundedFile, AFifoWithNoWriterIsRefusedWithoutBlocking) {
  const fs::path d = fresh_dir("fifo");
  const std::string fifo = (d / "f").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto result = std::async(std::launch::async, [&] { return read_error(fifo, 100, "waypoints"); });
  ASSERT_EQ(result.wait_for(std::chrono::seconds(10)), std::future_status::ready)
      << "read_bounded_file blocked on a FIFO";
  EXPECT_EQ(result.get(), "waypoints: names a FIFO, not a file (got '" + fifo + "')");
}

TEST(ReadBoundedFile, ASocketIsRefusedByItsType) {
  const fs::path d = fresh_dir("sock");
  const std::string path = (d / "s").string();
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(path.size(), sizeof addr.sun_path);
  path.copy(addr.sun_path, path.size());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(read_error(path, 100, ""), path + ": is a socket, not a file");
  close(fd);
}

TEST(ReadBoundedFile, MissingLoopingAndUnreadablePathsAreNamed) {
  const fs::path d = fresh_dir("missing");
  const std::string missing = (d / "nope.csv").string();
  EXPECT_EQ(read_error(missing, 100, "reference.file"),
            "reference.file: names a file that does not exist (got '" + missing + "')");
  EXPECT_EQ(read_error(missing, 100, ""), missing + ": does not exist");
  fs::create_symlink(d / "b", d / "a");
  fs::create_symlink(d / "a", d / "b");
  EXPECT_EQ(read_error((d / "a").string(), 100, ""),
            (d / "a").string() + ": is a symbolic link loop");
  EXPECT_EQ(read_error("", 100, "base"), "base: is an empty file name (got '')");
  if (geteuid() != 0) {  // root reads a mode-000 file anyway
    write_file(d / "secret", "x");
    fs::permissions(d / "secret", fs::perms::none);
    EXPECT_EQ(read_error((d / "secret").string(), 100, ""),
              (d / "secret").string() + ": cannot be opened: Permission denied");
  }
}

TEST(ReadBoundedFile, AHugePathIsShortenedAndStaysOneLine) {
  const std::string path = "/no/such/" + std::string(5000, 'x') + "\n\x1b[31m";
  const std::string m = read_error(path, 100, "sweep.base");
  EXPECT_LT(m.size(), 400u);
  EXPECT_EQ(m.find('\n'), std::string::npos);
  EXPECT_EQ(m.find('\x1b'), std::string::npos);
  EXPECT_THAT(m, ::testing::HasSubstr("bytes)"));
}

// --- check_utf8 ----------------------------------------------------------------------------

struct Utf8Case {
  const char* what;
  std::string text;
  std::optional<std::size_t> error_at;
};

TEST(CheckUtf8, AcceptsWellFormedAndRefusesEveryIllFormedClass) {
  const Utf8Case cases[] = {
      {"ASCII", "name: e1a", std::nullopt},
      {"empty", "", std::nullopt},
      {"NUL is valid UTF-8", std::string("a\0b", 3), std::nullopt},
      {"2-byte U+00E9", "caf\xc3\xa9", std::nullopt},
      {"3-byte U+20AC", "\xe2\x82\xac", std::nullopt},
      {"U+D7FF, last before the surrogates", "\xed\x9f\xbf", std::nullopt},
      {"U+E000, first after the surrogates", "\xee\x80\x80", std::nullopt},
      {"4-byte U+1F600", "\xf0\x9f\x98\x80", std::nullopt},
      {"U+10FFFF, the last code point", "\xf4\x8f\xbf\xbf", std::nullopt},
      {"lone continuation", "ab\x80", 2},
      {"overlong '/' (C0 AF)", "x\xc0\xaf", 1},
      {"overlong C1 lead", "\xc1\xbf", 0},
      {"overlong 3-byte (E0 80 AF)", "\xe0\x80\xaf", 0},
      {"overlong 4-byte (F0 80 80 AF)", "\xf0\x80\x80\xaf", 0},
      {"high surrogate U+D800", "ok\xed\xa0\x80", 2},
      {"low surrogate U+DFFF", "\xed\xbf\xbf", 0},
      {"CESU-8 surrogate pair", "\xed\xa0\xbd\xed\xb8\x80", 0},
      {"above U+10FFFF (F4 90)", "\xf4\x90\x80\x80", 0},
      {"F5 lead", "\xf5\x80\x80\x80", 0},
      {"FF byte", "a\xff", 1},
      {"truncated 2-byte at end", "ab\xc3", 2},
      {"truncated 4-byte at end", "\xf0\x9f\x98", 0},
      {"lead followed by ASCII", "\xe2\x82x", 0},
  };
  for (const Utf8Case& c : cases) EXPECT_EQ(check_utf8(c.text), c.error_at) << c.what;
}

// --- one_line ------------------------------------------------------------------------------

TEST(OneLine, ReplacesEveryControlSeparatorOverrideAndInvalidByteWithOneQuestionMark) {
  EXPECT_EQ(one_line("a\nb\tc\rd\x1b[0m\x7f"), "a?b?c?d?[0m?");
  EXPECT_EQ(one_line(std::string("nul\0x", 5)), "nul?x");
  // C1 controls U+0080..U+009F (C2 80..C2 9F), e.g. U+0085 NEL and U+009B CSI.
  EXPECT_EQ(one_line("a\xc2\x85z\xc2\x9b"
                     "1m\xc2\x80\xc2\x9f"),
            "a?z?1m??");
  // U+00A0, the first character after C1, is printable and kept.
  EXPECT_EQ(one_line("\xc2\xa0"), "\xc2\xa0");
  // U+2028, U+2029 and the bidirectional overrides U+202E, U+2066.
  EXPECT_EQ(one_line("a\xe2\x80\xa8z\xe2\x80\xa9\xe2\x80\xae\xe2\x81\xa6"), "a?z???");
  // Invalid UTF-8: one '?' per byte that starts no well-formed sequence.
  EXPECT_EQ(one_line("x\xff\xc0\xaf\xed\xa0\x80y"), "x??????y");
  // Well-formed text is untouched.
  EXPECT_EQ(one_line("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"),
            "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80");
}

TEST(OneLine, ScenarioErrorMessagesPassThroughIt) {
  const ScenarioError e("name: bad\xc2\x85line\n");
  EXPECT_STREQ(e.what(), "name: bad?line?");
}

// --- shorten -------------------------------------------------------------------------------

TEST(Shorten, KeepsShortValuesAndCutsLongOnesAtACharacterBoundary) {
  EXPECT_EQ(shorten("abc", 3), "abc");
  EXPECT_EQ(shorten("abcd", 3), "abc... (4 bytes)");
  EXPECT_EQ(shorten(std::string(10u << 20, '9')), std::string(60, '9') + "... (10485760 bytes)");
  // "\xc3\xa9" (U+00E9) straddles the cut at 2: it is dropped whole, never halved.
  EXPECT_EQ(shorten("a\xc3\xa9z", 2), "a... (4 bytes)");
  std::string euros;
  for (int i = 0; i < 40; ++i) euros += "\xe2\x82\xac";
  const std::string cut = shorten(euros, 61);
  EXPECT_EQ(cut.substr(0, 60), euros.substr(0, 60));
  EXPECT_EQ(check_utf8(cut), std::nullopt) << cut;
}

// --- checked_integer -----------------------------------------------------------------------

TEST(CheckedInteger, AcceptsOnlyFiniteIntegralInRangeValues) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(checked_integer<int>(42.0), 42);
  EXPECT_EQ(checked_integer<int>(-0.0), 0);
  EXPECT_EQ(checked_integer<int>(double(INT_MAX)), INT_MAX);
  EXPECT_EQ(checked_integer<int>(double(INT_MIN)), INT_MIN);
  EXPECT_EQ(checked_integer<int>(double(INT_MAX) + 1), std::nullopt);
  EXPECT_EQ(checked_integer<int>(double(INT_MIN) - 1), std::nullopt);
  EXPECT_EQ(checked_integer<int>(0.5), std::nullopt);
  EXPECT_EQ(checked_integer<int>(1e300), std::nullopt);
  EXPECT_EQ(checked_integer<int>(-1e300), std::nullopt);
  EXPECT_EQ(checked_integer<int>(inf), std::nullopt);
  EXPECT_EQ(checked_integer<int>(-inf), std::nullopt);
  EXPECT_EQ(checked_integer<int>(nan), std::nullopt);
  // 2^63 - 1 is not a double: 2^63 is the first value out of range, 2^63 - 1024 the last in.
  EXPECT_EQ(checked_integer<std::int64_t>(9223372036854775807.0), std::nullopt);
  EXPECT_EQ(checked_integer<std::int64_t>(9223372036854774784.0), 9223372036854774784LL);
  EXPECT_EQ(checked_integer<std::int64_t>(-9223372036854775808.0), INT64_MIN);
  EXPECT_EQ(checked_integer<std::uint64_t>(-1.0), std::nullopt);
  EXPECT_EQ(checked_integer<std::uint64_t>(18446744073709551616.0), std::nullopt);
  EXPECT_EQ(checked_integer<std::uint8_t>(255.0), 255);
  EXPECT_EQ(checked_integer<std::uint8_t>(256.0), std::nullopt);
  EXPECT_EQ(checked_integer<std::size_t>(4.0), 4u);
}

// --- closest_name ---------------------------------------------------------------------------

TEST(ClosestName, IsTheNearestNameWithinTwoEditsElseNothing) {
  const std::vector<std::string> names{"simulate", "sweep", "show", "scenarios"};
  EXPECT_EQ(closest_name("simulat", names), "simulate");  // one deletion
  EXPECT_EQ(closest_name("swepe", names), "sweep");       // two substitutions
  EXPECT_EQ(closest_name("shw", names), "show");
  EXPECT_EQ(closest_name("sweep", names), "sweep");  // distance 0 is the closest of all
  // Three edits from every name: no suggestion.
  EXPECT_EQ(closest_name("plotx", names), std::nullopt);
  EXPECT_EQ(closest_name("", names), std::nullopt);  // 4 or more from each
  EXPECT_EQ(closest_name("x", {}), std::nullopt);
  // Equally close names: the first listed wins ("sho" is one edit from "show" and from "shoe").
  EXPECT_EQ(closest_name("sho", {"show", "shoe"}), "show");
  EXPECT_EQ(closest_name("sho", {"shoe", "show"}), "shoe");
  // A closer later name beats an earlier one: "sweeps" is 2 from "sweepers", 1 from "sweep".
  EXPECT_EQ(closest_name("sweeps", {"sweepers", "sweep"}), "sweep");
}

// --- checked_periods -----------------------------------------------------------------------

TEST(CheckedPeriods, IsRoundedQuotientWithinOneAndMax) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(checked_periods(40, 0.01, 1'000'000), 4000);
  EXPECT_EQ(checked_periods(0.0149, 0.01, 100), 1);       // 1.49 periods round to 1
  EXPECT_EQ(checked_periods(100, 0.01, 10'000), 10'000);  // max itself is allowed
  EXPECT_EQ(checked_periods(100.01, 0.01, 10'000), std::nullopt);
  // A duration far below the period is no run at all, not a run of zero periods.
  EXPECT_EQ(checked_periods(0.004, 0.01, 100), std::nullopt);
  EXPECT_EQ(checked_periods(0, 0.01, 100), std::nullopt);
  EXPECT_EQ(checked_periods(-5, 0.01, 100), std::nullopt);
  // Quotients beyond long, infinite or NaN (lround would return garbage here).
  EXPECT_EQ(checked_periods(1e300, 1e-300, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(1e308, 1e-10, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(inf, 0.01, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(10, inf, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(nan, 0.01, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(10, nan, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(10, 0, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(10, -0.01, LONG_MAX), std::nullopt);
  EXPECT_EQ(checked_periods(10, 5e-324, LONG_MAX), std::nullopt);  // quotient overflows to inf
}

}  // namespace
