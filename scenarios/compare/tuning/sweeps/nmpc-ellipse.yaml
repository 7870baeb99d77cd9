# Fair tuning of the comparison study (docs/comparison.md): nmpc on the training scenario
# train-ellipse (N = 3), 8 grid points x 2 noise seeds; scripts/comparison-tune.sh runs it and
# picks the point by the study's score.
name: nmpc-ellipse
base: ../train-ellipse.yaml
draws: 2
seed: 15
grid:
  - path: controller.type
    values: [nmpc]
  # The study's NMPC period (scripts/comparison-study.sh --nmpc-period, docs/comparison.md).
  - path: simulation.control_period
    values: [0.04]
  # Horizon (intervals of 0.1 s: 2.5 or 4 s ahead), position weight and the weight on the joint
  # angles' distance from the reference's (0 at a set-point): the short horizon without it folds
  # the three-trailer chain backward. Inputs weighted r_omega = r_v = 0.03, q_orientation = 1.
  - path: controller.nmpc.horizon
    values: [25, 40]
  - path: controller.nmpc.q_position
    values: [30.0, 60.0]
  - path: controller.nmpc.q_joint
    values: [0.0, 2.0]
  - paths: [controller.nmpc.r_omega, controller.nmpc.r_v]
    values: [0.03]
