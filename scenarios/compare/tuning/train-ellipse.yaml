# Training set of the comparison study's tuning (docs/comparison.md): N = 3, the paper's testbed
# chain and sensing, backward tracking of an ellipse (E3's, driven backward) instead of the eight.
name: train-ellipse
description: tuning, N = 3, backward ellipse tracking (0.6 x 0.4 m, 0.1 rad/s); paper's sensing
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 10.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: tracking
  k_a: 2.0
  k_p: 1.0
  sigma: -1
  epsilon: 0.02
reference:
  trajectory: {type: ellipse, ax: 0.6, ay: 0.4, omega: 0.1}
initial: {beta: [0.0, 0.0, 0.0], theta: 4.65, x: 0.6, y: -0.04}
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
