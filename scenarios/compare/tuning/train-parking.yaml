# Training set of the comparison study's tuning (docs/comparison.md): N = 3, the paper's testbed
# chain and sensing, E2B's backward parallel parking (another set-point and start than
# n3-parking's perpendicular one).
name: train-parking
description: tuning, N = 3, E2B backward parallel parking to (pi, 0.8, -0.7); paper's sensing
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
  set_point: {theta: 3.141592653589793, x: 0.8, y: -0.7}
initial: {beta: [0.0, 0.0, 0.0], theta: 2.6, x: -0.4, y: -0.3}
simulation: {duration: 40.0, control_period: 0.01, substeps: 10}
seed: 1
sensors:
  vision: {period: 0.04, latency: 0.008, position_resolution: 0.0004,
           orientation_resolution: 0.0052359877559829887, position_noise: 0.0003,
           orientation_noise: 0.002}
  joint_encoders: {bits: 14}
estimation: {odometry: pbe, vision_weight: 0.02}
actuators: {time_constant: 0.02}
# The comparison table uses none of the feedback-error figures; without their twin the NMPC costs half.
summary: {feedback_error: false}
