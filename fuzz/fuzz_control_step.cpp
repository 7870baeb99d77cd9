// Fuzzes the control step: the bytes choose N, the vehicle, the controller's parameters and a
// sequence of measurements and references as raw IEEE values (NaN, inf, denormals, 1e308
// included), in double and in float. Parameters that their checks reject are skipped (those
// checks are the loader's job); for all others every step must keep the invariants of
// fuzz_invariants.hpp.
#include "fuzz_invariants.hpp"

#include <fuzzer/FuzzedDataProvider.h>

#include <ntrailer/core/cascade.hpp>

#include <cstdint>
#include <cstring>
#include <vector>

namespace {

using namespace ntrailer;

// A raw value: any bit pattern half of the time, else a number in an ordinary range.
template <typename Scalar>
Scalar value(FuzzedDataProvider& in, Scalar ordinary_scale) {
  if (in.ConsumeBool()) {
    using Bits = std::conditional_t<sizeof(Scalar) == 8, std::uint64_t, std::uint32_t>;
    const Bits bits = in.ConsumeIntegral<Bits>();
    Scalar v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  return ordinary_scale * Scalar(in.ConsumeFloatingPointInRange<double>(-1.0, 1.0));
}

template <typename Scalar>
void run(FuzzedDataProvider& in) {
  const int n = in.ConsumeBool() ? in.ConsumeIntegralInRange<int>(1, 8)
                                 : in.ConsumeIntegralInRange<int>(1, 600);
  TractorParams<Scalar> t{value<Scalar>(in, Scalar(0.1)), value<Scalar>(in, Scalar(0.5)),
                          value<Scalar>(in, Scalar(20))};
  if (in.ConsumeBool()) t.max_wheel_speed = Constants<Scalar>::infinity();
  std::vector<TrailerParams<Scalar>> trailers(static_cast<std::size_t>(n));
  const bool same = in.ConsumeBool();
  for (int i = 0; i < n; ++i) {
    if (same && i > 0) {
      trailers[std::size_t(i)] = trailers[0];
      continue;
    }
    trailers[std::size_t(i)] = {value<Scalar>(in, Scalar(0.5)), value<Scalar>(in, Scalar(0.2))};
  }
  CheckResult why;
  const auto vehicle = Vehicle<Scalar>::create(t, trailers, &why);
  if (!vehicle) return;

  ControllerParams<Scalar> p;
  p.vfo.task = in.ConsumeBool() ? Task::set_point : Task::tracking;
  p.vfo.k_a = value<Scalar>(in, Scalar(5));
  p.vfo.k_p = value<Scalar>(in, Scalar(5));
  p.vfo.eta = value<Scalar>(in, Scalar(5));
  p.vfo.sigma = in.ConsumeBool() ? Scalar(1) : Scalar(-1);
  p.vfo.epsilon = value<Scalar>(in, Scalar(0.05));
  p.w = value<Scalar>(in, Scalar(1));
  p.delta = value<Scalar>(in, Scalar(0.05));
  if (!check_controller(p)) return;
  CascadedVfoController<Scalar> controller(*vehicle, p);

  JointVector<Scalar, kDynamic> beta(n);
  while (in.remaining_bytes() > 0) {
    for (int i = 0; i < n; ++i) beta[i] = value<Scalar>(in, Scalar(3.2));
    const Posture<Scalar> q{value<Scalar>(in, Scalar(10)), value<Scalar>(in, Scalar(5)),
                            value<Scalar>(in, Scalar(5))};
    ReferenceSample<Scalar> r;
    r.posture = {value<Scalar>(in, Scalar(10)), value<Scalar>(in, Scalar(5)),
                 value<Scalar>(in, Scalar(5))};
    r.velocity = {value<Scalar>(in, Scalar(1)), value<Scalar>(in, Scalar(1))};
    r.acceleration = {value<Scalar>(in, Scalar(1)), value<Scalar>(in, Scalar(1))};
    if (in.ConsumeIntegralInRange<int>(0, 15) == 0) controller.reset();
    fuzz::check_step(vehicle->tractor(), controller.step(r, q, beta));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  if (in.ConsumeBool())
    run<double>(in);
  else
    run<float>(in);
  return 0;
}
