// Parameter checks that never allocate and never throw, so that they run on a microcontroller.
// A failed check becomes the project's error line "<path>: <rule> (got <value>)" and an
// InvalidParameter in core/error.hpp, where exceptions exist.
#pragma once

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

}  // namespace ntrailer
