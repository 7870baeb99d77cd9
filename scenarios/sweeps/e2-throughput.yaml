# Throughput benchmark: 10,000 runs of E2A (40 s each, perfect sensing) from random initial
# configurations. `ntrailer sweep scenarios/sweeps/e2-throughput.yaml -o out/e2-10k`.
name: e2-throughput
base: e2a
draws: 10000
seed: 2
random:
  - {path: initial.theta, uniform: [-0.5, 0.5]}
  - {path: initial.x, uniform: [0.2, 0.5]}
  - {path: initial.y, uniform: [0.2, 0.6]}
  - {path: "initial.beta[*]", uniform: [-0.1, 0.1]}
grid:
  - paths: [summary.folding_angle]
    values: [2.6]   # as in folding.yaml: E2's joints reach ~1.6 rad in a successful manoeuvre
