// A body's shape for planning and collision checks (vehicle.tractor.footprint,
// vehicle.trailers[i].footprint).
#pragma once

namespace ntrailer {

/// A body's shape: a rectangle in the body's frame around its axle midpoint (the tractor's wheel
/// axle, a trailer's axle), `front` ahead of it along the heading, `rear` behind it, `width`
/// across (centred). front + rear > 0, width > 0.
struct Footprint {
  double front{0};  ///< [m]
  double rear{0};   ///< [m]
  double width{0};  ///< [m]
};

}  // namespace ntrailer
