// The tractor's wheel drives (Section 4.1: each motor behind a PI speed loop). Model: each wheel
// speed follows its command through a first-order lag,
//   omega_w' = (sat(k omega_w,cmd) - omega_w) / tau,
// with k the speed-error factor (a miscalibrated speed loop) and sat the drive's own speed
// limit. A PI speed loop on a DC motor whose electrical time constant is negligible closes to
// exactly this first-order response (the PI zero cancels the mechanical pole), with tau set by
// the PI gains; the paper gives neither the gains nor the motor data, so tau is the one
// parameter a user can identify from a step response. noexcept, no allocation.
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/types.hpp>

#include <algorithm>
#include <cmath>

namespace ntrailer {

/// Parameters of the two wheel drives.
template <typename Scalar>
struct ActuatorParams {
  bool enabled{false};
  Scalar time_constant{Scalar(0.02)};  ///< tau [s], >= 0 (0: the wheel follows at once)
  /// The drive's own limit |omega_w| [rad/s], > 0 (+infinity: none). Independent of the
  /// controller's omega_w,max, which the scaling of Eq. 38-40 respects.
  Scalar max_wheel_speed{Constants<Scalar>::infinity()};
  Scalar right_speed_factor{1};  ///< k_R > 0: actual / commanded steady-state speed
  Scalar left_speed_factor{1};   ///< k_L > 0
};

/// Checks tau >= 0, limit > 0, factors > 0, all finite but the limit.
template <typename Scalar>
CheckResult check_actuators(const ActuatorParams<Scalar>& a) noexcept {
  using std::isfinite;
  if (!isfinite(a.time_constant) || !(a.time_constant >= 0))
    return CheckResult::fail("actuators", -1, "time_constant", double(a.time_constant),
                             "must be a finite number >= 0");
  if (std::isnan(a.max_wheel_speed) || !(a.max_wheel_speed > 0))
    return CheckResult::fail("actuators", -1, "max_wheel_speed", double(a.max_wheel_speed),
                             "must be > 0");
  if (!isfinite(a.right_speed_factor) || !(a.right_speed_factor > 0))
    return CheckResult::fail("actuators", -1, "speed_factor.right", double(a.right_speed_factor),
                             "must be a finite number > 0");
  if (!isfinite(a.left_speed_factor) || !(a.left_speed_factor > 0))
    return CheckResult::fail("actuators", -1, "speed_factor.left", double(a.left_speed_factor),
                             "must be a finite number > 0");
  return CheckResult::pass();
}

/// The two wheel drives' state (their actual speeds) and their exact discrete-time update.
template <typename Scalar>
class WheelDrives {
 public:
  explicit WheelDrives(const ActuatorParams<Scalar>& p) noexcept : p_(p) {}

  /// Advances both wheels by h [s] under the command held constant and returns their mean
  /// speeds over [t, t + h] (what moves the vehicle), updating the actual speeds to t + h.
  /// Exact for the lag: with a = exp(-h / tau), target c and start w,
  /// w(t + h) = c + (w - c) a and mean = c + (w - c) tau (1 - a) / h.
  WheelSpeeds<Scalar> advance(const WheelSpeeds<Scalar>& command, Scalar h) noexcept {
    const Scalar cr = target(command.right, p_.right_speed_factor);
    const Scalar cl = target(command.left, p_.left_speed_factor);
    if (!(p_.time_constant > 0)) {
      speed_ = {cr, cl};
      return speed_;
    }
    using std::exp;
    const Scalar a = exp(-h / p_.time_constant);
    const Scalar m = p_.time_constant * (Scalar(1) - a) / h;
    const WheelSpeeds<Scalar> mean{cr + (speed_.right - cr) * m, cl + (speed_.left - cl) * m};
    speed_ = {cr + (speed_.right - cr) * a, cl + (speed_.left - cl) * a};
    return mean;
  }

  /// Actual wheel speeds [rad/s].
  const WheelSpeeds<Scalar>& speeds() const noexcept { return speed_; }
  void reset(const WheelSpeeds<Scalar>& s = {}) noexcept { speed_ = s; }
  const ActuatorParams<Scalar>& params() const noexcept { return p_; }

 private:
  Scalar target(Scalar command, Scalar factor) const noexcept {
    const Scalar c = factor * command;
    return std::clamp(c, -p_.max_wheel_speed, p_.max_wheel_speed);
  }
  ActuatorParams<Scalar> p_;
  WheelSpeeds<Scalar> speed_{};
};

}  // namespace ntrailer
