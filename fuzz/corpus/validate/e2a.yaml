# The paper's experiment E2A (Section 4.3): backward perpendicular parking, L_h = +0.048 m, reference (0, -0.7, 0).
# Vehicle and controller parameters are the paper's. The paper gives the initial configuration
# only in its figures (Fig. 10); this one is a plausible reading of it, chosen here.
name: e2a
description: backward perpendicular parking, L_h = +0.048 m, reference (0, -0.7, 0)
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: set_point
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: -1
  epsilon: 0.01
  w: 0.0316227766016838    # sqrt(0.001)
  delta: 0.02
reference:
  set_point: {theta: 0.0, x: -0.7, y: 0.0}
initial: {beta: [0.0, 0.0, 0.0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 40.0, control_period: 0.01, substeps: 10}
