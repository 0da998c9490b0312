"""The NLP's assembled derivatives (per-point Hessians and Jacobians mapped over the mesh) equal
CasADi's automatic ones of the same problem, and the layout is the one place that knows the vector."""

import casadi as ca
import numpy as np
import pytest

from gaitopt.problem import gait_a, gait_b
from gaitopt.transcription.hermite_simpson import HermiteSimpson
from gaitopt.transcription.layout import Layout
from gaitopt.transcription.nlp import J_REF, transcribe
from gaitopt.transcription.spline import PaperSpline


@pytest.mark.parametrize("rate", [None, 0.05], ids=["", "torque-rate"])
@pytest.mark.parametrize("gait", [gait_a, gait_b], ids=["A", "B"])
@pytest.mark.parametrize("method", [HermiteSimpson(4), HermiteSimpson(4, grade=1), PaperSpline(4)],
                         ids=["dt", "dt-graded", "spline"])
def test_structured_derivatives_equal_automatic(method, gait, rate):
    prob = gait(1.0, trunk_roll_zero=True, torque_rate=rate)
    tp = transcribe(prob, method)
    tp.speed = 1.3  # the NLP's parameter p: derivatives at another speed than the problem's
    H = tp.solver.get_function("nlp_hess_l")
    Jg = tp.solver.get_function("nlp_jac_g")
    x = ca.MX.sym("x", tp.layout.size)
    lf, lg = ca.MX.sym("lf"), ca.MX.sym("lg", len(tp.lbg))
    f = ca.sum1(tp.cost_terms(x)) / J_REF
    g = tp.g_fn(x)
    Ha = ca.Function("Ha", [x, lf, lg], [ca.triu(ca.hessian(lf * f + ca.dot(lg, g), x)[0])])
    Ja = ca.Function("Ja", [x], [ca.jacobian(g, x)])
    rng = np.random.default_rng(7)
    x0 = 0.3 * rng.normal(size=tp.layout.size)
    for ph in prob.phases:
        x0[tp.layout.blocks[f"{ph.name}.T"].offset] = 2.0  # T = 0.2 s per phase (scale 0.1)
    l0 = rng.normal(size=len(tp.lbg))
    h1, h2 = np.array(H(x0, tp.speed, 1.3, l0)), np.array(Ha(x0, 1.3, l0))
    j1, j2 = np.array(Jg(x0, tp.speed)[1]), np.array(Ja(x0))
    assert np.max(np.abs(h1 - h2)) <= 1e-9 * max(1.0, np.max(np.abs(h2)))
    assert np.max(np.abs(j1 - j2)) <= 1e-9 * max(1.0, np.max(np.abs(j2)))


def test_layout_pack_unpack_roundtrip():
    lay = Layout()
    lay.add("a", (3, 2), lb=-1, ub=1, x0=0.5, scale=[1.0, 2.0, 4.0])
    lay.add("T", (1, 1), lb=0.1, ub=2.0, x0=0.4, scale=0.1)
    vals = {"a": np.arange(6.0).reshape(3, 2), "T": np.array([[0.7]])}
    x = lay.pack(vals)
    back = lay.unpack(x)
    np.testing.assert_array_equal(back["a"], vals["a"])
    assert back["T"][0, 0] == pytest.approx(0.7)
    # scaled: the NLP sees values of order one
    assert x[lay.blocks["T"].offset] == pytest.approx(7.0)
    with pytest.raises(ValueError):
        lay.add("a", (1, 1))


def test_row_blocks_name_every_constraint():
    prob = gait_a(1.0)
    tp = transcribe(prob, HermiteSimpson(4))
    names = {r.name for r in tp.rows}
    for term in prob.path:
        assert f"flat/{term.name}" in names
    for term in prob.events:
        assert term.name in names
    total = sum(r.size for r in tp.rows if r.kind != "path-term")
    assert total == len(tp.lbg)


@pytest.mark.parametrize("method", [HermiteSimpson(4), HermiteSimpson(4, grade=1), PaperSpline(4)],
                         ids=["dt", "dt-graded", "spline"])
def test_first_guess_satisfies_lifting_and_integral_rows(method):
    """From the first guess, the rows that only define variables (the spline's lifted samples, the
    cost integrals) hold, so Ipopt starts with the guess's true cost. (The lifted q samples may be clipped
    to the joint limits between the knots, so spline.lift_q is not checked.)"""
    from gaitopt.transcription.guess import swing_trajectory

    prob = gait_a(1.0)
    prob.add_cost("speeds", lambda c: ca.sumsqr(c.v), weight=1.0)  # two integrals per phase
    tp = transcribe(prob, method)
    first = swing_trajectory(prob)
    method.guess_from(prob, tp.layout, first, {})
    tp.initialise_integrals()
    x0 = np.clip(tp.layout.initial(), *tp.layout.bounds())
    g = np.array(tp.g_fn(x0)).ravel()
    names = [r.name for r in tp.rows]
    assert "flat/integral" in names
    for r in tp.rows:
        if r.name == "flat/integral" or (r.name.startswith("spline.lift") and r.name != "spline.lift_q"):
            assert np.max(np.abs(g[r.indices()])) <= 1e-9, r.name
    assert np.all(np.array(tp.cost_terms(x0)) > 0.0)


def test_torque_rate_term_equals_pinocchio_on_the_points():
    """The NLP's torque-rate penalty (GaitSpec.torque_rate, lifted as rate sums) equals t_c^2 (1/d)
    sum_i ||tau_i+1 - tau_i||^2 / dt_i over the points, the torques from Pinocchio's RNEA; from the
    first guess the rate-sum rows hold (Ipopt starts with the guess's true penalty)."""
    import pinocchio as pin

    from gaitopt.transcription.guess import swing_trajectory

    tc = 0.02
    prob = gait_b(1.0, torque_rate=tc)
    method = HermiteSimpson(4, grade=1)
    tp = transcribe(prob, method)
    method.guess_from(prob, tp.layout, swing_trajectory(prob), {})
    tp.initialise_integrals()
    x0 = np.clip(tp.layout.initial(), *tp.layout.bounds())
    g = np.array(tp.g_fn(x0)).ravel()
    for ph in prob.phases:
        assert np.max(np.abs(g[tp.rows_of(f"{ph.name}/rate_sum")[0].indices()])) <= 1e-9
    values, chain = tp.layout.unpack(x0), prob.biped.chain
    data, nq, total, T_all = chain.createData(), prob.biped.dims.nq, 0.0, 0.0
    for ph in prob.phases:
        z, T = values[f"{ph.name}.z"], float(values[f"{ph.name}.T"].ravel()[0])
        tau = np.array([pin.rnea(chain, data, z[:nq, i], z[nq:2 * nq, i], z[2 * nq:, i]) for i in range(z.shape[1])])
        t = T * np.array(method.samples(prob, tp.layout.symbols(ca.MX.sym("x", tp.layout.size)))[
            prob.phase_names().index(ph.name)].s)
        total += np.sum(np.sum(np.diff(tau[:, 1:], axis=0) ** 2, axis=1) / np.diff(t))
        T_all += T
    terms = dict(zip(prob.cost_names(), np.array(tp.cost_terms(x0)).ravel()))
    assert terms["torque_rate"] == pytest.approx(tc ** 2 * total / (prob.speed * T_all), rel=1e-9)
    assert terms["torque_rate"] > 0 and list(terms) == ["torque_squared", "torque_rate"]
