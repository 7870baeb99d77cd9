// What a control step reports besides its command.
#pragma once

namespace ntrailer {

/// Outcome of one control step. The command is always finite; it is zero for every status but
/// `ok`.
enum class ControlStatus : unsigned char {
  ok = 0,             ///< a command was computed (it may have been scaled: see `saturated`)
  goal_reached,       ///< set-point task within precision, ||W e|| <= delta (Eq. 43): u_0 = 0
  invalid_input,      ///< a non-finite measurement or reference: u_0 = 0
  numerical_failure,  ///< the command came out non-finite (e.g. overflow along the chain): u_0 = 0
};

/// Lower-case name of a status, as written in trajectory.csv ("ok", "goal_reached", ...).
constexpr const char* to_string(ControlStatus s) noexcept {
  switch (s) {
    case ControlStatus::ok:
      return "ok";
    case ControlStatus::goal_reached:
      return "goal_reached";
    case ControlStatus::invalid_input:
      return "invalid_input";
    case ControlStatus::numerical_failure:
      return "numerical_failure";
  }
  return "unknown";
}

}  // namespace ntrailer
