# Fair tuning of the comparison study (docs/comparison.md): nmpc on the training scenario
# train-path (N = 3), 8 grid points x 2 noise seeds; scripts/comparison-tune.sh runs it and
# picks the point by the study's score.
name: nmpc-path
base: ../train-path.yaml
draws: 2
seed: 15
grid:
  - path: controller.type
    values: [nmpc]
  # The study's NMPC period (scripts/comparison-study.sh --nmpc-period, docs/comparison.md).
  - path: simulation.control_period
    values: [0.04]
  - path: controller.nmpc.q_position
    values: [10.0, 30.0]
  - path: controller.nmpc.q_orientation
    values: [1.0, 3.0]
  - paths: [controller.nmpc.r_omega, controller.nmpc.r_v]
    values: [0.03, 0.1]
