"""03_custom_loop: your own control loop around the controller, step by step. The vehicle,
controller and reference are built in code; the controller sees measurements with noise written
here (Gaussian on positions, orientations and joint angles) while the true vehicle is integrated
by RK4 under the held command. The same loop runs without and with noise: white noise on the
measured posture is amplified along the trailer chain, so even half a millimetre shows.
Exits 1 if either run tracks worse than its bound."""
import sys

import numpy as np

import ntrailer as nt

vehicle = nt.Vehicle(nt.TractorParams(wheel_radius=0.0293, wheel_base=0.15, max_wheel_speed=10.0),
                     [nt.TrailerParams(0.229, 0.048), nt.TrailerParams(0.229, 0.048),
                      nt.TrailerParams(0.229, 0.032)])
params = nt.ControllerParams(task=nt.Task.tracking, sigma=-1.0, epsilon=0.02)  # backward
CONTROL_PERIOD, DURATION, SETTLED, SUBSTEPS = 0.01, 40.0, 20.0, 10  # [s], [s], [s], RK4 steps


def track(position_noise, angle_noise, seed=2024):
    """RMS and max true position error [m] after SETTLED, and the steps whose status was not ok."""
    controller = nt.CascadedVfoController(vehicle, params)
    reference = nt.ReferenceSampler(nt.LissajousTrajectory(), params.sigma)  # E4's eight
    rng = np.random.default_rng(seed)
    n = vehicle.trailer_count
    q = np.array([0.0, 0.0, 0.0, 3.6, 0.2, -0.3])  # beta_1..3, theta_N, x_N, y_N
    errors, not_ok = [], 0
    for k in range(round(DURATION / CONTROL_PERIOD) + 1):
        t = k * CONTROL_PERIOD
        ref = reference.sample(t)
        measured = q + np.concatenate([rng.normal(0.0, angle_noise, n + 1),
                                       rng.normal(0.0, position_noise, 2)])
        out = controller.step_state(ref, measured)
        not_ok += out.status is not nt.ControlStatus.ok
        if t >= SETTLED:  # the true error, not the measured one
            errors.append(np.hypot(ref.posture.x - q[n + 1], ref.posture.y - q[n + 2]))
        q = nt.rk4_step(vehicle, q, out.command, CONTROL_PERIOD / SUBSTEPS, SUBSTEPS)
    return float(np.sqrt(np.mean(np.square(errors)))), max(errors), not_ok


ok = True
# (position noise [m], angle noise [rad], bound on the RMS error [m])
for position_noise, angle_noise, bound in ((0.0, 0.0, 0.001), (0.0005, 0.002, 0.01)):
    rms, worst, not_ok = track(position_noise, angle_noise)
    print(f"noise {position_noise * 1e3:.1f} mm, {angle_noise:.3f} rad: after {SETTLED:.0f} s "
          f"RMS position error {rms * 1e3:.2f} mm, max {worst * 1e3:.2f} mm; {not_ok} steps not ok")
    ok = ok and rms < bound and not_ok == 0
sys.exit(0 if ok else 1)
