# Fair tuning of the comparison study (docs/comparison.md): lqr on the training scenario
# train-path (N = 3), 8 grid points x 2 noise seeds; scripts/comparison-tune.sh runs it and
# picks the point by the study's score.
name: lqr-path
base: ../train-path.yaml
draws: 2
seed: 15
grid:
  - path: controller.type
    values: [lqr]
  - path: controller.lqr.q_position
    values: [10.0, 40.0]
  - paths: [controller.lqr.q_orientation, controller.lqr.q_joint]
    values: [1.0, 4.0]
  - paths: [controller.lqr.r_omega, controller.lqr.r_v]
    values: [0.3, 1.0]
