// Input helpers for everything a user hands the library: files named by a scenario, a sweep or
// the command line, the text they hold, and the numbers that become sizes. One reader, one UTF-8
// rule, one message sanitiser and one checked conversion, so every layer refuses the same
// inputs with the same kind of message.
#pragma once

#include <ntrailer/core/error.hpp>

#include <cmath>
#include <cstddef>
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

}  // namespace ntrailer
