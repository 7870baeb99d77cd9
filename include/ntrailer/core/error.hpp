// The one error type of the library, and how a failed parameter check becomes one.
//
// Every exception the library throws is an ntrailer::Error (ScenarioError, SweepError,
// OutputError, RunDirError, PathError, ConfigurationError, LifecycleError, InvalidParameter derive
// from it), so a caller catches once and reads the parts as data: the key path, the rule, the
// value shown and the kind, which tells bad input from a failure of the system.
//
// Layering: this is the only core header that uses strings or exceptions, and it does so only
// where exceptions exist (NTRAILER_HAS_EXCEPTIONS, core/check.hpp). It is in the core because the
// core's validating constructors (Vehicle, CascadedVfoController) throw InvalidParameter and the
// core is header-only (ntrailer::core links nothing): the thrown type must be complete here, and
// the core includes nothing from the layers above it. Built with -fno-exceptions (the firmware),
// this header defines only detail::raise and detail::raise_invalid_input, which abort; there the
// non-throwing create() functions are the way to build a vehicle or a controller.
#pragma once

#include <ntrailer/core/check.hpp>

#include <algorithm>
#include <cstdlib>

#if NTRAILER_HAS_EXCEPTIONS
#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#endif

namespace ntrailer {

#if NTRAILER_HAS_EXCEPTIONS

/// What kind of failure an Error reports; it decides the command-line tool's exit code.
enum class ErrorKind : unsigned char {
  /// Bad input: a scenario, sweep, path or parameter breaks a rule; what() begins with the key
  /// path or the input file's name (`ntrailer` exits 2 and prints the line as it is).
  invalid_input,
  /// A request refused as given: an earlier run's files without --force, a run directory that
  /// lacks its files, options that exclude each other (`ntrailer` exits 2). Fixing the command
  /// line fixes it.
  refused,
  /// The system failed: a file or directory that cannot be read or written, a process that
  /// cannot be started (`ntrailer` exits 1).
  io,
  /// A call that the object's state does not allow (a programming error; `ntrailer` exits 1).
  logic,
};

constexpr const char* to_string(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::invalid_input:
      return "invalid_input";
    case ErrorKind::refused:
      return "refused";
    case ErrorKind::io:
      return "io";
    case ErrorKind::logic:
      return "logic";
  }
  return "unknown";
}

/// The base of every exception the library throws. what() is one line; where the error is about
/// a key it reads "<key_path>: <rule> (got <got>)" and the three parts are also kept as data.
///
/// Built from parts, the message is "key_path: rule (got got)", leaving out "key_path: " when the
/// key path is empty and " (got got)" when `got` is empty. Built from one message, the parts are
/// read back from it when it has exactly that shape with a key path free of blanks (the text up
/// to the first ": ", the text up to the last " (got ", the text up to the final ")"); otherwise
/// the parts are empty and what() is the whole story. Copying never throws (the parts are
/// shared).
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& key_path, const std::string& rule,
        const std::string& got)
      : std::runtime_error(compose(key_path, rule, got)),
        parts_(std::make_shared<const Parts>(Parts{kind, key_path, rule, got})) {}
  Error(ErrorKind kind, const std::string& message)
      : std::runtime_error(message), parts_(std::make_shared<const Parts>(parse(kind, message))) {}

  ErrorKind kind() const noexcept { return parts_->kind; }
  /// e.g. "vehicle.trailers[1].hitch_offset"; empty when the error is not about a key.
  const std::string& key_path() const noexcept { return parts_->key_path; }
  /// e.g. "must be non-zero for a non-standard N-trailer"; empty when not about a key.
  const std::string& rule() const noexcept { return parts_->rule; }
  /// The value shown, as the message quotes it (e.g. "0", "'kp'"); empty when none is shown.
  const std::string& got() const noexcept { return parts_->got; }

 protected:
  /// A message and its parts, each given (for a subclass whose message has its own shape).
  Error(ErrorKind kind, const std::string& message, const std::string& key_path,
        const std::string& rule, const std::string& got)
      : std::runtime_error(message),
        parts_(std::make_shared<const Parts>(Parts{kind, key_path, rule, got})) {}

 private:
  struct Parts {
    ErrorKind kind;
    std::string key_path, rule, got;
  };

  static std::string compose(const std::string& key_path, const std::string& rule,
                             const std::string& got) {
    std::string s = key_path.empty() ? rule : key_path + ": " + rule;
    if (!got.empty()) s += " (got " + got + ")";
    return s;
  }

  static Parts parse(ErrorKind kind, const std::string& m) {
    const std::size_t colon = m.find(": ");
    const std::size_t open = m.rfind(" (got ");
    if (colon == 0 || colon == std::string::npos || open == std::string::npos ||
        open <= colon + 2 || m.back() != ')' || m.find_first_of(" \t", 0) < colon)
      return {kind, {}, {}, {}};
    return {kind, m.substr(0, colon), m.substr(colon + 2, open - colon - 2),
            m.substr(open + 6, m.size() - open - 7)};
  }

  std::shared_ptr<const Parts> parts_;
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

/// Thrown by constructors that validate (vehicle, controller) when a parameter breaks its rule
/// (ErrorKind::invalid_input). what() is the project's error line, e.g.
/// "trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)".
class InvalidParameter : public Error {
 public:
  explicit InvalidParameter(const CheckResult& check, const std::string& prefix = "")
      : Error(ErrorKind::invalid_input, check_message(check, prefix), check_path(check, prefix),
              check.rule, format_number(check.value)),
        check_(check) {}
  /// From parts; check() is then a failed check that names no field (value NaN).
  InvalidParameter(const std::string& key_path, const std::string& rule, const std::string& got)
      : Error(ErrorKind::invalid_input, key_path, rule, got),
        check_(CheckResult::fail("", -1, "", std::nan(""), "")) {}
  /// The failed check this was built from (its strings are static: rules and field names).
  const CheckResult& check() const noexcept { return check_; }

 private:
  CheckResult check_;
};

namespace detail {
/// Reports a failed check from a validating constructor: throws InvalidParameter.
[[noreturn]] inline void raise(const CheckResult& check) {
  throw InvalidParameter(check);
}
/// Reports bad input that a layer above the core finds in a constructor (a reference's knots,
/// a trajectory's segments): throws Error(invalid_input, message).
[[noreturn]] inline void raise_invalid_input(const std::string& message) {
  throw Error(ErrorKind::invalid_input, message);
}
}  // namespace detail

/// The name in `names` (any range of strings) closest to `name` within two edits (Levenshtein
/// distance 1 or 2; the first of equally close ones), for "did you mean"; nullopt when none is
/// that close. Every layer's messages use it (the path follower's parameters, the scenario's keys).
/// A braced list of names is an std::initializer_list (declared by the string header).
template <typename Names = std::initializer_list<std::string>>
std::optional<std::string> closest_name(std::string_view name, const Names& names) {
  const std::string* best = nullptr;
  std::size_t best_d = 3;
  for (const std::string& n : names) {
    // Levenshtein distance, one row at a time.
    const std::string_view b = n;
    const std::unique_ptr<std::size_t[]> row(new std::size_t[b.size() + 1]);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= name.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        const std::size_t sub = diag + (name[i - 1] == b[j - 1] ? 0 : 1);
        row[j] = std::min(std::min(row[j] + 1, row[j - 1] + 1), sub);
        diag = up;
      }
    }
    if (row[b.size()] < best_d) best_d = row[b.size()], best = &n;
  }
  if (!best) return std::nullopt;
  return *best;
}

#else  // no exceptions (-fno-exceptions firmware)

namespace detail {
/// Reports a failed check from a validating constructor. Without exceptions there is nothing to
/// report it with: this aborts. Use the non-throwing create() functions instead.
[[noreturn]] inline void raise(const CheckResult&) noexcept {
  std::abort();
}
/// The same for raise_invalid_input (the message, a string the caller built, is not read), so
/// that the layers above the core compile without exceptions too (the guarded firmware image).
template <typename Message>
[[noreturn]] inline void raise_invalid_input(const Message&) noexcept {
  std::abort();
}
}  // namespace detail

#endif  // NTRAILER_HAS_EXCEPTIONS

}  // namespace ntrailer
