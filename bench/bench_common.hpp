// Shared set-up of the benchmarks: vehicles and controllers for any N, mid-manoeuvre inputs, and
// the trig floor, the sines, cosines, arctangent and square root a step cannot avoid.
#pragma once

#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/reference/reference.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace ntrailer::bench {

/// Trailer counts of every per-N benchmark.
inline constexpr int kTrailerCounts[] = {1, 2, 3, 5, 10, 20, 50, 100};

/// The paper's vehicle (E2A dimensions, omega_w,max = 6 rad/s) with n trailers.
template <typename Scalar, int N>
Vehicle<Scalar, N> e2a_vehicle(int n) {
  const TractorParams<Scalar> tractor{Scalar(0.0293), Scalar(0.15), Scalar(6)};
  std::vector<TrailerParams<Scalar>> trailers(n, {Scalar(0.229), Scalar(0.048)});
  return Vehicle<Scalar, N>(tractor, trailers);
}

/// E2A's controller (set-point, backward).
template <typename Scalar>
ControllerParams<Scalar> e2a_controller() {
  ControllerParams<Scalar> c;
  c.vfo.task = Task::set_point;
  c.vfo.k_a = 2;
  c.vfo.k_p = 1;
  c.vfo.eta = Scalar(0.8);
  c.vfo.sigma = -1;
  c.vfo.epsilon = Scalar(0.01);
  c.w = Scalar(0.0316227766016838);
  c.delta = Scalar(0.02);
  return c;
}

/// Mid-manoeuvre joint angles: small, of both signs, all different [rad].
template <typename Scalar, int N>
JointVector<Scalar, N> sample_joints(int n) {
  JointVector<Scalar, N> beta(n);
  for (int i = 0; i < n; ++i) beta[i] = Scalar(0.3 * std::sin(1.7 * i + 0.4));
  return beta;
}

/// count sine-cosine pairs, summed so that none can be dropped.
template <typename Scalar>
inline Scalar trig_floor_pairs(const Scalar* angles, int count) noexcept {
  using std::cos;
  using std::sin;
  Scalar acc = 0;
  for (int i = 0; i < count; ++i) {
    const Scalar a = angles[i];
    acc += cos(a) * sin(a);
  }
  return acc;
}

/// The trig floor of one control step for n trailers: n + 1 sine-cosine pairs (count = n + 1),
/// one atan2 and one sqrt, on the step's own inputs (the joint angles and theta_N; h* for atan2).
template <typename Scalar>
inline Scalar trig_floor(const Scalar* angles, int count, Scalar y, Scalar x) noexcept {
  using std::atan2;
  using std::sqrt;
  return atan2(y, x) + sqrt(x * x + y * y) + trig_floor_pairs(angles, count);
}

/// A scenario's vehicle (double, N at run time) at another scalar type and N.
template <typename Scalar, int N>
Vehicle<Scalar, N> convert_vehicle(const Vehicle<double>& v) {
  const TractorParams<double>& t = v.tractor();
  std::vector<TrailerParams<Scalar>> trailers;
  for (int i = 0; i < v.trailer_count(); ++i)
    trailers.push_back({Scalar(v.trailer(i).length), Scalar(v.trailer(i).hitch_offset)});
  return Vehicle<Scalar, N>(TractorParams<Scalar>{Scalar(t.wheel_radius), Scalar(t.wheel_base),
                                                  Scalar(t.max_wheel_speed)},
                            trailers);
}

}  // namespace ntrailer::bench
