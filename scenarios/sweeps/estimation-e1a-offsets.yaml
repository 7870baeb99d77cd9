# The paper's open question (Section 4.3, docs/estimation.md): with the EKF, can E1A use the true
# hitch offsets -0.008 m in the controller instead of the overestimated -0.032 m? E1A with the
# paper's sensing, both estimators, both controller offsets, 100 noise seeds each: saturation,
# omega_0 variation and parking (convergence) time side by side.
name: estimation-e1a-offsets
base: ../e1a-paper.yaml
draws: 100
seed: 18
grid:
  - paths: [estimation.method]
    values: [complementary, ekf]
  - paths: ["controller.hitch_offsets[*]"]
    values: [-0.032, -0.008]
