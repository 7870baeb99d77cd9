# E1A as the paper ran it (Sections 4.1-4.2): camera at 25 Hz with 0.4 mm / 0.3 deg
# resolution, 8 ms latency and a little noise, 14-bit joint encoders, PbE fused by Eq. 42 with
# the paper's w_2 = 0.02, wheels behind speed loops (20 ms lag). The frame is fused at its capture
# instant (estimation.latency_compensation, the default with latency; false gives Eq. 42 as
# published). Everything else as e1a.yaml, which keeps perfect sensing for the reference
# regression. docs/estimation.md measures these runs.
name: e1a-paper
description: forward perpendicular parking, L_h = -0.008 m (controller -0.032 m), reference (-pi, -0.4, 0); paper's sensing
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
