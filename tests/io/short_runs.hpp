// Two short scenarios the comparison and metrics tests share.
#pragma once

#include <string>

namespace ntrailer::test {

// A short set-point run (1 s) and a short tracking run on the testbed (1 s, camera noise).
inline const std::string kSetPoint = R"(name: sp
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: set_point
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: -1
  epsilon: 0.01
  w: 0.0316227766
  delta: 0.02
reference:
  set_point: {theta: 0.0, x: -0.7, y: 0.0}
initial: {beta: [0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 1.0, control_period: 0.01, substeps: 2}
)";
inline const std::string kNoisy = R"(name: noisy
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: tracking
  k_a: 2.0
  k_p: 1.0
  sigma: -1
  epsilon: 0.02
reference:
  trajectory: {type: circle, radius: 0.5, omega: 0.2}
initial: {beta: [0], theta: 0.0, x: 0.5, y: 0.05}
simulation: {duration: 1.0, control_period: 0.01, substeps: 2}
seed: 7
sensors:
  vision: {period: 0.04, position_noise: 0.003, orientation_noise: 0.02}
)";

}  // namespace ntrailer::test
