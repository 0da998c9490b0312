"""Sensitivity of an optimal cost to the robot's parameters, by the envelope theorem.

A solved gait is the parametric NLP (scaled decision vector x, robot parameter p)

    J*(p) = min_x f(x; p)   s.t.   lbg(p) <= g(x; p) <= ubg(p),   lbx(p) <= x <= ubx(p).

At a regular optimum x*(p) with multipliers (lam_g, lam_x) (CasADi's sign convention: positive on an
active upper bound, negative on an active lower bound; grad f + J_g' lam_g + lam_x = 0) the envelope
theorem gives

    dJ*/dp = d/dp [ f(x*; p) + sum_i lam_g,i (g_i(x*; p) - b_i(p)) + sum_j lam_x,j (x*_j - bx_j(p)) ],

the partial derivative in p of the Lagrangian with x and the multipliers *fixed*; b_i is the bound row i
leans on (ubg if lam_g,i > 0, else lbg; a bound at infinity counts as 0, its multiplier is ~0), bx_j
likewise for the variable bounds. The dynamics read the numeric inertias of the Pinocchio model, so the
partial derivative is taken by a central difference of that Lagrangian between two NLPs transcribed on
robots with p +- h (the same problem and mesh, hence the same layout), evaluated at the same x:

    dJ*/dp ~ J_REF [L(x*; p + h) - L(x*; p - h)] / (2 h)        (f is J / J_REF in the NLP).

No re-solve is needed. lam_x is not stored by a solve; it is recovered from stationarity,
lam_x = -(grad f + J_g' lam_g) (one reverse sweep); variables away from their bounds then have
|lam_x| at Ipopt's tolerance, which :func:`base_point` reports as ``stationarity``.

Relative sensitivity: (p / J*) dJ*/dp, the percent change of J* per percent change of p.

A parameter (:class:`Parameter`) is a named map value -> changes of the parameter file (see
:mod:`gaitopt.analysis.variants`); a leg segment's mass is compensated by the trunk so the total mass
stays the paper's 40.75 kg.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import casadi as ca
import numpy as np

from gaitopt.analysis.variants import get_value, variant_biped
from gaitopt.robot.params import load_params
from gaitopt.transcription.nlp import J_REF, transcribe

if TYPE_CHECKING:
    from gaitopt.transcription.methods import MethodSpec
    from gaitopt.transcription.nlp import Transcribed


@dataclass(frozen=True)
class Parameter:
    """A scalar robot parameter: ``name`` (for tables), its ``unit`` and the file entries it sets.

    ``entries``: dotted names of the parameter-file entries set to ``sign * value`` (e.g. a symmetric
    range sets ``lower`` to -r and ``upper`` to +r); ``base``: the entry whose value is the parameter's."""

    name: str
    unit: str
    entries: tuple[tuple[str, float], ...]

    @staticmethod
    def of(entry: str, unit: str = "") -> "Parameter":
        return Parameter(entry, unit, ((entry, 1.0),))

    @staticmethod
    def symmetric_range(joint: str) -> "Parameter":
        """The half-range r of a joint with limits (-r, r), rad."""
        return Parameter(f"joints.{joint}.range", "rad",
                         ((f"joints.{joint}.lower", -1.0), (f"joints.{joint}.upper", 1.0)))

    def value(self, params) -> float:
        entry, sign = self.entries[-1]
        return sign * get_value(params, entry)

    def changes(self, value: float) -> dict[str, float]:
        return {entry: sign * value for entry, sign in self.entries}


@dataclass
class BasePoint:
    """An optimum, its multipliers and the pieces to evaluate its Lagrangian on other robots."""

    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    cost: float  #: J* (N^2.m.s), the NLP's
    method: "MethodSpec"  #: the final stage's exact spec (mesh and grading included)
    stationarity: float  #: max |lam_x| over variables farther than 1e-3 (scaled) from both bounds
    lagrangian: float  #: J_REF L at the base robot; equals ``cost`` up to complementarity
    tp: "Transcribed | None" = field(default=None, repr=False)  #: the base robot's NLP (rows, layout)


def _method(outcome):
    """The final stage's method, rebuilt exactly (its spec carries the mesh, graded or refined)."""
    return outcome.final.method.build()


def _pieces(tp):
    """(f, g, lbg, ubg, lbx, ubx) of a transcription: Functions of the scaled x, numeric bounds."""
    x = ca.MX.sym("x", tp.layout.size)
    f = ca.Function("f", [x], [ca.sum1(tp.cost_terms(x)) / J_REF])
    lbx, ubx = tp.layout.bounds()
    return f, tp.g_fn, tp.lbg, tp.ubg, lbx, ubx


def _active(lam, lo, hi) -> np.ndarray:
    """The bound each multiplier leans on (0 where that bound is infinite)."""
    b = np.where(lam > 0, hi, lo)
    return np.where(np.isfinite(b), b, 0.0)


def lagrangian(tp, x, lam_g, lam_x) -> float:
    """J_REF [f + lam_g'(g - b_g) + lam_x'(x - b_x)] of transcription ``tp`` at x (scaled), N^2.m.s."""
    f, g, lbg, ubg, lbx, ubx = _pieces(tp)
    gv = np.array(g(x)).ravel()
    L = float(f(x)) + lam_g @ (gv - _active(lam_g, lbg, ubg)) + lam_x @ (x - _active(lam_x, lbx, ubx))
    return J_REF * float(L)


def base_point(outcome, make_problem: Callable, biped) -> BasePoint:
    """Transcribe ``make_problem(biped)`` like ``outcome``'s final stage and recover lam_x at its x."""
    st = outcome.final
    x, lam_g = np.asarray(st.result.x, float), np.asarray(st.result.lam_g, float)
    tp = transcribe(make_problem(biped), _method(outcome), elastic=outcome.final.elastic)
    if tp.layout.size != x.size or tp.lbg.size != lam_g.size:
        raise ValueError("the re-transcribed problem does not have the outcome's layout")
    f, g, lbg, ubg, lbx, ubx = _pieces(tp)
    xs, lg = ca.MX.sym("x", x.size), ca.MX.sym("lam_g", lam_g.size)
    grad = ca.Function("grad_L", [xs, lg], [ca.gradient(f(xs) + ca.dot(lg, g(xs)), xs)])
    lam_x = -np.array(grad(x, lam_g)).ravel()
    inner = (x - lbx > 1e-3) & (ubx - x > 1e-3)
    stat = float(np.max(np.abs(lam_x[inner]), initial=0.0))
    return BasePoint(x, lam_g, lam_x, st.result.cost, st.method, stat, lagrangian(tp, x, lam_g, lam_x), tp)


def envelope_derivative(point: BasePoint, outcome, make_problem: Callable, base_params: str | Path,
                        parameter: Parameter, rel_step: float = 1e-3, abs_step: float = 1e-4,
                        workdir: str | Path | None = None) -> tuple[float, float]:
    """(p, dJ*/dp) of ``parameter`` at the optimum ``point``: central difference of the Lagrangian
    between robots with p +- h, h = max(rel_step |p|, abs_step), at the same x and multipliers."""
    params = load_params(base_params)
    p = parameter.value(params)
    h = max(rel_step * abs(p), abs_step)
    with tempfile.TemporaryDirectory(dir=workdir) as d:
        Ls = []
        for sign in (1.0, -1.0):
            biped = variant_biped(base_params, parameter.changes(p + sign * h), d, tag="plus" if sign > 0 else "minus")
            tp = transcribe(make_problem(biped), _method(outcome), elastic=outcome.final.elastic)
            Ls.append(lagrangian(tp, point.x, point.lam_g, point.lam_x))
    return p, (Ls[0] - Ls[1]) / (2.0 * h)


#: Path terms with one row per motorised joint (q1..q_na), labelled by joint name in reports.
PER_JOINT_TERMS = ("torque", "joint_angle", "joint_velocity")


def _hull_joints(r, problem):
    """Joint names of the dt method's between-point limit rows ``<phase>.hull_*`` (a joints x intervals
    matrix stacked column-major, see HermiteSimpson.inequalities: the motorised joints in a flat-foot
    phase, the toe too in a toe phase), or None for any other row block."""
    phase, _, rest = r.name.partition(".")
    if r.kind != "method" or not rest.startswith("hull_"):
        return None
    toe_free = {p.name: p.toe_free for p in problem.phases}
    if phase not in toe_free:
        return None
    biped = problem.biped
    names = biped.joint_names if toe_free[phase] else biped.actuated_names
    return names if r.size % len(names) == 0 else None


def active_inequalities(point: BasePoint, biped, threshold: float = 1e-3) -> list[tuple[str, float, int]]:
    """The inequality constraints that shape the optimum: (label, J_REF sum |lam| (the shadow price,
    N^2.m.s per unit of the constraint's scaled value), points where |lam| > threshold * J_REF^-1).

    Rows of g with lbg < ubg (equalities are always active and are left out), per term and, for the
    per-joint path terms, per joint (``"flat/joint_velocity sw_knee"``); then the variable bounds of the
    per-point blocks z = (q; v; a) (see :class:`~gaitopt.transcription.base.PhaseSamples`), per joint
    (``"flat.z bound v sw_knee"``). Sorted by shadow price."""
    tp = point.tp
    lam = np.abs(point.lam_g)
    ineq = tp.lbg < tp.ubg
    cut = threshold / J_REF
    acc: dict[str, list] = {}

    def add(label, vals):
        a = acc.setdefault(label, [0.0, 0])
        a[0] += J_REF * float(vals.sum())
        a[1] += int((vals > cut).sum())

    for r in tp.rows:
        if r.kind == "path":
            continue
        idx = r.indices()
        keep = ineq[idx]
        if not keep.any():
            continue
        term = r.name.split("/")[-1]
        hull = _hull_joints(r, tp.problem)
        if r.kind == "path-term" and term in PER_JOINT_TERMS and r.size == len(biped.actuated_names):
            per = lam[idx].reshape(r.count, r.size) * ineq[idx].reshape(r.count, r.size)
            for k, jn in enumerate(biped.actuated_names):
                add(f"{r.name} {jn}", per[:, k])
        elif hull is not None:
            per = (lam[idx] * ineq[idx]).reshape(-1, len(hull))
            for k, jn in enumerate(hull):
                add(f"{r.name} {jn}", per[:, k])
        else:
            add(r.name, lam[idx][keep])
    lx = tp.layout.unpack(np.abs(point.lam_x))
    nq = biped.dims.nq
    for name, blk in tp.layout.blocks.items():
        if not name.endswith(".z") or blk.shape[0] != 3 * nq:
            continue
        m = lx[name] / blk.scale  # unpack multiplied by the scale: back to the scaled multipliers
        m = np.where(blk.lb < blk.ub, m, 0.0)  # a variable fixed by its bounds (lb = ub) is an equality
        for part, rows in (("q", range(0, nq)), ("v", range(nq, 2 * nq))):
            for k in rows:
                vals = m[k]
                if vals.max() > cut:
                    add(f"{name} bound {part} {biped.joint_names[k % nq]}", vals)
    out = [(k, v[0], v[1]) for k, v in acc.items() if v[1] > 0]
    return sorted(out, key=lambda t: -t[1])


__all__ = ["Parameter", "BasePoint", "base_point", "lagrangian", "envelope_derivative", "active_inequalities"]
