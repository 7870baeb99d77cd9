// What the LQR and pure-pursuit constructors check alike: the predicates of their parameter
// rules, and the run's control period and the stop rule's w and delta (Eq. 17, 43), with the
// scenario's key paths in the messages.
#pragma once

#include <ntrailer/core/error.hpp>

#include <cmath>

namespace ntrailer::detail {

inline bool finite_positive(double x) {
  return std::isfinite(x) && x > 0;
}
inline bool finite_nonnegative(double x) {
  return std::isfinite(x) && x >= 0;
}

/// Throws InvalidParameter naming simulation.control_period, controller.w or controller.delta.
inline void check_period_and_stop_rule(double control_period, double w, double delta) {
  if (!finite_positive(control_period))
    throw InvalidParameter("simulation.control_period", "must be a finite number > 0",
                           format_number(control_period));
  if (!(std::isfinite(w) && w > 0 && w <= 1))
    throw InvalidParameter("controller.w", "must lie in (0, 1] (Eq. 17)", format_number(w));
  if (!finite_nonnegative(delta))
    throw InvalidParameter("controller.delta", "must be a finite number >= 0",
                           format_number(delta));
}

}  // namespace ntrailer::detail
