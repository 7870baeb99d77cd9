// Input helpers for everything a user hands the library: files named by a scenario, a sweep or
// the command line, the text they hold, and the numbers that become sizes. One reader, one UTF-8
// rule, one message sanitiser and one checked conversion, so every layer refuses the same
// inputs with the same kind of message.
#pragma once

#include <ntrailer/core/error.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace ntrailer {

/// The contents of the regular file `path`, at most `max_bytes` long.
///
/// Refuses a directory, FIFO, socket or device without blocking (the file is opened with
/// O_NONBLOCK and checked with fstat before any read), and reads at most max_bytes + 1 bytes, so
/// /dev/zero or a huge file costs no more than the cap. Messages start with `key_path` ("<key
/// path>: names a directory, not a file (got '<path>')") or, when key_path is empty, with the
/// path ("<path>: is a directory, not a file"). Throws ScenarioError
/// (ntrailer/io/scenario.hpp).
std::string read_bounded_file(const std::string& path, std::size_t max_bytes,
                              const std::string& key_path);

/// The offset of the first byte of `text` that does not start a well-formed UTF-8 sequence
/// (RFC 3629: no overlong forms, no surrogates U+D800..U+DFFF, nothing above U+10FFFF, no
/// truncated sequence), or nullopt when all of it is UTF-8. NUL and control characters are
/// valid UTF-8; callers that refuse them check separately.
std::optional<std::size_t> check_utf8(std::string_view text) noexcept;

/// `s` as one printable line for a message: every C0 control (newline, tab, ESC...), DEL, C1
/// control (U+0080..U+009F), line or paragraph separator (U+2028, U+2029), bidirectional
/// override (U+202A..U+202E, U+2066..U+2069) and every byte that is not part of a well-formed
/// UTF-8 sequence becomes one '?'. Well-formed printable UTF-8 is kept as it is.
std::string one_line(std::string_view s);

/// Values longer than this many bytes are shortened in messages (see shorten()).
inline constexpr std::size_t kMaxQuotedBytes = 60;

/// `s` itself when it has at most `max_bytes` bytes; else its first `max_bytes` bytes (never
/// cutting a UTF-8 sequence), "..." and the full length: "abc... (10485760 bytes)".
std::string shorten(std::string_view s, std::size_t max_bytes = kMaxQuotedBytes);

/// Arguments (a path, a name given on the command line) are quoted at most this long.
inline constexpr std::size_t kMaxQuotedArgumentBytes = 200;

/// An error message as the one line a command prints: every occurrence of an argument longer
/// than kMaxQuotedArgumentBytes is shortened to that (shorten()), whatever layer quoted it whole,
/// then the line goes through one_line() and is cut at kMaxMessageBytes.
std::string error_line(std::string_view message, const std::vector<std::string>& arguments);

/// The longest message error_line() returns (bytes, before its shortening note).
inline constexpr std::size_t kMaxMessageBytes = 900;

// closest_name ("did you mean"): core/error.hpp, for every layer.

/// `v` as an `Int` when it is finite, integral and within Int's range; else nullopt. The only
/// way a double from an input becomes an integer (a plain cast of an out-of-range double is
/// undefined behaviour).
template <class Int>
std::optional<Int> checked_integer(double v) noexcept {
  static_assert(std::is_integral_v<Int> && !std::is_same_v<Int, bool>, "an integer type");
  // [lo, hi): lo = min() exactly (0 or -2^digits), hi = 2^digits, both exact in double, where
  // max() itself may not be (2^63 - 1 rounds up to 2^63).
  constexpr double lo = static_cast<double>(std::numeric_limits<Int>::min());
  const double hi = std::ldexp(1.0, std::numeric_limits<Int>::digits);
  if (!std::isfinite(v) || v != std::trunc(v) || v < lo || v >= hi) return std::nullopt;
  return static_cast<Int>(v);
}

/// K = round(duration / period), the number of control periods of a run, when duration and
/// period are finite, period > 0 and 1 <= K <= max; else nullopt (a quotient too large, not a
/// number, or below half a period).
std::optional<long> checked_periods(double duration, double period, long max) noexcept;

// ---- Files we wrote ourselves, read back (runs.csv, shard.json, aggregate.json) ---------------
// They are input like any other: read bounded, cell by cell with strict rules. The cell parsers
// take the whole cell (no blanks, no trailing text) and return nullopt for anything else; the
// caller names the file, the line, the column and the rule.

/// A finite decimal number as the library writes it (format_number: "-0.008", "1e+300",
/// "5e-324"): an optional '-', digits with an optional fraction, an optional exponent. Refuses
/// "nan", "inf", "1.01garbage", " 1", "+1", "0x10", "" (nullopt).
std::optional<double> parse_number_cell(std::string_view cell) noexcept;

/// A decimal integer in [lo, hi] as std::to_string writes it: an optional '-' then digits, no
/// leading zero (except "0" itself), no '+', no blank; else nullopt.
std::optional<long long> parse_integer_cell(std::string_view cell, long long lo,
                                            long long hi) noexcept;

/// The same for an unsigned 64-bit integer (a seed): digits only, no leading zero.
std::optional<std::uint64_t> parse_unsigned_cell(std::string_view cell) noexcept;

/// "0" -> false, "1" -> true; else nullopt.
std::optional<bool> parse_flag_cell(std::string_view cell) noexcept;

/// FNV-1a (64 bits) of `bytes` as 16 lowercase hex digits: the content hash of an input file in a
/// sweep's fingerprint (it detects an edit, it is not a cryptographic digest).
std::string content_hash(std::string_view bytes);

/// While one is alive, every file read_bounded_file reads on this thread is recorded (path as
/// given, content hash), once per path, in the order first read; logs nest (the innermost
/// records). A sweep opens one around loading its base so that its fingerprint covers every data
/// file (CSV samples, waypoints) the runs read.
class FileReadLog {
 public:
  struct Entry {
    std::string path;
    std::string hash;  ///< content_hash of the bytes read
  };
  FileReadLog() noexcept;
  ~FileReadLog();
  FileReadLog(const FileReadLog&) = delete;
  FileReadLog& operator=(const FileReadLog&) = delete;
  const std::vector<Entry>& entries() const noexcept { return entries_; }
  /// Records a read (called by read_bounded_file; public for other bounded readers).
  static void note(const std::string& path, std::string_view bytes);

 private:
  FileReadLog* previous_;
  std::vector<Entry> entries_;
};

/// A regular file read line by line within caps, for files too large to hold whole: the same
/// refusals as read_bounded_file (a directory, FIFO, socket or device refused before any read,
/// never a hang), at most `max_bytes` in all and `max_line_bytes` per line. Messages are
/// "<path>: <rule>" or "<path>:<line>: <rule>", thrown as ScenarioError.
class BoundedLineReader {
 public:
  BoundedLineReader(const std::string& path, std::size_t max_bytes, std::size_t max_line_bytes);
  ~BoundedLineReader();
  BoundedLineReader(const BoundedLineReader&) = delete;
  BoundedLineReader& operator=(const BoundedLineReader&) = delete;
  /// The next line without its '\n' (a final line without one included); false at the end.
  bool next(std::string& line);
  /// The number of the line next() returned last (1-based).
  std::size_t line_number() const noexcept { return line_; }
  const std::string& path() const noexcept { return path_; }

 private:
  bool fill();
  std::string path_;
  int fd_{-1};
  std::size_t max_bytes_, max_line_bytes_, total_{0}, line_{0}, pos_{0};
  std::string buffer_;
  bool eof_{false};
};

}  // namespace ntrailer
