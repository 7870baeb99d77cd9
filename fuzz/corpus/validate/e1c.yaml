# The paper's experiment E1C (Section 4.3): forward U-turn parking, L_h = -0.008 m (controller -0.032 m), reference (pi/2, 1, 1).
# Vehicle and controller parameters are the paper's. The paper gives the initial configuration
# only in its figures (Fig. 8); this one is a plausible reading of it, chosen here.
name: e1c
description: forward U-turn parking, L_h = -0.008 m (controller -0.032 m), reference (pi/2, 1, 1)
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: -0.008}
    - {length: 0.229, hitch_offset: -0.008}
    - {length: 0.229, hitch_offset: -0.008}
controller:
  task: set_point
  k_a: 2.0
  k_p: 1.0
  eta: 0.6
  sigma: 1
  epsilon: 0.01
  w: 0.0316227766016838    # sqrt(0.001)
  delta: 0.02
  hitch_offsets: [-0.032, -0.032, -0.032]   # overestimated in the controller, as in the paper
reference:
  set_point: {theta: 1.5707963267948966, x: 1.0, y: 1.0}
initial: {beta: [0.0, 0.0, 0.0], theta: -1.5708, x: 0.2, y: 0.4}
simulation: {duration: 40.0, control_period: 0.01, substeps: 10}
