// Parameter checks that never allocate and never throw, so that they run on a microcontroller,
// plus the one formatting helper that turns a failed check into the project's error line:
// "<path>: <rule> (got <value>)".
#pragma once

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#define NTRAILER_HAS_EXCEPTIONS 1
#else
#define NTRAILER_HAS_EXCEPTIONS 0
#endif

namespace ntrailer {

/// The outcome of checking one set of parameters. On failure it names the field (a path such as
/// "trailers[1].hitch_offset" is `group`, `index` and `member`), the offending value and the rule.
struct CheckResult {
  bool ok{true};
  const char* group{""};   ///< e.g. "tractor", "trailers", "controller"
  int index{-1};           ///< element of `group`, or -1 when it is not an array
  const char* member{""};  ///< e.g. "hitch_offset"
  double value{0};         ///< the rejected value
  const char* rule{""};    ///< e.g. "must be > 0"

  static constexpr CheckResult pass() noexcept { return {}; }
  static constexpr CheckResult fail(const char* group, int index, const char* member, double value,
                                    const char* rule) noexcept {
    return {false, group, index, member, value, rule};
  }
  explicit constexpr operator bool() const noexcept { return ok; }
};

/// Shortest text that reads back as the same double ("0", "-0.008", "1e+300", "nan").
inline std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, res.ptr);
}

/// "prefix.group[index].member", without the parts that are empty.
inline std::string check_path(const CheckResult& check, const std::string& prefix = "") {
  std::string path = prefix;
  if (*check.group) path += check.group;
  if (check.index >= 0) path += "[" + std::to_string(check.index) + "]";
  if (*check.member) {
    if (!path.empty() && path.back() != '.') path += ".";
    path += check.member;
  }
  return path;
}

/// The whole error line: "prefix.group[index].member: rule (got value)".
inline std::string check_message(const CheckResult& check, const std::string& prefix = "") {
  return check_path(check, prefix) + ": " + check.rule + " (got " + format_number(check.value) +
         ")";
}

}  // namespace ntrailer
