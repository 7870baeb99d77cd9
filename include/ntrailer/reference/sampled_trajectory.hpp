// A timed trajectory given by samples (t, x, y), e.g. recorded or exported by a planner into a CSV
// file, made C2 (A2) by a cubic smoothing spline per coordinate. Admissibility (A1) holds for any
// C2 planar curve whose velocity does not vanish: theta_Nr follows from the velocity's direction
// (Eq. 15 inverted, see ReferenceSampler); the loader checks that the velocity does not vanish.
#pragma once

#include <ntrailer/reference/curve.hpp>
#include <ntrailer/reference/spline.hpp>

#include <vector>

namespace ntrailer {

template <typename Scalar>
class SampledTrajectory {
 public:
  SampledTrajectory() = default;

  /// x(t) and y(t) as smoothing splines with parameter `smoothing` (lambda [m^2 s^3], >= 0;
  /// 0 interpolates the samples). Throws Error (ErrorKind::invalid_input) on fewer than 2 samples,
  /// times that do not increase or a negative smoothing.
  SampledTrajectory(std::vector<Scalar> t, std::vector<Scalar> x, std::vector<Scalar> y,
                    Scalar smoothing = 0)
      : x_(CubicSpline<Scalar>::smooth(t, std::move(x), smoothing)),
        y_(CubicSpline<Scalar>::smooth(std::move(t), std::move(y), smoothing)),
        smoothing_(smoothing) {}

  CurvePoint<Scalar> evaluate(Scalar t) const noexcept {
    const SplinePoint<Scalar> px = x_.evaluate(t), py = y_.evaluate(t);
    CurvePoint<Scalar> p;
    p.position = {px.value, py.value};
    p.velocity = {px.d1, py.d1};
    p.acceleration = {px.d2, py.d2};
    return p;
  }

  const CubicSpline<Scalar>& x() const noexcept { return x_; }
  const CubicSpline<Scalar>& y() const noexcept { return y_; }
  Scalar smoothing() const noexcept { return smoothing_; }
  Scalar start_time() const noexcept { return x_.front(); }
  Scalar end_time() const noexcept { return x_.back(); }
  std::size_t sample_count() const noexcept { return x_.knot_count(); }

 private:
  CubicSpline<Scalar> x_, y_;
  Scalar smoothing_{0};
};

}  // namespace ntrailer
