# Fair tuning of the comparison study (docs/comparison.md): vfo on the training scenario
# train-ellipse (N = 3), 8 grid points x 2 noise seeds; scripts/comparison-tune.sh runs it and
# picks the point by the study's score.
name: vfo-ellipse
base: ../train-ellipse.yaml
draws: 2
seed: 15
grid:
  - path: controller.k_p
    values: [1.0, 1.5, 2.0, 3.0]   # eta = 0.8 must stay below k_p (Eq. 32)
  - path: controller.k_a
    values: [1.0, 2.0]
