// What the controller sees of a reference at one instant (Eq. 13-15), and the constant reference
// of the set-point task. The reference kinds themselves (curves, splines, paths) live in
// reference/; the real-time core needs only this sample.
#pragma once

#include <ntrailer/core/types.hpp>

#include <cmath>

namespace ntrailer {

/// What the controller needs of the reference at one instant.
template <typename Scalar>
struct ReferenceSample {
  Posture<Scalar> posture;  ///< q_Nr = [theta_Nr, x_Nr, y_Nr] (Eq. 13-14), theta continuous
  Vec2<Scalar> velocity{Vec2<Scalar>::Zero()};          ///< v_r* = [x_Nr', y_Nr'] (Eq. 31) [m/s]
  Vec2<Scalar> acceleration{Vec2<Scalar>::Zero()};      ///< (v_r*)' [m/s^2]
  Velocity<Scalar> unicycle{Velocity<Scalar>::Zero()};  ///< u_Nr = [omega_Nr, v_Nr] (Eq. 15)

  /// A constant posture (set-point task): zero velocity and acceleration.
  static ReferenceSample set_point(Scalar theta, Scalar x, Scalar y) noexcept {
    ReferenceSample s;
    s.posture = {theta, x, y};
    return s;
  }
};

/// A constant posture q_Nr (Eq. 13).
template <typename Scalar>
struct SetPoint {
  Posture<Scalar> posture;
};

/// The set-point task's reference as a sampler: the same sample at every instant (what
/// simulate_closed_loop needs of a reference, without the trajectory kinds of reference/).
template <typename Scalar>
class SetPointSampler {
 public:
  explicit SetPointSampler(const SetPoint<Scalar>& set_point) noexcept : set_point_(set_point) {}
  ReferenceSample<Scalar> sample(Scalar) const noexcept {
    ReferenceSample<Scalar> s;
    s.posture = set_point_.posture;
    return s;
  }

 private:
  SetPoint<Scalar> set_point_;
};

}  // namespace ntrailer
