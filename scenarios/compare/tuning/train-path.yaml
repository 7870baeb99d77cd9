# Training set of the comparison study's tuning (docs/comparison.md): N = 3, the paper's testbed
# chain and sensing, a shorter waypoint path than n3-bay-path: forward, one cusp, backward to a
# goal turned the other way.
name: train-path
description: tuning, N = 3, forward, one cusp, backward to a goal heading south-east; paper's sensing
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: path
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: 1          # the first segment runs forward; the cusp flips it
  epsilon: 0.01
  w: 0.0316227766016838
  delta: 0.02
reference:
  path:
    waypoints:
      - [-0.6, 0.0, 0.0]
      - [0.0, 0.05]
      - [0.5, -0.1, -0.4]    # the cusp
      - [0.1, 0.1]
      - [-0.2, 0.5, -0.9]    # the goal, entered backward
    limits: {max_speed: 0.06, min_speed: 0.01, max_acceleration: 0.02}
    settle_timeout: 15
initial: {beta: [0.0, 0.0, 0.0], theta: 0.1, x: -0.62, y: -0.03}
simulation: {duration: 50.0, control_period: 0.01, substeps: 10}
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
