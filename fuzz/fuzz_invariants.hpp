// What every control step must satisfy whatever it was fed; a breach aborts the fuzzer run.
#pragma once

#include <ntrailer/core/cascade.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ntrailer::fuzz {

[[noreturn]] inline void breach(const char* what) {
  std::fprintf(stderr, "invariant broken: %s\n", what);
  std::abort();
}

template <typename Scalar>
void check_step(const TractorParams<Scalar>& t, const ControlOutput<Scalar>& c) {
  using std::abs;
  if (!c.command.allFinite()) breach("command not finite");
  if (!(std::isfinite(c.wheels.right) && std::isfinite(c.wheels.left))) breach("wheels not finite");
  if (t.has_wheel_limit() &&
      !(abs(c.wheels.right) <= t.max_wheel_speed && abs(c.wheels.left) <= t.max_wheel_speed))
    breach("wheel speed above omega_w,max");
  const WheelSpeeds<Scalar> w = wheel_speeds(t, c.command);
  if (!(w.right == c.wheels.right && w.left == c.wheels.left)) breach("wheels != T^-1 command");
  if (c.status != ControlStatus::ok && !(c.command[0] == 0 && c.command[1] == 0))
    breach("non-zero command with a non-ok status");
  if (!(c.scale >= 0 && c.scale <= 1)) breach("k_s outside [0, 1]");
}

}  // namespace ntrailer::fuzz
