# ntrailer scenario, resolved: every default written out, data files inline
name: "recorded-trajectory"
description: "backward tracking of a recorded S-curve from a CSV file (smoothing spline)"
vehicle:
  tractor:
    wheel_radius: 0.0293
    wheel_base: 0.15
    max_wheel_speed: 10
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.032}
controller:
  task: "tracking"
  k_a: 2
  k_p: 1
  sigma: -1
  epsilon: 0.02
  joint_guard:
    guard: true
    recovery: true
    block_factor: 0.1
    block_time: 0.5
    release_fraction: 0.2
    pull_up_speed: 0.15
    max_pull_up_time: 30
    pull_up_alignment: 0.2
    pull_up_gain: 3
    pull_up_turn_fraction: 0.5
    approach_distance: 1
    approach_offset: 0.02
    predictive_release: true
    release_horizon: 60
    release_check_interval: 0.5
    reserve: 0
reference:
  trajectory:
    type: "samples"
    samples:
      - [0, 0.00408, -0.0023, -2.58061]
      - [0.2, 0.00489, 0.00359, -2.58071]
      - [0.4, 0.02084, 0.0133, -2.58101]
      - [0.6, 0.02886, 0.01754, -2.5815]
      - [0.8, 0.03909, 0.02171, -2.58219]
      - [1, 0.04957, 0.02999, -2.58308]
      - [1.2, 0.05596, 0.03932, -2.58417]
      - [1.4, 0.06954, 0.04288, -2.58546]
      - [1.6, 0.07827, 0.0519, -2.58694]
      - [1.8, 0.09665, 0.05927, -2.58863]
      - [2, 0.10045, 0.06244, -2.59052]
      - [2.2, 0.10929, 0.06625, -2.5926]
      - [2.4, 0.11944, 0.072, -2.59489]
      - [2.6, 0.12866, 0.08062, -2.59738]
      - [2.8, 0.13789, 0.08847, -2.60007]
      - [3, 0.14922, 0.09324, -2.60296]
      - [3.2, 0.16096, 0.09975, -2.60606]
      - [3.4, 0.16952, 0.10368, -2.60937]
      - [3.6, 0.18192, 0.11104, -2.61287]
      - [3.8, 0.1896, 0.11531, -2.61659]
      - [4, 0.20005, 0.12137, -2.62051]
      - [4.2, 0.21309, 0.12515, -2.62464]
      - [4.4, 0.22109, 0.13025, -2.62898]
      - [4.6, 0.22899, 0.13802, -2.63353]
      - [4.8, 0.23963, 0.14231, -2.63829]
      - [5, 0.25108, 0.14808, -2.64326]
      - [5.2, 0.26387, 0.15675, -2.64844]
      - [5.4, 0.26946, 0.16053, -2.65384]
      - [5.6, 0.27951, 0.17185, -2.65945]
      - [5.8, 0.292, 0.17307, -2.66527]
      - [6, 0.29823, 0.17507, -2.67131]
      - [6.2, 0.30942, 0.18294, -2.67757]
      - [6.4, 0.32177, 0.18706, -2.68404]
      - [6.6, 0.33116, 0.18986, -2.69072]
      - [6.8, 0.34018, 0.19823, -2.69763]
      - [7, 0.35134, 0.19919, -2.70475]
      - [7.2, 0.35434, 0.19925, -2.71209]
      - [7.4, 0.37204, 0.21149, -2.71964]
      - [7.6, 0.37808, 0.21311, -2.72741]
      - [7.8, 0.38666, 0.22166, -2.7354]
    smoothing: 10
initial:
  beta: [0, 0, 0]
  theta: 3.4
  x: -0.03
  y: 0.02
simulation:
  duration: 7
  control_period: 0.01
  substeps: 10
summary:
  folding_angle: 1.5707963267948966
  tracking_tolerance: 0.01
  w: 0.0316227766016838
seed: 0
sensors:
  vision:
    enabled: false
    latency: 0.008
    position_resolution: 4e-04
    orientation_resolution: 0.005235987755982989
    position_noise: 0
    orientation_noise: 0
    dropout: 0
    period: 0.04
  joint_encoders:
    enabled: false
    bits: 14
    noise: 0
    offset: 0
  wheel_encoders:
    enabled: false
    pulses_per_revolution: 2000
    wheel_radius: 0.0293
    track: 0.15
estimation:
  enabled: false
  vision_weight: 0.02
  odometry: "pbe"
  initial_error:
    theta: 0
    x: 0
    y: 0
actuators:
  enabled: false
  time_constant: 0.02
  speed_factor:
    right: 1
    left: 1
