// Helpers shared by the subcommands.
#include "commands.hpp"

#include <ntrailer/io/input.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

namespace ntrailer::cli {

namespace {

// "%g" of v, for ranges in messages.
std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

CLI::Validator finite_range(double lo, double hi, bool open_below, bool integer) {
  const std::string range =
      std::string(open_below ? "(" : "[") + shortest(lo) + ", " + shortest(hi) + "]";
  const std::string what = integer ? "a whole number" : "a finite number";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        const bool ok = CLI::detail::lexical_cast(text, v) && std::isfinite(v) && v <= hi &&
                        (open_below ? v > lo : v >= lo) && (!integer || v == std::trunc(v));
        if (ok) return "";
        return "must be " + what + " in " + range + " (got '" + ntrailer::shorten(text) + "')";
      },
      "NUMBER in " + range);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void print_warnings(const Scenario& sc) {
  for (const std::string& w : sc.warnings) std::cerr << "warning: " << w << "\n";
}

}  // namespace ntrailer::cli
