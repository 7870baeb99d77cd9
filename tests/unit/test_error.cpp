// The one error type (core/error.hpp): every class the library throws is an ntrailer::Error with
// its kind, what() is the one-line message, and the key path, rule and value are data.
#include <ntrailer/core/error.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/plotting.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/io/sweep.hpp>
#include <ntrailer/path/controller_interface.hpp>
#include <ntrailer/path/path.hpp>

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

namespace {

using ntrailer::Error;
using ntrailer::ErrorKind;

static_assert(std::is_nothrow_copy_constructible_v<Error>, "an exception's copy must not throw");
static_assert(std::is_base_of_v<std::exception, Error>);
static_assert(std::is_base_of_v<Error, ntrailer::InvalidParameter>);
static_assert(std::is_base_of_v<Error, ntrailer::ScenarioError>);
static_assert(std::is_base_of_v<Error, ntrailer::SweepError>);
static_assert(std::is_base_of_v<Error, ntrailer::OutputError>);
static_assert(std::is_base_of_v<Error, ntrailer::RunDirError>);
static_assert(std::is_base_of_v<Error, ntrailer::PathError>);
static_assert(std::is_base_of_v<Error, ntrailer::ConfigurationError>);
static_assert(std::is_base_of_v<Error, ntrailer::LifecycleError>);

void expect_parts(const Error& e, const std::string& key_path, const std::string& rule,
                  const std::string& got) {
  EXPECT_EQ(e.key_path(), key_path) << e.what();
  EXPECT_EQ(e.rule(), rule) << e.what();
  EXPECT_EQ(e.got(), got) << e.what();
}

TEST(Error, FromPartsTheMessageIsKeyPathRuleAndValue) {
  const Error e(ErrorKind::invalid_input, "vehicle.trailers[1].hitch_offset",
                "must be non-zero for a non-standard N-trailer", "0");
  EXPECT_STREQ(e.what(),
               "vehicle.trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer "
               "(got 0)");
  expect_parts(e, "vehicle.trailers[1].hitch_offset",
               "must be non-zero for a non-standard N-trailer", "0");
  EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
  // Empty parts are left out of the message.
  EXPECT_STREQ(Error(ErrorKind::io, "", "disk full", "").what(), "disk full");
  EXPECT_STREQ(Error(ErrorKind::io, "out", "cannot be created", "").what(),
               "out: cannot be created");
  EXPECT_STREQ(Error(ErrorKind::io, "", "too many", "3").what(), "too many (got 3)");
}

TEST(Error, FromOneMessageThePartsAreReadBackWhereItHasTheirShape) {
  // "<key>: <rule> (got <value>)": the key up to the first ": ", the value in the last "(got".
  const Error e(ErrorKind::invalid_input,
                "reference.path.waypoints[2]: must lie at least 0.001 m from waypoints[1] "
                "(min_spacing) (got a distance of 0 m)");
  expect_parts(e, "reference.path.waypoints[2]",
               "must lie at least 0.001 m from waypoints[1] (min_spacing)", "a distance of 0 m");
  expect_parts(Error(ErrorKind::invalid_input,
                     "controller.kp: is not a known key; did you mean 'k_p'? (got 'kp')"),
               "controller.kp", "is not a known key; did you mean 'k_p'?", "'kp'");
  // Other shapes: the parts stay empty, what() is the whole message.
  for (const char* m : {"scenarios/x.yaml: cannot be opened", "disk full", "a b: c (got 1)",
                        ": c (got 1)", "k: (got 1)", "k: rule (got 1) and more"}) {
    const Error other(ErrorKind::io, m);
    EXPECT_STREQ(other.what(), m);
    expect_parts(other, "", "", "");
  }
}

TEST(Error, EveryClassHasItsKindAndKeepsItsMessage) {
  const ntrailer::CheckResult check =
      ntrailer::CheckResult::fail("trailers", 1, "hitch_offset", 0.0, "must be non-zero");
  const ntrailer::InvalidParameter p(check, "vehicle.");
  EXPECT_STREQ(p.what(), "vehicle.trailers[1].hitch_offset: must be non-zero (got 0)");
  expect_parts(p, "vehicle.trailers[1].hitch_offset", "must be non-zero", "0");
  EXPECT_EQ(p.kind(), ErrorKind::invalid_input);
  EXPECT_STREQ(p.check().member, "hitch_offset");
  const ntrailer::InvalidParameter from_parts("k_a", "must be > 0", "-1");
  EXPECT_STREQ(from_parts.what(), "k_a: must be > 0 (got -1)");
  EXPECT_FALSE(from_parts.check().ok);

  EXPECT_EQ(ntrailer::ScenarioError("x").kind(), ErrorKind::invalid_input);
  EXPECT_EQ(ntrailer::SweepError("x").kind(), ErrorKind::invalid_input);
  EXPECT_EQ(ntrailer::PathError("x").kind(), ErrorKind::invalid_input);
  EXPECT_EQ(ntrailer::ConfigurationError("x").kind(), ErrorKind::invalid_input);
  EXPECT_EQ(ntrailer::RunDirError("x").kind(), ErrorKind::refused);
  EXPECT_EQ(ntrailer::OutputError("x").kind(), ErrorKind::io);
  EXPECT_EQ(ntrailer::OutputError(ErrorKind::refused, "x").kind(), ErrorKind::refused);
  EXPECT_EQ(ntrailer::LifecycleError("x").kind(), ErrorKind::logic);
}

TEST(Error, ScenarioAndSweepErrorsStayOneLineFromPartsToo) {
  const ntrailer::ScenarioError s("name", "must be one line", "'a\nb'");
  EXPECT_STREQ(s.what(), "name: must be one line (got 'a?b')");
  EXPECT_EQ(s.got(), "'a?b'");
  EXPECT_STREQ(ntrailer::SweepError("x\ty: bad\n").what(), "x?y: bad?");
}

TEST(Error, OneCatchSeesEveryClass) {
  auto kind_of = [](auto&& thrower) {
    try {
      thrower();
    } catch (const Error& e) {
      return std::string(ntrailer::to_string(e.kind())) + ": " + e.what();
    }
    return std::string("nothing thrown");
  };
  EXPECT_EQ(kind_of([] { throw ntrailer::PathError("waypoints", "must list 2", "1"); }),
            "invalid_input: waypoints: must list 2 (got 1)");
  EXPECT_EQ(kind_of([] { throw ntrailer::OutputError("out: cannot be created: Not a directory"); }),
            "io: out: cannot be created: Not a directory");
  EXPECT_EQ(kind_of([] { throw ntrailer::LifecycleError("activate: already active"); }),
            "logic: activate: already active");
}

}  // namespace
