# Estimation beyond Eq. 42 (docs/estimation.md): E3 with the paper's sensing (e3-paper) for Eq. 42 as
# published (latency_compensation false), Eq. 42 with each frame fused at its capture instant,
# and the EKF (with and without that), over camera periods 0.1 / 0.04 / 0.02 s (10 / 25 / 50 Hz)
# and latencies 0 / 8 / 20 / 40 ms, 100 noise seeds per point. A latency at or past the frame
# period is outside the camera model (rows with their error).
name: estimation-e3
base: ../e3-paper.yaml
draws: 100
seed: 18
grid:
  - paths: [estimation.method]
    values: [complementary, ekf]
  - paths: [estimation.latency_compensation]
    values: [false, true]
  - paths: [sensors.vision.period]
    values: [0.1, 0.04, 0.02]
  - paths: [sensors.vision.latency]
    values: [0.0, 0.008, 0.02, 0.04]
