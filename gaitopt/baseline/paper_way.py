"""The paper's way of solving its spline parameterisation: SQP with finite-difference gradients.

Tlalolini et al. (2011) solved their cubic-spline parameterisation (Section III) with MATLAB's fmincon
(SQP) and finite-difference gradients. This module reproduces that setting with gaitopt's own problem,
as a baseline for ``scripts/benchmark.py``:

* the unknowns p are the raw spline parameters of :class:`~gaitopt.transcription.spline.PaperSpline`
  (knot states ``spline.*`` and the phase durations ``<phase>.T``), scaled as in its NLP;
* the constraints and the cost are *those of the spline NLP*, built once by
  :func:`~gaitopt.transcription.nlp.transcribe` and evaluated at x = X(p), where X fills in the NLP's
  auxiliary unknowns as functions of p:

      z_i      = (q, v, a)(t_i) of the spline at the grid points (the lifted samples),
      V+, I    = the impact map (12) ``dyn.impact`` at the pre-impact state (q_f, v_f),
      integral = the Simpson quadrature of the cost integrand.

  The rows that tie those auxiliaries to p (``*.lift_*``, ``*/integral``, the ``impact`` event) then
  hold identically (the impact's to round-off) and are dropped; every other row (path constraints at
  the grid points, hull limits, events) is kept with its bounds and scale. The impact is eliminated,
  as the paper's impact model does, rather than kept as 26 more unknowns;
* scipy's SLSQP (Kraft's SQP with a BFGS Hessian) minimises J(p) / J_REF with both the gradient and
  the constraint Jacobian left to scipy's forward differences (step sqrt(eps) = 1.5e-8 on the scaled
  p, fmincon's default), ``ftol`` = 1e-8 (Ipopt's ``tol`` in the gaitopt NLPs). Each model evaluation
  returns the cost and all constraints at once and is cached, so one finite-difference gradient costs
  n + 1 model evaluations, n the number of free unknowns.

Counts reported: SLSQP iterations, model evaluations (distinct points at which f and g were
computed), wall time (s).
"""

from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from gaitopt.transcription.blocks import IMPULSE, V_PLUS
from gaitopt.transcription.layout import Layout
from gaitopt.transcription.nlp import J_REF, transcribe
from gaitopt.transcription.spline import PaperSpline

if TYPE_CHECKING:
    from gaitopt.problem.gait import GaitProblem
    from gaitopt.transcription.base import Trajectory
    from gaitopt.transcription.nlp import Transcribed
    from gaitopt.verify.report import VerificationReport

FTOL = 1e-8  #: SLSQP's ``ftol``, the gaitopt NLPs' Ipopt ``tol``


@dataclass
class PaperWayNLP:
    """The spline NLP in its raw parameters p (scaled): ``model(p) -> (f, c_eq, c_in)`` with
    f = J / J_REF, c_eq = 0 and c_in >= 0 (SLSQP's convention), and ``full(p)`` = X(p), the lifted
    NLP's scaled decision vector."""

    problem: "GaitProblem"
    method: PaperSpline
    tp: "Transcribed"  #: the lifted spline NLP
    params: Layout  # the raw unknowns p
    model: ca.Function
    full: ca.Function
    dropped: list[str]  # row blocks of the lifted NLP that hold identically at x = X(p)
    build_time: float

    def p0(self) -> np.ndarray:
        """Scaled initial p from the lifted layout's initial guess."""
        return self.params.pack({name: self.tp.layout.blocks[name].x0 for name in self.params.blocks})

    def values(self, p) -> dict:
        """Physical blocks of the lifted NLP at X(p) (spline parameters, samples, V+, impulse, integrals)."""
        return self.tp.layout.unpack(np.array(self.full(p)).ravel())

    def evaluate(self, p) -> tuple[float, dict, float]:
        """Cost (N^2.m.s), per-term costs, and the largest scaled violation of the *lifted* NLP's rows
        and bounds at X(p) (the definition used for the Ipopt stages)."""
        x = np.array(self.full(p)).ravel()
        terms = np.array(self.tp.cost_terms(x)).ravel()
        g = np.array(self.tp.g_fn(x)).ravel()
        lbx, ubx = self.tp.layout.bounds()
        viol = max(np.max(np.maximum(self.tp.lbg - g, 0), initial=0), np.max(np.maximum(g - self.tp.ubg, 0), initial=0),
                   np.max(np.maximum(lbx - x, 0), initial=0), np.max(np.maximum(x - ubx, 0), initial=0))
        return float(terms.sum()), dict(zip(self.problem.cost_names(), terms.tolist())), float(viol)


def _pack(layout: Layout, blocks: dict) -> ca.MX:
    """Symbolic counterpart of :meth:`Layout.pack`: physical MX blocks -> scaled decision vector."""
    return ca.vertcat(*[ca.vec(blocks[b.name] / ca.DM(b.scale)) for b in layout.blocks.values()])


def build(problem, nodes: int = 8) -> PaperWayNLP:
    """The spline NLP of ``problem`` on a grid of 2 ``nodes`` + 1 points per phase, in its raw parameters."""
    t0 = time.perf_counter()
    method = PaperSpline(nodes)
    tp = transcribe(problem, method)
    lay = tp.layout
    probe = lay.symbols(ca.MX.sym("x", lay.size))
    lifted = {ps.z_block for ps in method.samples(problem, probe)}
    elastic = {n for n in lay.blocks if n.startswith("elastic.")}  # the paper's constraints are hard: slacks 0
    aux = lifted | set(tp.quadratures) | {V_PLUS, IMPULSE} | elastic
    params = Layout()
    for b in lay.blocks.values():
        if b.name not in aux:
            params.add(b.name, b.shape, b.lb, b.ub, b.x0, b.scale)

    p = ca.MX.sym("p", params.size)
    var = params.symbols(p)
    blocks = dict(var)
    for ip, ph in enumerate(problem.phases):  # the lifted samples, from the spline
        zname = f"{ph.name}.z"
        assert zname in lifted, zname
        blocks[zname] = ca.vertcat(*method.phase_points(problem, var, ip))
    bd = method.boundary(problem, var)
    blocks[V_PLUS], blocks[IMPULSE] = problem.dyn.impact(bd.q_end, bd.v_end)
    for name in elastic:
        blocks[name] = ca.DM.zeros(lay.blocks[name].shape)
    for name in tp.quadratures:  # they depend on the samples only
        blocks[name] = ca.DM.zeros(lay.blocks[name].shape)
    x_noint = _pack(lay, blocks)
    for name, quad in tp.quadratures.items():
        blocks[name] = quad(x_noint)
    x = _pack(lay, blocks)

    dropped = [r.name for r in tp.rows if r.kind != "path-term" and
               (".lift_" in r.name or r.name in {f"{n.split('.')[0]}/integral" for n in tp.quadratures}
                or r.name == "impact")]
    keep = np.concatenate([r.indices() for r in tp.rows if r.kind != "path-term" and r.name not in dropped])
    keep.sort()
    g = tp.g_fn(x)[keep.tolist()]
    lb, ub = tp.lbg[keep], tp.ubg[keep]
    eq = lb == ub
    lo = ~eq & np.isfinite(lb)
    hi = ~eq & np.isfinite(ub)
    idx = lambda mask: np.where(mask)[0].tolist()  # noqa: E731
    c_eq = g[idx(eq)] - ca.DM(lb[eq])
    c_in = ca.vertcat(g[idx(lo)] - ca.DM(lb[lo]), ca.DM(ub[hi]) - g[idx(hi)])
    f = ca.sum1(tp.cost_terms(x)) / J_REF
    model = ca.Function("paper_way", [p], [f, c_eq, c_in], ["p"], ["f", "c_eq", "c_in"])
    full = ca.Function("paper_way_x", [p], [x], ["p"], ["x"])
    return PaperWayNLP(problem, method, tp, params, model, full, dropped, time.perf_counter() - t0)


@dataclass
class PaperWayResult:
    values: dict = field(repr=False)  # physical blocks of the lifted NLP at the final p
    p: np.ndarray
    cost: float  # N^2.m.s, at the final p
    cost_terms: dict
    success: bool  # SLSQP's exit mode 0 within the budget
    status: str  # SLSQP's message, or why the budget stopped it
    iterations: int
    evaluations: int  # distinct model evaluations (f and g together)
    wall_time: float
    model_time: float  # s of wall_time spent evaluating the model (the rest: SLSQP's QP, scipy)
    max_scaled_violation: float
    history: list = field(default_factory=list, repr=False)  # (iteration, wall s, cost, violation)


class _Budget(Exception):
    pass


def solve(nlp: PaperWayNLP, p0=None, max_iter: int = 2000, time_budget: float = 1800.0, ftol: float = FTOL,
          record_every: int = 1, progress=None) -> PaperWayResult:
    """SLSQP with finite differences from ``p0`` (default :meth:`PaperWayNLP.p0`), at most ``max_iter``
    iterations and ``time_budget`` seconds of wall time (checked after each iteration). Every
    ``record_every`` iterations, (iteration, wall s, cost, max violation) goes to ``history`` and to
    ``progress`` if given."""
    from scipy.optimize import Bounds, minimize

    p0 = nlp.p0() if p0 is None else np.asarray(p0, dtype=float)
    lbx, ubx = nlp.params.bounds()
    p0 = np.clip(p0, lbx, ubx)
    cache: OrderedDict = OrderedDict()
    count, spent = [0], [0.0]
    size = 4 * (nlp.params.size + 4)

    def model(p):
        key = p.tobytes()
        hit = cache.get(key)
        if hit is None:
            count[0] += 1
            t = time.perf_counter()
            f, ce, ci = nlp.model(p)
            hit = (float(f), np.array(ce).ravel(), np.array(ci).ravel())
            spent[0] += time.perf_counter() - t
            cache[key] = hit
            if len(cache) > size:
                cache.popitem(last=False)
        return hit

    history, it = [], [0]
    best = {"p": p0.copy()}
    t0 = time.perf_counter()

    def callback(p):
        it[0] += 1
        best["p"] = np.array(p, dtype=float)
        if record_every and it[0] % record_every == 0:
            cost, _, viol = nlp.evaluate(best["p"])
            history.append((it[0], time.perf_counter() - t0, cost, viol))
            if progress is not None:
                progress(*history[-1])
        if time.perf_counter() - t0 > time_budget:
            raise StopIteration

    res = minimize(lambda p: model(p)[0], p0, method="SLSQP", bounds=Bounds(lbx, ubx),
                   constraints=[{"type": "eq", "fun": lambda p: model(p)[1]},
                                {"type": "ineq", "fun": lambda p: model(p)[2]}],
                   callback=callback, options={"maxiter": max_iter, "ftol": ftol})
    wall = time.perf_counter() - t0
    p = np.asarray(res.x, dtype=float)
    cost, terms, viol = nlp.evaluate(p)
    status = str(res.message)
    if wall > time_budget and res.status != 0:
        status = f"time budget of {time_budget:.0f} s reached ({status})"
    return PaperWayResult(nlp.values(p), p, cost, terms, bool(res.status == 0), status, int(res.nit),
                          count[0], wall, spent[0], viol, history)


@dataclass
class PaperWayOutcome:
    """The paper's way from the first guess to the verification, timed as a whole."""

    nlp: PaperWayNLP
    result: PaperWayResult
    trajectory: "Trajectory"
    report: "VerificationReport"
    pipeline_time: float  # s, first guess + build + SLSQP + verification

    @property
    def status(self) -> str:
        if not self.result.success:
            return "not_converged"
        return "optimal" if self.report.passed else "verification_failed"


def run(problem, nodes: int = 8, max_iter: int = 2000, time_budget: float = 1800.0, ftol: float = FTOL,
        verify_factor: int = 4, record_every: int = 1, progress=None) -> PaperWayOutcome:
    """First guess (:func:`~gaitopt.transcription.guess.swing_trajectory`, as ``solve_gait``), the
    spline through it (:meth:`PaperSpline.guess_from`), SLSQP with finite differences, then
    :func:`gaitopt.verify.verify` of the spline at the final parameters."""
    from gaitopt.transcription.guess import impact_guess, swing_trajectory
    from gaitopt.verify import verify

    t0 = time.perf_counter()
    first = swing_trajectory(problem)
    nlp = build(problem, nodes)
    nlp.method.guess_from(problem, nlp.tp.layout, first, impact_guess(problem, first))
    res = solve(nlp, max_iter=max_iter, time_budget=time_budget, ftol=ftol, record_every=record_every,
                progress=progress)
    traj = nlp.method.trajectory(problem, res.values)
    report = verify(problem, traj, res.values[V_PLUS].ravel(), res.values[IMPULSE].ravel(), factor=verify_factor)
    return PaperWayOutcome(nlp, res, traj, report, time.perf_counter() - t0)
