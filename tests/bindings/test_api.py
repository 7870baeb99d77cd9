"""The step-by-step API: enums, kinematics helpers, references and the controller, each checked
against a property it must have."""
import math

import numpy as np
import pytest

import ntrailer as nt


@pytest.fixture
def vehicle():
    return nt.Vehicle(nt.TractorParams(max_wheel_speed=10.0),
                      [nt.TrailerParams(0.229, 0.048), nt.TrailerParams(0.229, -0.048),
                       nt.TrailerParams(0.2, 0.032)])


def test_enums_are_python_int_enums():
    import enum
    assert issubclass(nt.ControlStatus, enum.IntEnum)
    assert [s.name for s in nt.ControlStatus] == [
        "ok", "goal_reached", "invalid_input", "numerical_failure"]
    assert nt.ControlStatus(1) is nt.ControlStatus.goal_reached
    assert [t.name for t in nt.Task] == ["set_point", "tracking"]
    assert nt.ControllerParams(task="tracking").task is nt.Task.tracking
    assert nt.ControllerParams(task=nt.Task.tracking).vfo.task is nt.Task.tracking


def test_vehicle_properties(vehicle):
    assert vehicle.trailer_count == 3
    assert np.array_equal(vehicle.hitch_offsets, [0.048, -0.048, 0.032])
    assert vehicle.trailers[2].length == 0.2
    # Eq. 41: |omega_0| <= 2 r / b omega_w,max, |v_0| <= r omega_w,max.
    assert vehicle.max_angular_velocity == pytest.approx(2 * 0.0293 / 0.15 * 10.0)
    assert vehicle.max_linear_velocity == pytest.approx(0.293)
    assert math.isinf(nt.Vehicle(nt.TractorParams(), [nt.TrailerParams()]).max_linear_velocity)


def test_joint_matrices_are_inverse(vehicle):
    # Eq. 8-9: J_i^-1 J_i = I for every beta since L_hi != 0.
    for t in vehicle.trailers:
        for beta in (-2.0, -0.3, 0.0, 0.7, 3.0):
            J = nt.joint_matrix(t, beta)
            assert J.shape == (2, 2)
            assert np.allclose(nt.inverse_joint_matrix(t, beta) @ J, np.eye(2), atol=1e-14)


def test_propagation_round_trip(vehicle):
    beta = np.array([0.3, -0.5, 0.2])
    u0 = np.array([0.4, -0.05])
    uN = nt.propagate_from_tractor(vehicle, beta, u0)
    # Eq. 11 is the product J_3 J_2 J_1 u_0 ...
    J = np.eye(2)
    for t, b in zip(vehicle.trailers, beta):
        J = nt.joint_matrix(t, b) @ J
    assert np.allclose(uN, J @ u0, atol=1e-15)
    # ... and Eq. 12 undoes it.
    assert np.allclose(nt.propagate_from_last_trailer(vehicle, beta, uN), u0, atol=1e-15)


def test_state_derivative_matches_the_segment_geometry(vehicle):
    # theta_N' and (x_N, y_N)' of Eq. 10 are omega_N and v_N g(theta_N) for u_N of Eq. 11;
    # beta_i' = omega_(i-1) - omega_i, so the tractor's theta_0' = sum(beta') + theta_N' = omega_0.
    q = np.array([0.3, -0.5, 0.2, 1.0, 0.5, -0.2])
    u0 = np.array([0.4, -0.05])
    qdot = nt.state_derivative(vehicle, q, u0)
    omega_N, v_N = nt.propagate_from_tractor(vehicle, q[:3], u0)
    assert qdot[3] == pytest.approx(omega_N, abs=1e-15)
    assert qdot[4:] == pytest.approx([v_N * math.cos(1.0), v_N * math.sin(1.0)], abs=1e-15)
    assert qdot[:4].sum() == pytest.approx(u0[0], abs=1e-15)
    # RK4 over a short step agrees with the derivative to O(h^2).
    h = 1e-4
    q1 = nt.rk4_step(vehicle, q, u0, h)
    assert np.allclose((q1 - q) / h, qdot, atol=1e-5)
    assert np.array_equal(q, [0.3, -0.5, 0.2, 1.0, 0.5, -0.2])  # argument untouched
    assert np.array_equal(nt.rk4_step(vehicle, q, u0, h, 2), nt.rk4_step(vehicle, q1, u0, h))


def test_segment_poses_chain(vehicle):
    q = np.array([0.3, -0.5, 0.2, 1.0, 0.5, -0.2])
    poses = nt.segment_poses(vehicle, q)
    assert len(poses) == 4
    assert (poses[3].posture.theta, poses[3].posture.x, poses[3].posture.y) == (1.0, 0.5, -0.2)
    for i in range(1, 4):
        t = vehicle.trailers[i - 1]
        p, prev = poses[i], poses[i - 1]
        # Fig. 1: H_i = P_i + L_i g(theta_i), P_(i-1) = H_i + L_hi g(theta_(i-1)),
        # theta_(i-1) = theta_i + beta_i.
        g = np.array([math.cos(p.posture.theta), math.sin(p.posture.theta)])
        assert np.allclose(p.hitch, [p.posture.x, p.posture.y] + t.length * g, atol=1e-15)
        assert prev.posture.theta == pytest.approx(p.posture.theta + q[i - 1])
        g0 = np.array([math.cos(prev.posture.theta), math.sin(prev.posture.theta)])
        assert np.allclose([prev.posture.x, prev.posture.y], p.hitch + t.hitch_offset * g0,
                           atol=1e-15)


def test_wheel_scaling_keeps_curvature():
    t = nt.TractorParams(max_wheel_speed=5.0)
    u = np.array([3.0, 0.4])
    s = nt.scale_command(t, u)
    assert s.saturated and 0 < s.scale < 1
    assert max(abs(s.wheels.right), abs(s.wheels.left)) == pytest.approx(5.0)
    assert s.command[0] / s.command[1] == pytest.approx(u[0] / u[1])
    w = nt.wheel_speeds(t, s.command)
    assert np.allclose(nt.tractor_velocity(t, w), s.command)


def test_references():
    assert nt.wrap_to_pi(math.pi) == pytest.approx(-math.pi)
    e = nt.EllipseTrajectory(ax=0.6, ay=0.4, omega=0.1)
    p = e.evaluate(0.0)
    assert np.allclose(p.position, [0.6, 0.0]) and np.allclose(p.velocity, [0.0, 0.04])
    # Eq. 15: v_Nr = sigma ||p'||.
    assert nt.unicycle_velocity(p, -1.0)[1] == pytest.approx(-0.04)
    s = nt.ReferenceSampler(e, -1.0)
    table = s.sample_many(np.arange(0.0, 200.0, 0.01))
    assert table.shape == (20000, 7)
    # theta_Nr stays continuous over three laps (omega t = 20 rad): no jump of 2 pi, and it
    # turns by about 20 rad in all.
    assert np.max(np.abs(np.diff(table[:, 0]))) < 0.05
    assert abs(table[-1, 0] - table[0, 0]) == pytest.approx(20.0, abs=0.5)
    sp = nt.ReferenceSampler(nt.SetPoint(1.0, 2.0, 3.0), 1.0).sample(5.0)
    assert tuple(sp.posture) == (1.0, 2.0, 3.0) and np.array_equal(sp.velocity, [0.0, 0.0])


def test_controller_statuses(vehicle):
    ctl = nt.CascadedVfoController(vehicle, nt.ControllerParams(sigma=-1.0))
    goal = nt.ReferenceSample.set_point(0.0, 0.0, 0.0)
    out = ctl.step(goal, nt.Posture(0.5, 1.0, 0.5), np.zeros(3))
    assert out.status is nt.ControlStatus.ok
    assert np.array_equal(out.error[1:], [-1.0, -0.5])
    assert np.all(np.isfinite(out.command)) and np.any(out.command != 0)
    assert ctl.memory.has_theta_a and ctl.memory.theta_a == out.theta_a
    # Within delta (Eq. 43): stop.
    out = ctl.step(goal, [0.0, 0.01, 0.0], [0.0, 0.0, 0.0])
    assert out.status is nt.ControlStatus.goal_reached
    assert np.array_equal(out.command, [0.0, 0.0])
    # Non-finite measurement: zero command and a status, never NaN out.
    out = ctl.step(goal, nt.Posture(float("nan"), 1.0, 0.5), np.zeros(3))
    assert out.status is nt.ControlStatus.invalid_input
    assert np.array_equal(out.command, [0.0, 0.0])
    ctl.reset()
    assert not ctl.memory.has_theta_a


def test_scenario_objects():
    sc = nt.load_scenario("e1a")
    assert sc.name == "e1a" and sc.trailer_count == 3
    assert sc.controller.task is nt.Task.set_point
    assert sc.model_hitch_offsets == [-0.032, -0.032, -0.032]
    assert sc.controller_model().hitch_offsets[0] == -0.032
    assert sc.vehicle().hitch_offsets[0] == -0.008
    assert isinstance(sc.reference, nt.SetPoint)
    assert isinstance(nt.load_scenario("e4").reference, nt.LissajousTrajectory)
    assert nt.load_scenario(sc) is not sc
    b = {x.name: x for x in nt.builtin_scenarios()}
    assert nt.parse_scenario(b["e3"].yaml).to_dict() == nt.load_scenario("e3").to_dict()


def test_simulate_runs_in_threads():
    # simulate() releases the GIL while the C++ loop runs; runs in threads stay independent.
    from concurrent.futures import ThreadPoolExecutor
    base = nt.load_scenario("e2a").to_dict()
    etas = [0.3, 0.5, 0.7, 0.3]
    scenarios = [{**base, "controller": {**base["controller"], "eta": e}} for e in etas]
    with ThreadPoolExecutor(max_workers=4) as pool:
        runs = list(pool.map(nt.simulate, scenarios))
    assert np.array_equal(runs[0]["x_N"], runs[3]["x_N"])
    assert np.array_equal(runs[1]["x_N"], nt.simulate(scenarios[1])["x_N"])
    assert not np.array_equal(runs[0]["x_N"], runs[2]["x_N"])


def test_parameters_pickle_and_copy(vehicle):
    # Parameter studies hand parameters to worker processes: they must survive pickling.
    import copy
    import pickle
    params = nt.ControllerParams(task="tracking", k_a=3.0, epsilon=0.01)
    for obj in (nt.Posture(1.0, 2.0, 3.0), nt.TractorParams(max_wheel_speed=6.0),
                nt.TrailerParams(0.2, -0.03), vehicle, params):
        back = pickle.loads(pickle.dumps(obj))
        assert type(back) is type(obj) and repr(back) == repr(obj)
        assert repr(copy.deepcopy(obj)) == repr(obj)
    assert pickle.loads(pickle.dumps(params)).task is nt.Task.tracking
    assert np.array_equal(pickle.loads(pickle.dumps(vehicle)).hitch_offsets, vehicle.hitch_offsets)


def test_estimator_fuses_across_the_pi_cut():
    # Eq. 42 with w_2 = 0.5: the prediction at theta = pi - 0.1 and a camera reading of
    # -pi + 0.1 (the same heading 0.2 rad further, on the other branch) meet halfway:
    # theta = (pi - 0.1) + 0.5 F(0.2) = pi, not 0.
    est = nt.PostureEstimator(nt.EstimatorParams(vision_weight=0.5), [math.pi - 0.1, 1.0, 2.0])
    assert est.fuse([-math.pi + 0.1, 3.0, 2.0])
    assert est.estimate.theta == pytest.approx(math.pi, abs=1e-12)
    assert est.estimate.x == pytest.approx(2.0)
    # Euler prediction (Eq. 4, i = N): 0.1 s at v = 1 m/s along theta = pi.
    assert est.predict([0.0, 1.0], 0.1)
    assert est.estimate.x == pytest.approx(1.9)
    assert not est.predict([float("nan"), 1.0], 0.1)
    with pytest.raises(ValueError, match="vision_weight"):
        nt.EstimatorParams(vision_weight=1.5)


def limited_e2a(limit):
    sc = nt.load_scenario("e2a")
    v = sc.vehicle()
    trailers = [nt.TrailerParams(t.length, t.hitch_offset, limit) for t in v.trailers]
    return nt.Vehicle(v.tractor, trailers), sc.controller


def test_joint_guard_bound_and_curvature():
    # The guard scales u0 by k_g in [0, 1]: the direction (the tractor's curvature) is kept, and
    # one held period from a state at 0.59 rad moving towards 0.6 rad cannot cross the limit.
    v, _ = limited_e2a(0.6)
    assert np.array_equal(v.joint_limits, [0.6, 0.6, 0.6])
    assert math.isinf(nt.Vehicle(v.tractor, [nt.TrailerParams()]).joint_limits[0])
    beta = np.array([0.59, 0.0, 0.0])
    # u0 = [2, -0.1]: beta_1' = omega_0 - omega_1 = 2 + 0.59 = 2.59 rad/s (Eq. 8, 10) towards the
    # +0.6 limit, 0.01 rad away: about 0.38 of it fits in one 10 ms period.
    k, joint = nt.joint_guard_factor(v, beta, [2.0, -0.1], 0.01)
    assert 0.3 < k < 0.4 and joint == 0
    q = np.concatenate([beta, [0.0, 0.0, 0.0]])
    q = nt.rk4_step(v, q, [2.0 * k, -0.1 * k], 0.001, 10)
    assert 0.59 < q[0] <= 0.6
    # The reserve tightens the limit: less admissible motion.
    assert nt.joint_guard_factor(v, beta, [2.0, -0.1], 0.01, 0.005)[0] < k
    # Moving away from the limit is never scaled.
    assert nt.joint_guard_factor(v, beta, [-2.0, 0.1], 0.01) == (1.0, -1)


def test_joint_limited_controller_recovers_a_blocked_parking():
    # E2A at 0.6 rad, stepped from Python: the guard blocks, a pull-up (forward, v_0 > 0) starts,
    # a rollout releases it, and the parking finishes without any joint past its limit.
    v, params = limited_e2a(0.6)
    guard = nt.JointGuardParams()
    assert guard.predictive_release and guard.reserve == 0.0
    ctl = nt.JointLimitedController(v, params, guard)
    assert ctl.pull_up_curvature > 0
    goal = nt.ReferenceSample.set_point(0.0, -0.7, 0.0)
    q = np.array([0.0, 0.0, 0.0, 0.5, 0.3, 0.4])
    modes = set()
    for _ in range(10000):
        out = ctl.step(goal, q[3:], q[:3])
        modes.add(ctl.report.mode)
        if ctl.report.mode == "pull_up":
            assert out.command[1] > 0
        if out.status is nt.ControlStatus.goal_reached:
            break
        q = nt.rk4_step(v, q, out.command, 0.001, 10)
        assert np.all(np.abs(q[:3]) <= 0.6)
    assert out.status is nt.ControlStatus.goal_reached
    assert {"guarded", "pull_up", "resumed"} <= modes
    assert ctl.report.pull_ups == 1 and ctl.report.timeouts == 0
    ctl.reset()
    assert ctl.report.pull_ups == 0 and ctl.report.mode == "task"
    # A straight chain far ahead on the goal's axis: resuming from there is feasible.
    assert ctl.rollout_feasible(goal, [0.0, 0.8, 0.0], np.zeros(3))


def test_joint_guard_errors_and_scenario_round_trip():
    v, params = limited_e2a(0.6)
    guard = nt.JointGuardParams()
    guard.reserve = 0.7
    with pytest.raises(nt.ParameterError, match="reserve: must be below every joint limit"):
        nt.JointLimitedController(v, params, guard)
    # to_dict keeps the guard's settings: simulate(dict) runs what the scenario runs.
    d = nt.load_scenario("e2a").to_dict()
    for t in d["vehicle"]["trailers"]:
        t["joint_limit"] = 0.6
    d["controller"]["joint_guard"] = {"reserve": 0.01, "release_horizon": 30.0}
    back = nt.load_scenario(d).to_dict()
    assert back["controller"]["joint_guard"]["reserve"] == 0.01
    assert back["controller"]["joint_guard"]["release_horizon"] == 30.0
    assert nt.simulate(back).summary["joint_limits"]["violations"] == 0


# ---- a replanning planner: PathFollower.update_plan ----------------------------------------------

TWO_TRAILERS = {"wheel_radius": 0.0293, "wheel_base": 0.15, "max_wheel_speed": 6.0,
                "trailer_lengths": [0.229, 0.229], "hitch_offsets": [0.048, 0.048],
                "k_a": 2.0, "k_p": 1.0, "eta": 0.8, "epsilon": 0.01, "sigma": -1.0,
                "max_speed": 0.08, "max_acceleration": 0.04}


def cusp_plan(dy=0.0):
    """Backward along -x to a cusp, then forward up and to the right (tests/path's plan)."""
    return [nt.Waypoint(0, dy, 0.0), nt.Waypoint(-0.6, dy), nt.Waypoint(-0.2, 0.1 + dy),
            nt.Waypoint(0.3, 0.15 + dy)]


class Loop:
    """The closed loop a ROS node runs: 100 Hz, the estimate is the truth, 10 RK4 substeps."""

    def __init__(self, follower):
        self.f, self.t, self.last = follower, 0.0, None
        self.plant = nt.Vehicle(nt.TractorParams(0.0293, 0.15, 6.0),
                                [nt.TrailerParams(0.229, 0.048)] * 2)
        self.q = np.zeros(5)

    def tick(self):
        self.last = self.f.step(self.t, self.q[2:], self.q[:2])
        self.q = nt.rk4_step(self.plant, self.q, self.last.control.command, 0.001, 10)
        self.t += 0.01


def started_follower():
    f = nt.PathFollower()
    f.configure(TWO_TRAILERS)
    f.start(cusp_plan())
    return f


def test_update_plan_keeps_progress_where_set_plan_restarts():
    """The same plan again every second changes the run only by rounding (update_plan projects
    the tracked point onto the plan and resumes its time law there); set_plan restarts the speed
    profile from min_speed each time and falls behind. A plan moved 5 cm to the left halfway
    along the straight first segment (y = dy) is picked up across: offset 0.05 m, the same
    segment time; the next reference lies on it."""
    plain, replanned, restarted = (Loop(started_follower()) for _ in range(3))
    kept = 0
    for k in range(600):
        if k and k % 100 == 0:
            r = replanned.f.update_plan(cusp_plan())
            assert r.kept_progress and r.segment == 0 and r.offset < 1e-9
            kept += 1
            restarted.f.set_plan(cusp_plan())
        for loop in (plain, replanned, restarted):
            loop.tick()
    assert kept == 5
    assert np.max(np.abs(plain.q - replanned.q)) < 1e-6
    assert np.max(np.abs(plain.q - restarted.q)) > 1e-2

    tau = replanned.last.segment_time
    r = replanned.f.update_plan(cusp_plan(0.05))
    assert isinstance(r, nt.PlanUpdate)
    assert r.kept_progress and r.segment == 0 and not r.settling and r.start_speed == 0.0
    assert r.offset == pytest.approx(0.05, abs=1e-9)
    assert r.segment_time == pytest.approx(tau, abs=1e-6)
    replanned.tick()
    assert replanned.last.reference.posture.y == pytest.approx(0.05, abs=1e-12)


def test_update_plan_refuses_a_bad_plan_and_keeps_the_old_one():
    loop = Loop(started_follower())
    for _ in range(100):
        loop.tick()
    before = loop.f.plan.waypoints
    with pytest.raises(nt.ParameterError, match="waypoints"):
        loop.f.update_plan([nt.Waypoint(0, 0, 0.0)])
    after = loop.f.plan.waypoints
    assert [(w.x, w.y) for w in after] == [(w.x, w.y) for w in before]
    loop.tick()
    assert loop.last.mode is nt.FollowerMode.tracking
