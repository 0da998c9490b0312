"""gaitopt.verify.check: the independent constraint check, on hand-built trajectories (no optimisation).

The guess of :mod:`gaitopt.transcription.guess` is a smooth step from E q_f to q_f at rest at both ends:
periodic, landing flat and at the right speed by construction, but far from dynamically feasible. The
checks below compare the report with Pinocchio and with physical identities computed here separately
(the CoM momentum theorem, a static ZMP = CoM projection)."""

import math

import numpy as np
import pinocchio as pin
import pytest

from gaitopt.problem import FLAT, TOE, gait_a
from gaitopt.problem.gait import single_support_step
from gaitopt.transcription.base import Trajectory
from gaitopt.transcription.guess import impact_guess, swing_trajectory
from gaitopt.verify import fine_grid, verify

TOL = 1e-6


@pytest.fixture(scope="module")
def problem():
    return gait_a(1.0)


@pytest.fixture(scope="module")
def guess(problem):
    tr = swing_trajectory(problem)
    ig = impact_guess(problem, tr)
    return tr, ig["impact.V_plus"].ravel(), ig["impact.impulse"].ravel()


@pytest.fixture(scope="module")
def report(problem, guess):
    tr, Vp, imp = guess
    return verify(problem, tr, Vp, imp)


def _fresh(problem, phases=(FLAT,)):
    """A new problem on the same model (terms can be added without touching the shared fixture)."""
    return single_support_step("B" if len(phases) == 2 else "A", problem.biped, problem.dyn, problem.speed, phases)


def _checked_both_ways(problem, trajectory, term):
    """The verification's violations of ``term`` on a fresh problem (in place of a default term of its
    name), by its own check and by its CasADi function (the same term renamed, without a check)."""
    from dataclasses import replace

    prob = _fresh(problem)
    prob.path.items.pop(term.name, None)
    prob.path.add(term)
    prob.path.add(replace(term, name=f"{term.name}_cas", check=None))
    r = verify(prob, trajectory)
    return r.violations[term.name], r.violations[f"{term.name}_cas"]


def _static(q, T=0.4, n=5, name="flat"):
    def sampler(t):
        k = len(t)
        return np.tile(q, (k, 1)), np.zeros((k, len(q))), np.zeros((k, len(q)))
    return Trajectory({name: T}, sampler, np.linspace(0.0, T, n + 1))


def _double_support(guess):
    tr = guess[0]
    return tr.sample(np.array([tr.T]))[0][0]


# ---------------------------------------------------------------- (1) samples and sanity ------------
def test_fine_grid_counts_mesh_intervals():
    # knots of two phases with the junction listed twice (as Hermite-Simpson's trajectory does)
    nodes = np.concatenate([np.linspace(0, 0.2, 6), np.linspace(0.2, 0.5, 4)])
    tr = Trajectory({"flat": 0.2, "toe": 0.3}, None, nodes)
    grid = fine_grid(tr, 4)
    assert [g[0] for g in grid] == ["flat", "toe"]
    assert [len(g[3]) for g in grid] == [4 * 5 + 1, 4 * 3 + 1]
    assert grid[1][3][0] == pytest.approx(0.2) and grid[1][3][-1] == pytest.approx(0.5)
    with pytest.raises(ValueError):
        fine_grid(tr, 0)


def test_quadrature_is_exact_for_cubics():
    from gaitopt.verify.sampling import integrate as _integrate

    for n in (1, 2, 3, 4, 5, 8):  # Simpson, with the 3/8 rule closing an odd number of intervals
        t = np.linspace(0.0, 2.0, n + 1)
        exact = 2.0 if n > 1 else 6.0  # the trapezoid for a single interval
        assert _integrate(t**3 - t, t) == pytest.approx(exact, rel=1e-12)


def test_samples_are_the_trajectory_and_tau_is_rnea(problem, guess, report):
    tr = guess[0]
    assert len(report.t) == 4 * 10 + 1  # 11 knots, one phase
    q, v, a = tr.sample(report.t)
    assert np.allclose(report.q, q) and np.allclose(report.v, v) and np.allclose(report.a, a)
    m, d = problem.biped.chain, problem.biped.chain.createData()
    for k in (0, 7, 23, len(report.t) - 1):
        tau = pin.rnea(m, d, report.q[k], report.v[k], report.a[k])
        assert np.allclose(report.tau[k], tau, atol=1e-10)
        assert np.allclose(report.wrench[k], d.liMi[1].act(d.f[1]).vector, atol=1e-10)
    w = report.wrench
    ok = np.abs(w[:, 2]) > 1.0
    assert np.allclose(report.zmp[ok], np.column_stack([-w[ok, 4] / w[ok, 2], w[ok, 3] / w[ok, 2]]))
    assert report.phase == ["flat"] * len(report.t)


def test_static_pose_carries_the_weight(problem, guess):
    b = problem.biped
    q = _double_support(guess)
    r = verify(problem, _static(q), factor=4)
    mg = b.mass * b.gravity
    assert len(r.t) == 21
    assert np.allclose(r.wrench[:, 2], mg, rtol=1e-12)
    assert np.allclose(r.wrench[:, :2], 0.0, atol=1e-9)
    assert np.allclose(r.tau, pin.computeGeneralizedGravity(b.chain, b.chain.createData(), q), atol=1e-9)
    assert r.mean_vertical_grf == pytest.approx(mg, rel=1e-12)
    assert r.vertical_momentum_residual == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(r.impact["impulse"], 0.0, atol=1e-12)
    assert r.cost == pytest.approx(0.4 * np.sum(r.tau[0, 1:] ** 2) / r.step_length, rel=1e-12)


def test_guess_satisfies_its_construction(report, guess):
    """Periodic, flat landing at d = v T, and the solver's impact equal to Pinocchio's."""
    for name in ("landing_flat", "speed", "periodicity", "impact", "impulse", "rear_takeoff"):
        assert report.violations[name].value <= 1e-9, report.violations[name]
    assert report.step_length == pytest.approx(guess[0].T * 1.0)
    assert abs(report.twist_deg) < 1e-6 and report.toe_angle_deg == pytest.approx(0.0)
    assert report.impact["v_plus"].shape == (15,) and report.V_plus.shape == (20,)
    assert "torque_squared" in report.cost_terms and report.cost_terms["torque_squared"] == report.cost
    lines = report.summary().splitlines()
    for name in report.violations:
        assert sum(line.split()[0] == name for line in lines[1:]) == 1


# ---------------------------------------------------------------- (2) violations are named ----------
def test_large_accelerations_fail_the_torque_limits(problem, guess, report):
    tr, Vp, imp = guess

    def fast(t):
        q, v, a = tr.sample(t)
        return q, v, 20 * a
    r = verify(problem, Trajectory(tr.durations, fast, tr.knot_times), Vp, imp)
    assert not r.passed and "torque" in r.failed()
    lim = problem.biped.limits.torque[1:]
    expected = float(np.max(np.abs(r.tau[:, 1:]) / lim - 1))
    assert r.violations["torque"].value == pytest.approx(expected, rel=1e-12)
    assert r.violations["torque"].value > report.violations["torque"].value > TOL
    # the joint angles are those of the guess: the same (unrelated) verdict
    assert r.violations["joint_angle"].value == pytest.approx(report.violations["joint_angle"].value)


def test_zmp_ahead_of_the_toe_fails_flat_contact(problem, guess):
    """Standing still in the double-support pose with all the weight on the rear (stance) foot: the ZMP
    is the CoM's ground projection, ahead of the stance toe, so the ZMP row x_zmp <= 0 fails by
    (x_c f_z) / (m g L_p) = x_c / L_p."""
    b = problem.biped
    q = _double_support(guess)
    r = verify(problem, _static(q))
    xc = pin.centerOfMass(b.chain, b.chain.createData(), q)[0]
    assert xc > 0.05
    v = r.violations["flat_contact"]
    assert "x_zmp <= 0" in v.where and not r.passed and "flat_contact" in r.failed()
    assert v.value == pytest.approx(xc / b.foot_length, rel=1e-9)
    assert np.allclose(r.zmp[:, 0], xc) and r.violations["torque"].value <= TOL


def test_wrong_solver_impact_is_reported(problem, guess):
    tr, Vp, imp = guess
    Vp2 = Vp.copy()
    Vp2[10] += 1e-3
    r = verify(problem, tr, Vp2, imp)
    assert r.violations["impact"].value == pytest.approx(0.1, rel=1e-9)
    assert "V+[10]" in r.violations["impact"].where
    r = verify(problem, tr)  # no solver values: comparison skipped, the rest checked
    assert "impact" not in r.violations and r.notes


# ---------------------------------------------------------------- (3) user terms by name -------------
def test_user_path_event_and_cost_terms(problem, guess):
    b = problem.biped
    prob = _fresh(problem)
    prob.add_path_constraint("trunk_pitch", lambda c: c.rotation("trunk_center")[0, 2], lb=-0.087, ub=0.087)
    prob.add_event_constraint("toe_y", lambda e: e.position("sw_toe")[1], lb=0.2, ub=0.2)
    prob.add_cost("swing_height", lambda c: c.position("sw_sole")[2] ** 2, weight=1e3)
    q = _double_support(guess).copy()
    names = list(b.joint_names)
    q[names.index("st_ankle_pitch")] += 0.2  # lean the whole body: trunk pitch ~ 0.2 rad
    r = verify(prob, _static(q))
    d = b.chain.createData()
    pin.framesForwardKinematics(b.chain, d, q)
    R02 = d.oMf[b.chain.getFrameId("trunk_center")].rotation[0, 2]
    p_toe = d.oMf[b.chain.getFrameId("sw_toe")].translation
    z_sole = d.oMf[b.chain.getFrameId("sw_sole")].translation[2]
    assert abs(R02) > 0.1
    assert r.violations["trunk_pitch"].value == pytest.approx(abs(R02) - 0.087, rel=1e-9)
    assert "trunk_pitch" in r.failed() and "trunk_pitch" in r.summary()
    assert r.violations["toe_y"].value == pytest.approx(abs(p_toe[1] - 0.2), rel=1e-9)
    # d: half the two-step displacement, the second step mirrored in the landing sole's frame
    R_sole = d.oMf[b.chain.getFrameId("sw_sole")].rotation
    D = p_toe + R_sole @ np.diag([1.0, -1.0, 1.0]) @ p_toe
    assert r.step_length == pytest.approx(np.hypot(D[0], D[1]) / 2, rel=1e-12)
    assert r.cost_terms["swing_height"] == pytest.approx(1e3 * z_sole**2 * 0.4 / r.step_length, rel=1e-9)
    # within bounds on the upright guess
    r = verify(prob, guess[0], *guess[1:])
    assert r.violations["trunk_pitch"].value == 0.0


def test_two_phases_junction_and_toe_terms(problem):
    """A flat and a toe phase whose accelerations jump at the junction: the report holds each phase's own
    values on its side, and the toe-phase terms are evaluated on toe samples only."""
    prob = _fresh(problem, (FLAT, TOE))
    assert {"toe_contact", "passive_toe"} <= set(prob.path.names())
    b = problem.biped
    q0 = np.zeros(15)
    q0[[4, 11]] = -0.3, 0.3
    a_flat, a_toe = np.zeros(15), np.zeros(15)
    a_flat[4], a_toe[4] = 1.0, -1.0
    edges = np.array([0.2, 0.5])

    def sampler(t):
        ph = np.minimum(np.searchsorted(edges, t - 1e-12), 1)  # same convention as the HS sampler
        a = np.where(ph[:, None] == 0, a_flat, a_toe)
        return np.tile(q0, (len(t), 1)), np.zeros((len(t), 15)), a
    nodes = np.concatenate([np.linspace(0, 0.2, 3), np.linspace(0.2, 0.5, 4)])
    r = verify(prob, Trajectory({"flat": 0.2, "toe": 0.3}, sampler, nodes), factor=2)
    assert r.phase.count("flat") == 5 and r.phase.count("toe") == 7
    j = r.phase.index("toe")
    assert r.t[j - 1] == r.t[j] == pytest.approx(0.2)
    assert r.a[j - 1, 4] == 1.0 and r.a[j, 4] == -1.0
    # the static toe torque (the weight's moment about the toe line) is tau_0 = m_y
    mgL = b.mass * b.gravity * b.foot_length
    assert r.violations["passive_toe"].value == pytest.approx(np.max(np.abs(r.tau[j:, 0])) / mgL, rel=1e-12)
    assert "(toe)" in r.violations["passive_toe"].where and "(flat)" in r.violations["flat_contact"].where
    # the residual toe torque is reported, not a pass criterion; what it does to the motion decides: a toe
    # held still against the weight's moment would fall, so the simulated drift fails
    assert r.violations["passive_toe"].value > 1e-2 and "passive_toe" not in r.failed()
    assert "passive_toe_drift" in r.failed() and r.violations["passive_toe_drift"].value > 1.0  # per mm
    assert r.max_violation >= r.violations["passive_toe_drift"].value


# ---------------------------------------------------------------- (4) vertical momentum -------------
def test_vertical_momentum_formulas(problem, guess):
    """q(t) = q_m + (t - T/2) w, constant joint rates, ending with a real impact. The CoM momentum theorem
    gives int f_z dt = m g T + m (zc'(T-) - zc'(0)) and I_z = m (zc'(T+) - zc'(T-)), so
    residual = (zc'(T+) - zc'(0)) / (g T), all computed here with pin.centerOfMass."""
    b = problem.biped
    qm = _double_support(guess)
    w = np.zeros(15)
    names = list(b.joint_names)
    for n, rate in (("st_knee", 0.8), ("st_hip_pitch", -0.5), ("sw_knee", -1.0), ("sw_hip_pitch", 0.6)):
        w[names.index(n)] = rate
    T = 0.4

    def sampler(t):
        t = np.asarray(t)[:, None]
        return qm + (t - T / 2) * w, np.tile(w, (len(t), 1)), np.zeros((len(t), 15))
    r = verify(problem, Trajectory({"flat": T}, sampler, np.linspace(0, T, 11)), factor=4)
    m, g = b.mass, b.gravity

    def zc_dot(q, v):
        d = b.chain.createData()
        pin.centerOfMass(b.chain, d, q, v)
        return d.vcom[0][2]
    (q_0,), (v_0,), _ = sampler([0.0])
    (q_T,), (v_T,), _ = sampler([T])
    vz0, vzm = zc_dot(q_0, v_0), zc_dot(q_T, v_T)
    fm, fd = b.floating, b.floating.createData()
    pin.centerOfMass(fm, fd, b.floating_q(q_T), r.V_plus)
    vzp = fd.vcom[0][2]
    assert abs(vzm - vz0) > 1e-3 and abs(r.impact["impulse"][2]) > 1e-2  # a non-trivial case
    assert r.mean_vertical_grf * T == pytest.approx(m * g * T + m * (vzm - vz0), rel=1e-8)
    assert r.impact["impulse"][2] == pytest.approx(m * (vzp - vzm), rel=1e-8)
    assert r.vertical_momentum_residual == pytest.approx((vzp - vz0) / (g * T), rel=1e-6, abs=1e-9)
    assert abs(r.vertical_momentum_residual) > r.momentum_tolerance
    assert "vertical_momentum" in r.failed() and not r.passed
    # the same quantity from its definition, with a trapezoid on the fine grid
    int_fz = np.trapezoid(r.wrench[:, 2], r.t) if hasattr(np, "trapezoid") else np.trapz(r.wrench[:, 2], r.t)
    assert r.vertical_momentum_residual == pytest.approx(
        (int_fz + r.impact["impulse"][2] - m * g * T) / (m * g * T), abs=1e-5)
    assert math.isclose(r.mean_vertical_grf, int_fz / T, rel_tol=1e-4)


# ---------------------------------------------------------------- agreement with the optimiser's terms
def test_builtin_checks_agree_with_the_library_terms(problem, guess):
    """The same terms re-registered under other names are evaluated with their CasADi functions (as any
    user term): their violations equal the independent numpy/Pinocchio ones, on a two-phase step with a
    rolling toe and a real impact (only the friction cone differs, by its 1e-3 N smoothing)."""
    from dataclasses import replace

    prob = _fresh(problem, (FLAT, TOE))
    for reg in (prob.path, prob.events):
        for term in list(reg):
            if term.name != "impact":
                reg.add(replace(term, name=term.name + "_cas", check=None))
    b = problem.biped
    qm = _double_support(guess)
    w = np.zeros(15)
    names = list(b.joint_names)
    for n, rate in (("toe", 0.5), ("st_knee", 0.8), ("st_ankle_roll", 0.3), ("sw_knee", -1.0),
                    ("sw_hip_yaw", 0.4), ("sw_ankle_pitch", 0.6)):
        w[names.index(n)] = rate
    T = 0.4

    def sampler(t):
        t = np.asarray(t)[:, None]
        return qm + (t - T / 2) * w, np.tile(w, (len(t), 1)), np.tile(0.3 * w, (len(t), 1))
    r = verify(prob, Trajectory({"flat": 0.15, "toe": T - 0.15}, sampler, np.linspace(0, T, 9)))
    checked = 0
    for name, v in r.violations.items():
        if name.endswith("_cas") or name == "passive_toe_drift":  # the drift is a simulation, not a term
            continue
        vc = r.violations[name + "_cas"]
        tol = 1e-5 if name in ("flat_contact", "toe_contact", "impulse") else 1e-9
        assert vc.value == pytest.approx(v.value, rel=1e-9, abs=tol), (name, v, vc)
        if v.value > 1e-3 and name in prob.path:  # the same (first) worst sample
            assert vc.where.split(",")[0] == v.where.split(",")[0], (name, v, vc)
        checked += 1
    assert checked == 16  # every library term of gait B but the impact (toe_angle, final_toe_angle, leg_gap included)
    assert sum(v.value > 1e-3 for v in r.violations.values()) >= 10  # a demanding case


def test_trunk_tilt_bound_is_checked_by_pinocchio_as_the_nlp_imposes_it(problem, guess):
    """The optional trunk tilt bound (GaitSpec.max_trunk_tilt): its Pinocchio check equals its CasADi
    function's value on a step that tilts the trunk, fails a 1 deg bound there and passes a 60 deg one."""
    from gaitopt.problem import library as lib

    qm = _double_support(guess)
    names = list(problem.biped.joint_names)
    w = np.zeros(len(names))
    w[names.index("st_ankle_roll")], w[names.index("st_ankle_pitch")] = 0.4, 0.5
    T = 0.4

    def sampler(t):
        t = np.asarray(t)[:, None]
        return qm + (t - T / 2) * w, np.tile(w, (len(t), 1)), np.zeros((len(t), len(w)))
    tr = Trajectory({"flat": T}, sampler, np.linspace(0, T, 9))
    for deg, fails in ((1.0, True), (60.0, False)):
        v, vc = _checked_both_ways(problem, tr, lib.trunk_tilt_max(deg))
        assert vc.value == pytest.approx(v.value, rel=1e-9, abs=1e-12)
        assert (v.value > TOL) == fails, (deg, v)
    ends = sampler(np.array([0.0, T]))[0]
    cos_tilt = []
    for q in ends:
        data = problem.biped.chain.createData()
        pin.framesForwardKinematics(problem.biped.chain, data, q)
        cos_tilt.append(data.oMf[problem.biped.frame_id("trunk_center")].rotation[2, 2])
    assert min(cos_tilt) < math.cos(math.radians(1.0))  # the 1 deg case tilts beyond its bound


def test_leg_gap_is_checked_by_pinocchio_as_the_nlp_imposes_it(problem, guess):
    """The legs kept apart (library.leg_gap, a default term): its Pinocchio check equals its CasADi
    function's value on a step that swings the swing leg across the stance one (hip roll), and the
    verification fails a gap the step breaks and passes one it keeps; the gap measured here from the
    frames directly, in the trunk's frame, crosses zero."""
    from gaitopt.problem import library as lib

    qm = _double_support(guess)
    names = list(problem.biped.joint_names)
    w = np.zeros(len(names))
    w[names.index("sw_hip_roll")] = -1.2  # rad/s: the swing leg swings inwards, past the stance leg
    T = 0.4

    def sampler(t):
        t = np.asarray(t)[:, None]
        return qm + t * w, np.tile(w, (len(t), 1)), np.zeros((len(t), len(w)))
    tr = Trajectory({"flat": T}, sampler, np.linspace(0, T, 9))
    model, data = problem.biped.chain, problem.biped.chain.createData()
    gaps = []
    for q in sampler(np.linspace(0, T, 41))[0]:
        pin.framesForwardKinematics(model, data, q)
        ey = data.oMf[problem.biped.frame_id("trunk_center")].rotation[:, 1]
        gaps.append(ey @ (data.oMf[problem.biped.frame_id("sw_ankle_pitch")].translation
                          - data.oMf[problem.biped.frame_id("st_ankle_pitch")].translation))
    assert max(gaps) > 0.1 and min(gaps) < 0.0  # the ankles start apart and cross
    for gap, fails in ((0.08, True), (min(gaps) - 0.01, False)):
        v, vc = _checked_both_ways(problem, tr, lib.leg_gap(gap))  # in place of the default (the foot's width)
        assert vc.value == pytest.approx(v.value, rel=1e-9, abs=1e-12)
        assert (v.value > TOL) == fails, (gap, v)
        if fails:  # per 0.01 m: the worst ankle gap found above, below the bound
            assert v.value == pytest.approx((gap - min(gaps)) / 0.01, rel=0.05)
