# Finding (Section 4.2): the fusion weights of Eq. 42 trade camera noise against odometry drift.
# E3 on the testbed (PbE with the controller's overestimated offsets, so the odometry drifts),
# camera noise 1 mm / 0.01 rad, for w_2 from 0 (odometry only) to 1 (camera only), 4 noise seeds.
# rms_estimation_position_error falls from the drift and then rises with the noise;
# omega_0_variation grows with w_2.
name: fusion-weights-e3
base: ../testbed/e3-testbed.yaml
draws: 4
seed: 3
grid:
  - paths: [estimation.vision_weight]
    values: [0.0, 0.005, 0.02, 0.05, 0.2, 0.5, 1.0]
  - paths: [sensors.vision.position_noise]
    values: [0.001]
  - paths: [sensors.vision.orientation_noise]
    values: [0.01]
