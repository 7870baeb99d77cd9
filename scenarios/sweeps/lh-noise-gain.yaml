# Finding (Section 4.3, E1 vs E2): small hitching offsets amplify measurement noise into omega_0.
# E2A on the testbed (true offsets in the controller and PbE) for |L_h| over the robot's
# adjustable range 0.008 m .. 0.056 m, camera noise fixed at 1 mm / 0.01 rad, 4 noise seeds per
# point. Per run, rms_omega_0c_feedback_error is the RMS of the part of the nominal turning
# command u_0c caused by the feedback error (the same controller fed the true posture at the same
# state gives the rest); the gain is that per metre of RMS feedback position error:
#   gain(L_h) = mean_rms_omega_0c_feedback_error / mean_rms_estimation_position_error.
name: lh-noise-gain
base: ../testbed/e2a-testbed.yaml
draws: 4
seed: 5
grid:
  - path: "vehicle.trailers[*].hitch_offset"
    values: [0.008, 0.016, 0.024, 0.032, 0.048, 0.056]
  - paths: [sensors.vision.position_noise]
    values: [0.001]
  - paths: [sensors.vision.orientation_noise]
    values: [0.01]
