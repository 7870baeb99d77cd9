# Fair tuning of the comparison study (docs/comparison.md): pure_pursuit on the training scenario
# train-ellipse (N = 3), 8 grid points x 2 noise seeds; scripts/comparison-tune.sh runs it and
# picks the point by the study's score.
name: pure_pursuit-ellipse
base: ../train-ellipse.yaml
draws: 2
seed: 15
grid:
  - path: controller.type
    values: [pure_pursuit]
  - path: controller.pure_pursuit.lookahead_time
    values: [1.0, 2.0]
  - path: controller.pure_pursuit.min_lookahead
    values: [0.05, 0.15]
  - path: controller.pure_pursuit.k_along
    values: [0.25, 1.0]
