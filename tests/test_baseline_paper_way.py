"""The paper's-way baseline (gaitopt/baseline/paper_way.py): the spline NLP in its raw parameters,
solved by SLSQP with finite differences. Runs on a tiny grid (2 intervals) so that it cannot rot."""

import casadi as ca
import numpy as np
import pytest

pytest.importorskip("scipy")

from scipy.optimize import approx_fprime  # noqa: E402

from gaitopt.baseline import paper_way  # noqa: E402
from gaitopt.problem import gait_a  # noqa: E402
from gaitopt.transcription.guess import impact_guess, swing_trajectory  # noqa: E402


@pytest.fixture(scope="module")
def tiny():
    prob = gait_a(1.0)
    first = swing_trajectory(prob)
    nlp = paper_way.build(prob, nodes=2)
    nlp.method.guess_from(prob, nlp.tp.layout, first, impact_guess(prob, first))
    return prob, nlp


def test_unknowns_are_the_raw_spline_parameters(tiny):
    _, nlp = tiny
    assert set(nlp.params.blocks) == {"spline.q_i", "spline.v_i", "spline.q_int", "spline.q_f", "spline.v_f", "flat.T"}
    assert set(nlp.dropped) == {"flat.lift_q", "flat.lift_v", "flat.lift_a", "flat/integral", "impact"}


def test_eliminated_rows_hold_identically(tiny):
    """At x = X(p) the lifting, integral and impact rows of the spline NLP vanish, for any p."""
    _, nlp = tiny
    lbx, ubx = nlp.params.bounds()
    rng = np.random.default_rng(3)
    for p in (nlp.p0(), np.clip(nlp.p0() + 0.05 * rng.normal(size=nlp.params.size), lbx, ubx)):
        g = np.array(nlp.tp.g_fn(np.array(nlp.full(p)).ravel())).ravel()
        for r in nlp.tp.rows:
            if r.name in nlp.dropped:
                assert np.max(np.abs(g[r.indices()])) <= 1e-10, r.name


def test_finite_differences_match_exact_derivatives(tiny):
    """scipy's forward differences (step sqrt(eps), as SLSQP takes them) of the cost and constraints
    agree with CasADi's exact Jacobian to 1e-4 of each row's scale."""
    _, nlp = tiny
    p0 = nlp.p0()
    lbx, ubx = nlp.params.bounds()
    free = np.where(lbx < ubx)[0]
    p = ca.MX.sym("p", nlp.params.size)
    out = ca.vertcat(*nlp.model(p))
    exact = np.array(ca.Function("J", [p], [ca.jacobian(out, p)])(p0))[:, free]

    def fun(y):
        q = p0.copy()
        q[free] = y
        return np.concatenate([np.array(o).ravel() for o in nlp.model(q)])

    fd = approx_fprime(p0[free], fun, np.sqrt(np.finfo(float).eps))
    scale = np.maximum(1.0, np.max(np.abs(exact), axis=1, keepdims=True))
    assert np.max(np.abs(fd - exact) / scale) <= 1e-4


def test_slsqp_reduces_cost_and_violation(tiny):
    """Ten SLSQP iterations from the first guess cut its cost (120474 N^2.m.s) by more than half. (Its
    largest violation is not monotone along SQP iterates, so it is not asserted here.)"""
    _, nlp = tiny
    cost0, _, _ = nlp.evaluate(nlp.p0())
    res = paper_way.solve(nlp, max_iter=10)
    assert res.iterations == 10 and not res.success
    n_free = int(np.sum(np.subtract(*nlp.params.bounds()[::-1]) > 0))
    assert res.evaluations > 10 * n_free  # forward differences: n model evaluations per gradient
    assert res.cost < 0.5 * cost0
    assert np.isfinite(res.max_scaled_violation)
    assert 0.0 < res.model_time < res.wall_time
    assert res.values["impact.V_plus"].shape == (20, 1)
