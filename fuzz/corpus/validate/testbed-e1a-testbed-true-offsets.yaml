# E1A on the software testbed with the TRUE offsets -0.008 m in the controller and in PbE: the
# paper reports an oscillating, permanently saturated omega_0 and a sluggish vehicle (Section 4.3).
# Compare with e1a-testbed.yaml (overestimated -0.032 m).
name: e1a-testbed-true-offsets
description: E1A on the testbed (camera, encoders, PbE, drives), controller offsets -0.008 m (the true ones)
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
  hitch_offsets: [-0.008, -0.008, -0.008]   # the true offsets
reference:
  set_point: {theta: -3.141592653589793, x: -0.4, y: 0.0}
initial: {beta: [0.0, 0.0, 0.0], theta: 1.5708, x: 0.4, y: -0.6}
simulation: {duration: 40.0, control_period: 0.01, substeps: 10}
seed: 1
sensors:
  vision: {period: 0.04, latency: 0.008, position_resolution: 0.0004,
           orientation_resolution: 0.0052359877559829887, position_noise: 0.0003,
           orientation_noise: 0.002}
  joint_encoders: {bits: 14}
estimation: {odometry: pbe, vision_weight: 0.02}
actuators: {time_constant: 0.02}
