# Tracking a recorded timed trajectory: samples (t, x, y, theta) from a CSV file next to this one,
# made C2 by a cubic smoothing spline that also irons out the recording's noise. Backward, with
# the paper's E4 vehicle (positive offsets, so sigma = -1 satisfies Eq. 36).
name: recorded-trajectory
description: backward tracking of a recorded S-curve from a CSV file (smoothing spline)
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 10.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.032}
controller:
  task: tracking
  k_a: 2.0
  k_p: 1.0
  sigma: -1
  epsilon: 0.02
reference:
  trajectory: {type: samples, file: data/recorded-s-curve.csv, smoothing: 10.0}
initial: {beta: [0.0, 0.0, 0.0], theta: 3.4, x: -0.03, y: 0.02}
simulation: {duration: 60.0, control_period: 0.01, substeps: 10}
