"""The paper's parameterisation (gaitopt/transcription/spline.py) and its toe subphase as a path with
the zero-dynamics time law (gaitopt/transcription/toe_path.py).

One coarse solve of gait B (5 grid intervals, the pipeline's spline path: gait A's spline optimum,
then gait B's time-law spline from it by one toe rise (starts=1), ~30 s) is shared by the tests that need an optimum.
"""

import casadi as ca
import numpy as np
import pytest

from gaitopt.errors import InputError
from gaitopt.problem import gait_a, gait_b
from gaitopt.robot.model import NQ
from gaitopt.transcription import toe_path as tp_mod
from gaitopt.transcription.layout import Layout
from gaitopt.transcription.spline import PaperSpline
from gaitopt.transcription.toe_path import SDOT_MIN, ToePath, closed_form_sdot, hs_defects, hs_interpolate, path_eval

NODES = 5


@pytest.fixture(scope="module")
def outcome():
    from gaitopt.solve.pipeline import Schedule, solve_gait

    return solve_gait(gait_b(1.0), Schedule(method="spline", nodes=NODES, starts=1))


def _numeric(values):
    return {k: (float(np.ravel(v)[0]) if np.size(v) == 1 else np.asarray(v, dtype=float)) for k, v in values.items()}


def _path_params(values):
    v = _numeric(values)
    return [np.ravel(p) for p in ToePath.params(v, np.ravel(v["spline.q_int"]), np.ravel(v["spline.v_int"]))]


# --- the path and the collocation, without a solve ------------------------------------------------
def test_path_boundary_conditions_and_derivatives():
    """q_r(0) = q_int, q_r(1) = q_f, the tangents m0 = v_int / sdot(0) and m1, and dq/ds, d2q/ds2 equal
    central differences of q_r; the lifted states at s = 0 give the heel-off velocity v_int back."""
    rng = np.random.default_rng(11)
    q0, v0, q1, m1 = (rng.normal(size=NQ) for _ in range(4))
    sdot0 = 17.0
    tp = ToePath(3)
    var = {"spline.sdot0": sdot0, "spline.q_f": q1, "spline.dq_f": m1,
           tp.block: np.vstack([np.linspace(0, 1, 7), np.full(7, sdot0), rng.normal(size=7)])}
    pq0, pm0, pq1, pm1 = tp.params(var, q0, v0)
    np.testing.assert_allclose(pm0 * sdot0, v0, rtol=1e-14)
    q, dq, ddq = path_eval(pq0, pm0, pq1, pm1, np.array([0.0, 1.0]))
    np.testing.assert_allclose(q[:, 0], q0, atol=1e-14)
    np.testing.assert_allclose(q[:, 1], q1, atol=1e-14)
    np.testing.assert_allclose(dq[:, 0], pm0, atol=1e-14)
    np.testing.assert_allclose(dq[:, 1], m1, atol=1e-14)
    s, e = np.array([0.3, 0.71]), 1e-5
    qp, dqp, _ = path_eval(pq0, pm0, pq1, pm1, s + e)
    qm, dqm, _ = path_eval(pq0, pm0, pq1, pm1, s - e)
    _, dq, ddq = path_eval(pq0, pm0, pq1, pm1, s)
    np.testing.assert_allclose(dq, (qp - qm) / (2 * e), atol=1e-8)
    np.testing.assert_allclose(ddq, (dqp - dqm) / (2 * e), atol=1e-8)
    Q, V, A = tp.points(var, q0, v0)
    np.testing.assert_allclose(Q[:, 0], q0, atol=1e-14)
    np.testing.assert_allclose(V[:, 0], v0, atol=1e-12)  # velocity continuous at heel-off
    np.testing.assert_allclose(Q[:, -1], q1, atol=1e-14)
    np.testing.assert_allclose(V[:, -1], m1 * sdot0, atol=1e-12)
    # symbolic and numeric evaluations agree
    lam = ca.MX.sym("lam", 1, 4)
    f = ca.Function("p", [lam], list(path_eval(ca.DM(pq0), ca.DM(pm0), ca.DM(pq1), ca.DM(pm1), lam)))
    x = np.array([0.0, 0.2, 0.9, 1.0])
    for a, b in zip(f(x), path_eval(pq0, pm0, pq1, pm1, x)):
        np.testing.assert_allclose(np.array(a), b, atol=1e-12)


def test_collocation_is_exact_for_a_cubic_and_the_interpolant_reproduces_it():
    """The separated Hermite-Simpson rule and its interpolant are exact for lambda(t) cubic: defects
    vanish, and lambda, lambdadot, lambdaddot are reproduced between the points."""
    T, M = 0.08, 4
    c = np.array([0.0, 9.0, 40.0, 300.0])  # lambda = c0 + c1 t + c2 t^2 + c3 t^3
    lam = lambda t: c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3  # noqa: E731
    dlam = lambda t: c[1] + 2 * c[2] * t + 3 * c[3] * t**2  # noqa: E731
    ddlam = lambda t: 2 * c[2] + 6 * c[3] * t  # noqa: E731
    t = T * np.arange(2 * M + 1) / (2 * M)
    path = np.vstack([lam(t), dlam(t), ddlam(t)])
    for d in hs_defects(path[0:1], path[1:2], path[2:3], T / M):
        assert np.max(np.abs(d)) <= 1e-10
    tt = np.linspace(0, T, 37)
    for got, want in zip(hs_interpolate(path, T, tt), (lam(tt), dlam(tt), ddlam(tt))):
        np.testing.assert_allclose(got, want, atol=1e-9)


def test_toe_options_and_layouts():
    """Gait B's default toe subphase is the time law (its blocks), "time-cubic" keeps the cubic in time
    (v_f, no path states), gait A is the same either way, and an unknown option is refused."""
    def blocks(method, prob):
        lay = Layout()
        method.declare(prob, lay)
        return set(lay.blocks)

    b = gait_b(1.0)
    law = blocks(PaperSpline(4), b)
    assert {"toe.path", "toe.sdot_bound", "spline.sdot0", "spline.dq_f"} <= law and "spline.v_f" not in law
    cubic = blocks(PaperSpline(4, toe="time-cubic"), b)
    assert "spline.v_f" in cubic and not {"toe.path", "spline.sdot0", "spline.dq_f"} & cubic
    a = gait_a(1.0)
    assert blocks(PaperSpline(4), a) == blocks(PaperSpline(4, toe="time-cubic"), a)
    with pytest.raises(InputError):
        PaperSpline(4, toe="bezier")


# --- on the coarse optimum ------------------------------------------------------------------------
def test_time_law_spline_converges_and_verifies(outcome):
    assert [(s.gait, s.method.name) for s in outcome.stages] == [("A", "spline"), ("B", "spline")]
    assert outcome.final.result.success, outcome.final.result.status
    assert outcome.report.passed, outcome.report.summary()
    T = outcome.trajectory.durations
    assert T["flat"] > 0 and T["toe"] > 0
    assert np.radians(5.0) - 1e-6 <= outcome.values["spline.q_f"][0, 0] <= np.radians(45.0) + 1e-6


def test_lifted_states_and_boundary_conditions(outcome):
    """lambda(0) = 0, lambda(T_r) = 1, lambdadot(0) = sdot(0), sdot > 0 at the points and between them
    (the sampler's interpolant on a 50x finer grid), and the sampler at the points is the lifted z."""
    v = outcome.values
    P = v["toe.path"]
    assert P[0, 0] == pytest.approx(0.0, abs=1e-12) and P[0, -1] == pytest.approx(1.0, abs=1e-12)
    assert P[1, 0] == pytest.approx(float(v["spline.sdot0"][0, 0]), rel=1e-8)
    assert np.all(P[1] >= SDOT_MIN) and np.all(np.diff(P[0]) > 0)
    Tr = float(v["toe.T"][0, 0])
    lam, ld, _ = hs_interpolate(P, Tr, np.linspace(0, Tr, 50 * 2 * NODES + 1))
    assert np.all(ld > 0) and np.all(np.diff(lam) > 0)
    Tf = outcome.trajectory.durations["flat"]
    s = np.arange(2 * NODES + 1) / (2 * NODES)
    q, qd, a = outcome.trajectory.sample(Tf + Tr * s[1:])  # the sampler returns the toe phase there
    z = v["toe.z"]
    np.testing.assert_allclose(q.T, z[:NQ, 1:], atol=1e-8)
    np.testing.assert_allclose(qd.T, z[NQ:2 * NQ, 1:], atol=1e-7)
    np.testing.assert_allclose(a.T, z[2 * NQ:, 1:], atol=1e-4)  # the NLP's Gamma_0 = 0 to its tolerance
    # heel-off: q0 = 0 with zero rate, the state continuous with the flat subphase's
    qa, va, _ = outcome.trajectory.sample(np.array([Tf - 1e-9, Tf + 1e-9]))
    np.testing.assert_allclose(qa[0], qa[1], atol=1e-6)
    np.testing.assert_allclose(va[0], va[1], atol=1e-5)
    assert abs(qa[1, 0]) <= 1e-8 and abs(va[1, 0]) <= 1e-6


def test_passive_toe_on_the_verification_grid(outcome):
    """Gamma_0 by pin.rnea on the verification's 4x finer grid vanishes (the sampler's sddot is (31)),
    and the toe simulated by its zero dynamics displaces no frame by more than 1 mm; the speed limits hold
    there (the path's speed hull)."""
    rep = outcome.report
    prob = outcome.problem
    toe = np.array([p == "toe" for p in rep.phase])
    mgl = prob.biped.mass * prob.biped.gravity * prob.biped.foot_length
    assert np.max(np.abs(rep.tau[toe, 0])) / mgl <= 1e-8
    assert rep.violations["passive_toe_drift"].value <= 1.0  # per mm of a frame's displacement
    assert np.all(np.abs(rep.v[toe]) <= prob.biped.limits.velocity * (1 + 1e-9))
    Tf, Tr = outcome.trajectory.durations["flat"], outcome.trajectory.durations["toe"]
    _, qd, _ = outcome.trajectory.sample(Tf + np.linspace(1e-9, Tr - 1e-9, 40 * NODES + 1))
    assert np.all(np.abs(qd) <= prob.biped.limits.velocity * (1 + 1e-9))


def test_collocated_time_law_matches_the_closed_form(outcome):
    """The paper's (22): sdot(s) = sqrt(I(0)^2 sdot(0)^2 - 2 V(s)) / I(s), V by fine quadrature of I G
    along the optimal path, equals the collocated lambdadot_k within the collocation error (5e-6 measured
    at 5 intervals), and T_r = int ds / sdot (26) the NLP's T_r. Its ingredients: G = m g x_G and
    sigma = I sdot is the angular momentum about the toe axis."""
    prob, v = outcome.problem, outcome.values
    pars = _path_params(v)
    P = v["toe.path"]
    sdot0 = float(v["spline.sdot0"][0, 0])
    sd, Tr, Imin = closed_form_sdot(prob.dyn, *pars, sdot0, P[0], fine=2000)
    assert np.max(np.abs(sd - P[1]) / P[1]) <= 1e-4
    assert Tr == pytest.approx(float(v["toe.T"][0, 0]), rel=5e-5)
    assert Imin > 0.1  # (23): I(s) stays away from 0 (kg.m^2)
    If, Gf = tp_mod.path_functions(prob.dyn)
    q, dq, _ = path_eval(*pars, np.array([0.0, 0.5, 1.0]))
    mg = prob.biped.mass * prob.biped.gravity
    for k in range(3):
        assert float(Gf(q[:, k])) == pytest.approx(mg * float(prob.dyn.com(q[:, k])[0]), abs=1e-9)
        sig = float(prob.dyn.angular_momentum(q[:, k], dq[:, k] * 20.0)[1])
        assert sig == pytest.approx(20.0 * float(If(q[:, k], dq[:, k])), rel=1e-10)
