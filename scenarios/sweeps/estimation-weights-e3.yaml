# The hand-tuned alternative to the EKF (docs/estimation.md): Eq. 42 with latency compensation on
# e3-paper for w_2 from 0.005 to 0.2 at every camera period and latency of estimation-e3.yaml,
# 20 noise seeds per point (the same seeds: common random numbers; 100 for the estimators).
name: estimation-weights-e3
base: ../e3-paper.yaml
draws: 20
seed: 18
grid:
  - paths: [estimation.vision_weight]
    values: [0.005, 0.01, 0.02, 0.05, 0.1, 0.2]
  - paths: [sensors.vision.period]
    values: [0.1, 0.04, 0.02]
  - paths: [sensors.vision.latency]
    values: [0.0, 0.008, 0.02, 0.04]
