// A point of a planar reference curve with its time derivatives: what every trajectory kind
// returns from evaluate(t).
#pragma once

#include <ntrailer/core/types.hpp>

namespace ntrailer {

/// A point of a planar reference curve at time t: p_r, p_r', p_r'' [m, m/s, m/s^2].
template <typename Scalar>
struct CurvePoint {
  Vec2<Scalar> position{Vec2<Scalar>::Zero()};
  Vec2<Scalar> velocity{Vec2<Scalar>::Zero()};
  Vec2<Scalar> acceleration{Vec2<Scalar>::Zero()};
};

}  // namespace ntrailer
