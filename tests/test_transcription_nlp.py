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


@pytest.mark.parametrize("rate", [None, 0.05, "between"], ids=["", "torque-rate", "torque-rate-between"])
@pytest.mark.parametrize("gait", [gait_a, gait_b], ids=["A", "B"])
@pytest.mark.parametrize("method", [HermiteSimpson(4), HermiteSimpson(4, grade=1), PaperSpline(4)],
                         ids=["dt", "dt-graded", "spline"])
def test_structured_derivatives_equal_automatic(method, gait, rate):
    """(With the rate through the quarter points, its rows are CasADi's beside the structured rest.)"""
    if rate == "between" and method.name != "dt":
        pytest.skip("the quarter points are dt's interpolant")
    between = rate == "between"
    prob = gait(1.0, trunk_roll_zero=True, torque_rate=0.05 if between else rate, torque_rate_between=between)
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


def _at_first_guess(prob, method):
    """The NLP and its x at the first guess, where the rate-sum rows hold."""
    from gaitopt.transcription.guess import swing_trajectory

    tp = transcribe(prob, method)
    method.guess_from(prob, tp.layout, swing_trajectory(prob), {})
    tp.initialise_integrals()
    x0 = np.clip(tp.layout.initial(), *tp.layout.bounds())
    g = np.array(tp.g_fn(x0)).ravel()
    for ph in prob.phases:
        assert np.max(np.abs(g[tp.rows_of(f"{ph.name}/rate_sum")[0].indices()])) <= 1e-9
    return tp, x0


def test_torque_rate_term_equals_pinocchio_on_the_points():
    """The NLP's torque-rate penalty (GaitSpec.torque_rate, lifted as rate sums) equals t_c^2 (1/d)
    sum_i ||tau_i+1 - tau_i||^2 / dt_i over the points, the torques from Pinocchio's RNEA; from the
    first guess the rate-sum rows hold (Ipopt starts with the guess's true penalty)."""
    import pinocchio as pin

    tc = 0.02
    prob = gait_b(1.0, torque_rate=tc)
    method = HermiteSimpson(4, grade=1)
    tp, x0 = _at_first_guess(prob, method)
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


def test_torque_rate_between_equals_pinocchio_on_the_4x_grid():
    """With GaitSpec.torque_rate_between the penalty's sum runs through the knots, the quarter points
    and the midpoints in time order (the verification's 4x grid): it equals t_c^2 (1/d) sum over those
    samples of ||tau_j+1 - tau_j||^2 / dt_j, the torques from Pinocchio's RNEA at the points' own z and at
    the quarter points' interpolant (the trajectory's sampler), and it exceeds the points-only penalty
    of the same guess."""
    import pinocchio as pin

    tc = 0.02
    prob = gait_b(1.0, torque_rate=tc, torque_rate_between=True)
    method = HermiteSimpson(4, grade=1)
    tp, x0 = _at_first_guess(prob, method)
    values, chain = tp.layout.unpack(x0), prob.biped.chain
    traj, mesh = method.trajectory(prob, values), method.mesh_for(prob)
    data, nq, total, t0 = chain.createData(), prob.biped.dims.nq, 0.0, 0.0
    for ph in prob.phases:
        z, T, kn = values[f"{ph.name}.z"], traj.durations[ph.name], mesh.knots(ph.name)
        tau, t = [], []
        for i in range(len(kn) - 1):
            for frac in (0.0, 0.25, 0.5, 0.75):
                ti = t0 + T * (kn[i] + frac * (kn[i + 1] - kn[i]))
                if frac in (0.0, 0.5):  # a point: its own z
                    p = 2 * i + (frac > 0)
                    tau.append(pin.rnea(chain, data, z[:nq, p], z[nq:2 * nq, p], z[2 * nq:, p]))
                else:
                    q, v, a = traj.sample(np.array([ti]))
                    tau.append(pin.rnea(chain, data, q[0], v[0], a[0]))
                t.append(ti)
        tau.append(pin.rnea(chain, data, z[:nq, -1], z[nq:2 * nq, -1], z[2 * nq:, -1]))
        t.append(t0 + T)
        tau = np.array(tau)
        total += np.sum(np.sum(np.diff(tau[:, 1:], axis=0) ** 2, axis=1) / np.diff(t))
        t0 += T
    terms = dict(zip(prob.cost_names(), np.array(tp.cost_terms(x0)).ravel()))
    assert terms["torque_rate"] == pytest.approx(tc ** 2 * total / (prob.speed * t0), rel=1e-9)
    points_only, x1 = _at_first_guess(gait_b(1.0, torque_rate=tc), method)
    on_points = dict(zip(prob.cost_names(), np.array(points_only.cost_terms(x1)).ravel()))["torque_rate"]
    assert 0 < on_points < terms["torque_rate"]


def test_torque_rate_between_is_dts_and_needs_a_rate():
    """The spline method (the dt pipeline's warm-start stage) keeps the rate on its own samples: the
    same NLP rows as without ``between``."""
    from gaitopt.errors import InputError

    problems = [gait_a(1.0, torque_rate=0.02, torque_rate_between=b) for b in (False, True)]
    rows = [[(r.name, r.size) for r in transcribe(prob, PaperSpline(4)).rows] for prob in problems]
    assert rows[0] == rows[1] and ("flat/rate_sum", 1) in rows[0]
    with pytest.raises(InputError, match="needs a torque rate"):
        gait_a(1.0, torque_rate_between=True)


class _Opaque(ca.Callback):
    """A Function that evaluates and has no derivatives, as a compiled library's External."""

    def __init__(self, f):
        ca.Callback.__init__(self)
        self.f = f
        self.construct(f"{f.name()}_opaque", {})

    def get_n_in(self):
        return self.f.n_in()

    def get_n_out(self):
        return self.f.n_out()

    def get_sparsity_in(self, i):
        return self.f.sparsity_in(i)

    def get_sparsity_out(self, i):
        return self.f.sparsity_out(i)

    def eval(self, args):
        return [ca.DM(v) for v in self.f.call(args)]


def test_torque_rate_between_with_compiled_derivatives(monkeypatch):
    """Compiled per-point Functions have no derivatives of their own. The rate through the quarter
    points must not need them: CasADi differentiates g itself (for its multipliers), and the first
    version of these rows failed there once the compiled library was cached. Opaque Functions stand in
    for the library here; the NLP builds, and its Hessian and Jacobian equal the interpreted ones."""
    from collections import OrderedDict

    import gaitopt.transcription.nlp as nlp

    keep = []

    def opaque(fns):
        keep.extend(_Opaque(f) for f in fns)
        return keep[-len(fns):]

    prob, method = gait_b(1.0, torque_rate=0.05, torque_rate_between=True), HermiteSimpson(4)
    plain = transcribe(prob, method)
    monkeypatch.setattr(nlp, "compile_functions", opaque)
    monkeypatch.setattr(nlp, "_NODE_FUNCTIONS", OrderedDict())
    fake = transcribe(prob, method, compile=True)
    assert len(keep) == 2 * 4  # per phase: Jf, Hf, (y, dy/dz), the quarter points' Hessian
    rng = np.random.default_rng(3)
    x0 = 0.3 * rng.normal(size=plain.layout.size)
    for ph in prob.phases:
        x0[plain.layout.blocks[f"{ph.name}.T"].offset] = 2.0
    l0 = rng.normal(size=len(plain.lbg))
    for name, args in (("nlp_hess_l", (x0, 1.0, 1.3, l0)), ("nlp_jac_g", (x0, 1.0))):
        a, b = (np.array(tp.solver.get_function(name).call(list(args))[-1]) for tp in (plain, fake))
        assert a.size > 1000
        assert np.max(np.abs(a - b)) <= 1e-12 * max(1.0, np.max(np.abs(a))), name
