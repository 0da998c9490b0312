"""Check a solved step against every named constraint, independently of the optimiser.

The optimiser imposes its constraints through CasADi expressions (:mod:`gaitopt.dynamics.symbolic`) at
its own collocation points. Here the constraints of :mod:`gaitopt.problem.library` are re-evaluated
with numpy and Pinocchio only (``pin.rnea``, ``pin.framesForwardKinematics``, ``pin.impulseDynamics``,
``pin.getFrameVelocity``) on a grid ``factor`` times finer than the mesh
(:mod:`gaitopt.verify.sampling`), each by the check its term declares (:mod:`gaitopt.verify.path`,
:mod:`gaitopt.verify.events`), and the impact is recomputed from the trajectory's end state. Terms
without a check (user-defined path, event and cost terms, e.g. ``"trunk_pitch"``) are evaluated with
their own CasADi function, built from a :class:`~gaitopt.problem.terms.NodeContext` /
:class:`~gaitopt.problem.terms.EventContext`.

Units. Every violation is reported in its term's scaled units, ``excess / scale`` with
``excess = max(lb - g, g - ub, 0)``: torques as a fraction of their limit, joint angles in rad, joint
speeds as a fraction of their limit, contact forces per m g, ZMP rows (multiplied through by f_z) per
m g L_p, the passive toe torque per m g L_p, clearance per 0.01 m, landing pose per 0.01 (m, -), speed
per 0.01 m, impact (V+ per 0.01 m/s or rad/s, impulse per 1 N.s or N.m.s), impulse validity per 1 N.s,
rear takeoff per 0.01 m/s, periodicity per 0.01 (rad, rad/s), trunk roll per 0.01, toe angle in rad.

Conventions (see :mod:`gaitopt.dynamics.symbolic`): chain coordinates q = (q0 toe, q1..q_na), the ground
wrench on the stance foot ``(f_x, f_y, f_z, m_x, m_y, m_z)`` in world axes about the stance toe O_s
(the world origin), ``V`` (nq + 5,) = base twist (local frame) + the na joint rates, the impulse (6,) on the
landing foot about its toe ``sw_toe`` in world axes.

Example::

    from gaitopt.verify import verify
    report = verify(problem, trajectory, V_plus, impulse, factor=4, tolerance=1e-6)
    print(report.summary())
    assert report.passed, report.failed()
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gaitopt.problem.terms import bounds_vector
from gaitopt.verify import events as ev
from gaitopt.verify import path as pa
from gaitopt.verify.report import Failure, VerificationReport, Violation
from gaitopt.verify.sampling import Kinematics, fine_grid, integrate, sample

if TYPE_CHECKING:
    from gaitopt.problem.gait import GaitProblem
    from gaitopt.robot.model import Biped



@dataclass
class Context:
    """What every check reads: the problem, its biped and a Pinocchio kinematics evaluator."""

    problem: "GaitProblem"
    biped: "Biped"
    kin: Kinematics


# ------------------------------------------------------------------------------- helpers -------------
def _excess(g, lb, ub, scale):
    """Signed scaled excess max(lb - g, g - ub) / scale (negative inside the bounds); NaN g -> +inf."""
    with np.errstate(invalid="ignore"):
        e = np.maximum(lb - g, g - ub) / scale
    return np.where(np.isnan(g), np.inf, np.where(np.isnan(e), -np.inf, e))


def _violation(name, g, term, rows, where_of, note):
    """Violation of a term from g (k, n) at k points: bounds and scale from the term."""
    g = np.atleast_2d(np.asarray(g, dtype=float))
    lb, ub, scale = bounds_vector(term, g.shape[1])
    e = _excess(g, lb, ub, scale)
    if e.size == 0:
        return Violation(name, 0.0, "no sample", note)
    k, r = np.unravel_index(int(np.argmax(e)), e.shape)
    row = rows[r] if rows is not None and r < len(rows) else f"row {r}"
    return Violation(name, float(max(0.0, e[k, r])), f"{where_of(k)}, {row}", note)


def _scale_note(term, notes) -> str:
    if term.check in notes:
        return notes[term.check]
    s = np.unique(np.asarray(term.scale, dtype=float))
    return f"per {s[0]:g} (term's own units)" if s.size == 1 else "per the term's scale (row-wise)"


# ------------------------------------------------------------------------------- verify --------------
def verify(problem, trajectory, V_plus=None, impulse=None, factor: int = 4, tolerance: float = 1e-6,
           momentum_tolerance: float = 1e-3) -> VerificationReport:
    """Re-evaluate every named constraint of ``problem`` on ``trajectory`` (a
    :class:`~gaitopt.transcription.base.Trajectory`) with numpy and Pinocchio.

    V_plus (nq + 5,), impulse (6,): the optimiser's post-impact floating-base velocity and impulse, compared
    with Pinocchio's impact map at the trajectory's end (constraint ``"impact"``; skipped if None). All
    other impact-related checks (impulse, rear_takeoff, periodicity, vertical momentum) use the
    recomputed values. factor: fine-grid refinement of the mesh (see :func:`fine_grid`). tolerance:
    the largest scaled violation that passes. momentum_tolerance: the largest |vertical momentum
    residual| that passes.
    """
    biped = problem.biped
    Vp_solver = None if V_plus is None else np.asarray(V_plus, dtype=float).ravel()
    imp_solver = None if impulse is None else np.asarray(impulse, dtype=float).ravel()
    S = sample(problem, trajectory, factor)
    ctx = Context(problem, biped, Kinematics(biped))
    violations, failures = _path_violations(S, ctx, tolerance)
    imp = ev.recompute_impact(biped, S.q[-1], S.v[-1], S.q[0], S.v[0], S.T)
    notes: list[str] = []
    violations.update(_event_violations(ctx, imp, Vp_solver, imp_solver, notes))
    for term in list(problem.path) + list(problem.events):
        if term.name in violations and getattr(term, "verify_tolerance", None) is not None:
            violations[term.name].tolerance = float(term.verify_tolerance)
    violations.update(_drift_violations(ctx, trajectory))
    # the largest violation among the pass criteria (a term reported only is left out)
    max_violation = max([v_.value for v_ in violations.values() if not v_.reported_only], default=0.0)

    # --- integrals and gait figures -----------------------------------------------------------------
    mg = biped.mass * biped.gravity
    d = ev.progression(ctx, imp)
    int_fz = S.integral(S.fz)
    cost = S.integral(np.sum(S.tau[:, 1:] ** 2, axis=1)) / d if d > 0 else math.nan
    if not d > 0:
        notes.append(f"step length {d:.4g} m <= 0: cost undefined")
    cost_terms = {term.name: term.weight * (cost if term.check == "torque_squared" else
                                            _user_cost(S, ctx, term) / d if d > 0 else math.nan)
                  for term in problem.costs}
    residual = (int_fz + imp.impulse[2] - mg * S.T) / (mg * S.T)
    impact = {"impulse": imp.impulse, "V_plus": imp.V_plus, "v_minus": imp.v_end.copy(), "v_plus": imp.v_next,
              "V_plus_solver": Vp_solver, "impulse_solver": imp_solver}
    report = VerificationReport(
        max_violation=float(max_violation), violations=violations, tolerance=float(tolerance), passed=False,
        t=S.t, phase=S.phase, q=S.q, v=S.v, a=S.a, tau=S.tau, wrench=S.wrench, zmp=S.zmp, impact=impact,
        V_plus=imp.V_plus, cost=cost, mean_vertical_grf=float(int_fz / S.T), vertical_momentum_residual=float(residual),
        step_length=d, step_width=float(ctx.kin.placement("sw_toe", imp.q_end)[0][1]), twist_deg=ev.twist_deg(ctx, imp),
        toe_angle_deg=float(np.degrees(imp.q_end[0])), momentum_tolerance=float(momentum_tolerance),
        cost_terms=cost_terms, notes=notes, failures=failures)
    report.passed = not report.failed()
    return report


def _path_violations(S, ctx, tolerance: float) -> tuple[dict[str, Violation], list[Failure]]:
    """Every path term on the fine grid (interior terms and the clearance not at the step's ends): its
    worst violation, and every sample where it exceeds its pass threshold (the term's own
    ``verify_tolerance``, else ``tolerance``)."""
    N = len(S.t)
    endpoint = np.zeros(N, bool)
    endpoint[[0, -1]] = True
    out, failures = {}, []
    for term in ctx.problem.path:
        mask = np.array([term.applies(p) for p in S.phase])
        if term.interior:
            mask &= ~endpoint
        idx = np.flatnonzero(mask)
        g, rows = pa.evaluate(S, ctx, term, idx)
        where_of = (lambda k, idx=idx: f"t={S.t[idx[k]]:.3f} s ({S.phase[idx[k]]})")
        out[term.name] = _violation(term.name, g, term, rows, where_of, _scale_note(term, pa.NOTES))
        limit = tolerance if getattr(term, "verify_tolerance", None) is None else float(term.verify_tolerance)
        if idx.size and np.size(g):
            g2 = np.atleast_2d(np.asarray(g, dtype=float))
            lb, ub, scale = bounds_vector(term, g2.shape[1])
            worst = np.max(_excess(g2, lb, ub, scale), axis=1)
            failures += [Failure(term.name, float(S.t[idx[k]]), S.phase[idx[k]], float(worst[k]))
                         for k in np.flatnonzero(worst > limit)]
    return out, failures


#: scale (m) and pass threshold (scaled) of ``passive_toe_drift``: the drift of the simulated toe angle
#: from the planned one may displace no frame of the robot by more than 1 mm (the angle times the frame's
#: distance from the toe line, :func:`gaitopt.verify.underactuated.toe_drift`). Why 1 mm (README
#: "Verification and the passive toe"): it is what the model itself cannot promise. On the committed gait B
#: at 1 m/s (toe phase 0.18 s, reach 0.77 m) the plan drifts 0.02 mm; the same plan on a robot with a
#: segment 1 % heavier drifts up to 0.13 mm, and with the trunk's centre of mass 1 cm off 1.3 mm
#: (``scripts/toe_drift_sensitivity.py``). A real robot's toe follows the plan no better than its
#: model's parameters allow, and 1 mm is also 1/20 of the swing clearance (20 mm). The threshold was
#: 1e-5 rad (8e-3 mm at that reach) until 1fb0c7c: up to 175 times below the parameters' effect, it
#: made the toe gaits refine their meshes for a precision nothing else in the model has.
DRIFT_SCALE_M, DRIFT_TOLERANCE_M = 1e-3, 1.0


def _drift_violations(ctx, trajectory) -> dict[str, Violation]:
    """``passive_toe_drift``: the zero dynamics of the passive toe simulated over each phase where a
    passive-toe term applies (:func:`gaitopt.verify.underactuated.toe_drift`), reported as the largest
    displacement of a frame of the robot it causes (per mm)."""
    from gaitopt.verify.underactuated import toe_drift

    out = {}
    for term in ctx.problem.path:
        if term.check != "passive_toe":
            continue
        for ph in ctx.problem.phase_names():
            if not term.applies(ph):
                continue
            d = toe_drift(ctx.biped, trajectory, ph)
            if d is not None:
                out[f"{term.name}_drift"] = Violation(
                    f"{term.name}_drift", d.max_displacement / DRIFT_SCALE_M,
                    f"{ph} phase, |q0 simulated - planned| max {d.max_angle:.2e} rad at a reach of {d.reach:.3f} m "
                    f"(final {d.final_angle:.2e} rad, rate {d.max_rate:.2e} rad/s)",
                    "per 1 mm of a frame's displacement (zero dynamics simulated by RK4 with pin.crba / pin.rnea)",
                    DRIFT_TOLERANCE_M)
    return out


def _event_violations(ctx, imp, Vs, Is, notes) -> dict[str, Violation]:
    """Every event term at the recomputed impact; ``Vs``, ``Is``: the optimiser's V+ (nq + 5,) and impulse
    (6,) as flat arrays, or None."""
    out = {}
    for term in ctx.problem.events:
        if term.check == "impact":
            res = ev.impact_comparison(imp, Vs, Is)
            if res is None:
                notes.append("impact: no solver V_plus/impulse given, comparison skipped")
                continue
            e, rows = res
            r = int(np.argmax(np.where(np.isnan(e), np.inf, e)))
            out[term.name] = Violation(term.name, float(e[r]) if np.isfinite(e[r]) else math.inf,
                                       f"impact, {rows[r]}", ev.NOTES["impact"])
            continue
        g, rows, where = ev.evaluate(ctx, imp, term)
        out[term.name] = _violation(term.name, np.asarray(g)[None, :], term, rows, lambda k, w=where: w,
                                    _scale_note(term, ev.NOTES))
    return out


def _user_cost(S, ctx, term) -> float:
    """int fn dt of a user cost term over its phases."""
    total = 0.0
    for name, sl, tt in S.segments:
        if term.applies(name):
            vals = pa.casadi_path(ctx.problem, term, S.q[sl], S.v[sl], S.a[sl], S.s_phase[sl], S.sigma[sl])[:, 0]
            total += float(integrate(vals, tt))
    return total


__all__ = ["verify", "VerificationReport", "Violation", "fine_grid"]
