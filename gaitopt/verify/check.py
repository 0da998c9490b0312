"""Check a solved step against every named constraint, independently of the optimiser.

The optimiser imposes its constraints through CasADi expressions (:mod:`gaitopt.dynamics.symbolic`) at
its own collocation points. Here the built-in constraints of :mod:`gaitopt.problem.library` are
re-evaluated with numpy and Pinocchio only (``pin.rnea``, ``pin.framesForwardKinematics``,
``pin.impulseDynamics``, ``pin.getFrameVelocity``) on a grid ``factor`` times finer than the mesh, and
the impact is recomputed from the trajectory's end state. Only terms the library does not know
(user-defined path, event and cost terms, e.g. ``"trunk_pitch"``) are evaluated with their own CasADi
function, built from a :class:`~gaitopt.problem.terms.NodeContext` /
:class:`~gaitopt.problem.terms.EventContext`.

Units. Every violation is reported in its term's scaled units, ``excess / scale`` with
``excess = max(lb - g, g - ub, 0)``: torques as a fraction of their limit, joint angles in rad, joint
speeds as a fraction of their limit, contact forces per m g, ZMP rows (multiplied through by f_z) per
m g L_p, the passive toe torque per m g L_p, clearance per 0.01 m, landing pose per 0.01 (m, -), speed
per 0.01 m, impact (V+ per 0.01 m/s or rad/s, impulse per 1 N.s or N.m.s), impulse validity per 1 N.s,
rear takeoff per 0.01 m/s, periodicity per 0.01 (rad, rad/s), trunk roll per 0.01.

Conventions (see :mod:`gaitopt.dynamics.symbolic`): chain coordinates q = (q0 toe, q1..q14), the ground
wrench on the stance foot ``(f_x, f_y, f_z, m_x, m_y, m_z)`` in world axes about the stance toe O_s
(the world origin), ``V`` (20,) = base twist (local frame) + 14 joint rates, the impulse (6,) on the
landing foot about its toe ``sw_toe`` in world axes.

Example::

    from gaitopt.verify import verify
    report = verify(problem, trajectory, V_plus, impulse, factor=4, tolerance=1e-6)
    print(report.summary())
    assert report.passed, report.failed()
"""

from __future__ import annotations

import inspect
import math

import casadi as ca
import numpy as np
import pinocchio as pin

from gaitopt.problem.library import STANCE_CORNERS, SWING_CORNERS
from gaitopt.problem.terms import EventContext, NodeContext, bounds_vector
from gaitopt.verify.report import VerificationReport, Violation

NQ = 15  #: chain coordinates
NV_FLOAT = 20  #: floating-base velocity size
#: how far (in units of the step duration T) a phase's first and last samples are moved inside the
#: phase, so that a trajectory's sampler (which cannot be told the phase) returns the accelerations of
#: the right phase at a junction, where they may jump. Positions and velocities are continuous there.
JUNCTION_NUDGE = 1e-9

_NOTES = {
    "torque": "fraction of the torque limit",
    "joint_angle": "rad",
    "joint_velocity": "fraction of the velocity limit",
    "flat_contact": "per m g (f_z, exact friction cone), per m g L_p (ZMP rows times f_z)",
    "toe_contact": "per m g (f_z, exact friction cone), per m g L_p (ZMP rows times f_z)",
    "passive_toe": "per m g L_p (toe torque, N.m)",
    "swing_clearance": "per 0.01 m",
    "landing_flat": "per 0.01 (sole height m, sole z-axis tilt)",
    "landing_approach": "per 0.01 m/s (pre-impact vertical speed of the swing sole corners, <= 0)",
    "speed": "per 0.01 m",
    "impact": "solver vs Pinocchio: V+ per 0.01 m/s (rad/s), impulse per 1 N.s (N.m.s)",
    "impulse": "per 1 N.s (recomputed impulse, exact friction cone)",
    "rear_takeoff": "per 0.01 m/s (post-impact vertical speed of the rear sole)",
    "periodicity": "per 0.01 rad, rad/s",
    "trunk_roll_zero": "per 0.01 (trunk R[2,1])",
}


# ------------------------------------------------------------------------------- sampling ------------
def fine_grid(trajectory, factor: int = 4) -> list[tuple[str, float, float, np.ndarray]]:
    """Per phase ``(name, t0, duration, t)``: ``factor * n + 1`` equally spaced times over the phase,
    both ends included, with ``n`` = (number of distinct ``trajectory.nodes`` in the phase) - 1 (the
    mesh intervals; at least 1)."""
    if int(factor) != factor or factor < 1:
        raise ValueError(f"factor must be an integer >= 1, got {factor!r}")
    factor = int(factor)
    names = list(trajectory.durations)
    durs = np.array([float(trajectory.durations[n]) for n in names])
    edges = np.concatenate([[0.0], np.cumsum(durs)])
    T = float(edges[-1])
    eps = 1e-9 * max(T, 1.0)
    nodes = np.sort(np.asarray(trajectory.nodes, dtype=float).ravel())
    out = []
    for i, name in enumerate(names):
        t0, t1 = float(edges[i]), float(edges[i + 1])
        inside = nodes[(nodes >= t0 - eps) & (nodes <= t1 + eps)]
        distinct = 1 + int(np.count_nonzero(np.diff(inside) > eps)) if inside.size else 0
        n_int = max(distinct - 1, 1)
        out.append((name, t0, t1 - t0, np.linspace(t0, t1, factor * n_int + 1)))
    return out


def _integrate(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """int y dt over equally spaced t (composite Simpson; 3/8 rule on the last 3 intervals if the number
    of intervals is odd; trapezoid for a single interval). y: (n,) or (n, m)."""
    y = np.asarray(y, dtype=float)
    n = len(t) - 1
    if n < 1:
        return np.zeros(y.shape[1:])
    h = (t[-1] - t[0]) / n
    if n == 1:
        return h * (y[0] + y[1]) / 2
    total = np.zeros(y.shape[1:])
    m = n if n % 2 == 0 else n - 3
    if m > 0:
        total = total + h / 3 * (y[0] + 4 * y[1:m:2].sum(axis=0) + 2 * y[2:m - 1:2].sum(axis=0) + y[m])
    if m != n:
        total = total + 3 * h / 8 * (y[m] + 3 * y[m + 1] + 3 * y[m + 2] + y[m + 3])
    return total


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


def _scale_note(term) -> str:
    if term.name in _NOTES:
        return _NOTES[term.name]
    s = np.unique(np.asarray(term.scale, dtype=float))
    return f"per {s[0]:g} (term's own units)" if s.size == 1 else "per the term's scale (row-wise)"


def _closure(fn, name, default):
    """A value a library term's closure captured (e.g. the rear takeoff's frames), else ``default``."""
    try:
        return inspect.getclosurevars(fn).nonlocals.get(name, default)
    except (TypeError, ValueError):
        return default


# ------------------------------------------------------------------------------- verify --------------
def verify(problem, trajectory, V_plus=None, impulse=None, factor: int = 4, tolerance: float = 1e-6,
           momentum_tolerance: float = 1e-3) -> VerificationReport:
    """Re-evaluate every named constraint of ``problem`` on ``trajectory`` (a
    :class:`~gaitopt.transcription.base.Trajectory`) with numpy and Pinocchio.

    V_plus (20,), impulse (6,): the optimiser's post-impact floating-base velocity and impulse, compared
    with Pinocchio's impact map at the trajectory's end (constraint ``"impact"``; skipped if None). All
    other impact-related checks (impulse, rear_takeoff, periodicity, vertical momentum) use the
    recomputed values. factor: fine-grid refinement of the mesh (see :func:`fine_grid`). tolerance:
    the largest scaled violation that passes. momentum_tolerance: the largest |vertical momentum
    residual| that passes.
    """
    biped = problem.biped
    chain = biped.chain
    mg = biped.mass * biped.gravity
    L, width, mu = biped.foot_length, biped.foot_width, biped.friction
    notes: list[str] = []

    # --- fine grid and samples ----------------------------------------------------------------------
    grid = fine_grid(trajectory, factor)
    T = float(sum(d for _, _, d, _ in grid))
    nudge = JUNCTION_NUDGE * T
    ts, phase, s_ph, qs, vs, as_, segments = [], [], [], [], [], [], []
    for i, (name, t0, d, t) in enumerate(grid):
        tt = t.copy()
        if i > 0:
            tt[0] += nudge
        if i < len(grid) - 1:
            tt[-1] -= nudge
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in trajectory.sample(tt))
        start = sum(len(x) for x in ts)
        segments.append((name, slice(start, start + len(t)), t))
        ts.append(t), qs.append(q), vs.append(v), as_.append(a)
        phase += [name] * len(t)
        s_ph.append((t - t0) / d if d > 0 else np.zeros_like(t))
    t = np.concatenate(ts)
    q, v, a = np.vstack(qs), np.vstack(vs), np.vstack(as_)
    s_phase = np.concatenate(s_ph)
    sigma = t / T
    N = len(t)

    data = chain.createData()
    tau, wrench = np.zeros((N, NQ)), np.zeros((N, 6))
    for k in range(N):
        tau[k] = pin.rnea(chain, data, q[k], v[k], a[k])
        wrench[k] = data.liMi[1].act(data.f[1]).vector  # joint 1 hangs from the world at O_s
    fz = wrench[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = np.abs(fz) > 1e-9 * mg
        zmp = np.where(ok[:, None], np.column_stack([-wrench[:, 4], wrench[:, 3]]) / fz[:, None], np.nan)

    kdata = chain.createData()

    def frames_z(frames):
        ids = [biped.frame_id(f) for f in frames]
        out = np.zeros((N, len(ids)))
        for k in range(N):
            pin.framesForwardKinematics(chain, kdata, q[k])
            out[k] = [kdata.oMf[i].translation[2] for i in ids]
        return out

    def placement(frame, qk):
        pin.framesForwardKinematics(chain, kdata, qk)
        M = kdata.oMf[biped.frame_id(frame)]
        return M.translation.copy(), M.rotation.copy()

    # --- path constraints ---------------------------------------------------------------------------
    joints = list(biped.actuated_names)
    clearance = float(problem.options.get("clearance", 0.0))
    builtin_path = {
        "torque": (lambda idx: tau[idx, 1:], joints),
        "joint_angle": (lambda idx: q[idx, 1:], joints),
        "joint_velocity": (lambda idx: v[idx, 1:], joints),
        "flat_contact": (lambda idx: np.column_stack([
            fz[idx], mu * fz[idx] - np.hypot(wrench[idx, 0], wrench[idx, 1]), wrench[idx, 4],
            L * fz[idx] - wrench[idx, 4], width / 2 * fz[idx] - wrench[idx, 3], width / 2 * fz[idx] + wrench[idx, 3]]),
            ["f_z >= 0", "friction cone", "x_zmp <= 0", "x_zmp >= -L_p", "y_zmp <= l_p/2", "y_zmp >= -l_p/2"]),
        "toe_contact": (lambda idx: np.column_stack([
            fz[idx], mu * fz[idx] - np.hypot(wrench[idx, 0], wrench[idx, 1]),
            width / 2 * fz[idx] - wrench[idx, 3], width / 2 * fz[idx] + wrench[idx, 3]]),
            ["f_z >= 0", "friction cone", "y_zmp <= l_p/2", "y_zmp >= -l_p/2"]),
        "passive_toe": (lambda idx: tau[idx, :1], ["tau_0"]),
        "swing_clearance": (lambda idx: frames_z(SWING_CORNERS)[idx]
                            - (clearance * (4 * sigma[idx] * (1 - sigma[idx])) ** 2)[:, None], list(SWING_CORNERS)),
    }
    endpoint = np.zeros(N, bool)
    endpoint[[0, -1]] = True
    violations: dict[str, Violation] = {}
    for term in problem.path:
        mask = np.array([term.applies(p) for p in phase])
        if term.interior or term.name == "swing_clearance":
            mask &= ~endpoint
        idx = np.flatnonzero(mask)
        where_of = (lambda k, idx=idx: f"t={t[idx[k]]:.3f} s ({phase[idx[k]]})")
        if term.name in builtin_path:
            fn, rows = builtin_path[term.name]
            g = fn(idx) if idx.size else np.zeros((0, len(rows)))
        else:
            g, rows = _casadi_path(problem, term, q[idx], v[idx], a[idx], s_phase[idx], sigma[idx]), None
        violations[term.name] = _violation(term.name, g, term, rows, where_of, _scale_note(term))

    # --- impact, recomputed -------------------------------------------------------------------------
    qT, vT, q0, v0 = q[-1], v[-1], q[0], v[0]
    fm = biped.floating
    fd = fm.createData()
    fq, fv = biped.floating_q(qT), biped.floating_v(vT)
    pin.computeJointJacobians(fm, fd, fq)
    pin.updateFramePlacements(fm, fd)
    J = pin.getFrameJacobian(fm, fd, biped.frame_id("sw_toe", fm), pin.LOCAL_WORLD_ALIGNED)
    Vp = np.array(pin.impulseDynamics(fm, fd, fq, fv, J, 0.0, 0.0), dtype=float).copy()
    imp = np.array(fd.impulse_c, dtype=float).copy()
    v_plus_chain = np.concatenate([[0.0], Vp[6:]])
    q_next, v_next = biped.relabel(qT, v_plus_chain)
    Vp_solver = None if V_plus is None else np.asarray(V_plus, dtype=float).ravel()
    imp_solver = None if impulse is None else np.asarray(impulse, dtype=float).ravel()

    # --- event constraints --------------------------------------------------------------------------
    p_sole, R_sole = placement("sw_sole", qT)
    p_toe, _ = placement("sw_toe", qT)

    def rear_takeoff(term):
        frames = tuple(_closure(term.fn, "frames", STANCE_CORNERS))
        pin.forwardKinematics(fm, fd, fq, Vp)
        pin.updateFramePlacements(fm, fd)
        vz = [pin.getFrameVelocity(fm, fd, biped.frame_id(f, fm), pin.LOCAL_WORLD_ALIGNED).linear[2] for f in frames]
        return np.array(vz), list(frames)

    def impact_cmp(term):
        if Vp_solver is None or imp_solver is None:
            return None
        dV, dI = np.abs(Vp_solver - Vp), np.abs(imp_solver - imp)
        e = np.concatenate([dV / 0.01, dI / 1.0])
        return e, [f"V+[{i}]" for i in range(NV_FLOAT)] + [f"impulse[{i}]" for i in range(6)]

    def landing_approach(term):
        cm = biped.chain
        cd = cm.createData()
        pin.forwardKinematics(cm, cd, qT, vT)
        pin.updateFramePlacements(cm, cd)
        vz = [pin.getFrameVelocity(cm, cd, biped.frame_id(f), pin.LOCAL_WORLD_ALIGNED).linear[2] for f in SWING_CORNERS]
        return np.array(vz), list(SWING_CORNERS)

    landing = f"t=T={T:.3f} s (landing)"
    builtin_events = {
        "landing_approach": lambda term: (*landing_approach(term), landing),
        "landing_flat": lambda term: (np.array([p_sole[2], R_sole[0, 2], R_sole[1, 2]]),
                                      ["sw_sole z", "sw_sole R[0,2]", "sw_sole R[1,2]"], landing),
        "speed": lambda term: (np.array([p_toe[0] - problem.speed * T]), ["sw_toe x - v T"], landing),
        "impulse": lambda term: (np.array([imp[2], mu * imp[2] - np.hypot(imp[0], imp[1])]),
                                 ["I_z >= 0", "friction cone"], "impact"),
        "rear_takeoff": lambda term: (*rear_takeoff(term), "impact"),
        "periodicity": lambda term: (np.concatenate([q_next[1:] - q0[1:], v_next[1:] - v0[1:]]),
                                     [f"q {j}" for j in joints] + [f"v {j}" for j in joints], "impact -> t=0"),
        "trunk_roll_zero": lambda term: (np.array([placement("trunk_center", qT)[1][2, 1]]),
                                         ["trunk_center R[2,1]"], landing),
    }
    for term in problem.events:
        if term.name == "impact":
            res = impact_cmp(term)
            if res is None:
                notes.append("impact: no solver V_plus/impulse given, comparison skipped")
                continue
            e, rows = res
            r = int(np.argmax(np.where(np.isnan(e), np.inf, e)))
            violations["impact"] = Violation("impact", float(e[r]) if np.isfinite(e[r]) else math.inf,
                                             f"impact, {rows[r]}", _NOTES["impact"])
            continue
        if term.name in builtin_events:
            g, rows, where = builtin_events[term.name](term)
        else:
            g, rows, where = _casadi_event(problem, term, qT, vT, Vp, imp, q0, v0, T), None, "impact"
        violations[term.name] = _violation(term.name, g[None, :], term, rows, lambda k, w=where: w,
                                           _scale_note(term))

    max_violation = max([v_.value for v_ in violations.values()], default=0.0)

    # --- integrals and gait figures -----------------------------------------------------------------
    d = float(p_toe[0])
    int_fz = sum(float(_integrate(fz[sl], tt)) for _, sl, tt in segments)
    int_tt = sum(float(_integrate(np.sum(tau[sl, 1:] ** 2, axis=1), tt)) for _, sl, tt in segments)
    cost = int_tt / d if d > 0 else math.nan
    if not d > 0:
        notes.append(f"step length {d:.4g} m <= 0: cost undefined")
    cost_terms = {}
    for term in problem.costs:
        if term.name == "torque_squared":
            cost_terms[term.name] = term.weight * cost
            continue
        total = 0.0
        for name, sl, tt in segments:
            if term.applies(name):
                vals = _casadi_path(problem, term, q[sl], v[sl], a[sl], s_phase[sl], sigma[sl])[:, 0]
                total += float(_integrate(vals, tt))
        cost_terms[term.name] = term.weight * total / d if d > 0 else math.nan
    mean_fz = int_fz / T
    residual = (int_fz + imp[2] - mg * T) / (mg * T)
    yaw = math.degrees(math.atan2(R_sole[1, 0], R_sole[0, 0]))

    impact = {"impulse": imp, "V_plus": Vp, "v_minus": vT.copy(), "v_plus": v_next,
              "V_plus_solver": Vp_solver, "impulse_solver": imp_solver}
    report = VerificationReport(
        max_violation=float(max_violation), violations=violations, tolerance=float(tolerance), passed=False,
        t=t, phase=phase, q=q, v=v, a=a, tau=tau, wrench=wrench, zmp=zmp, impact=impact, V_plus=Vp,
        cost=cost, mean_vertical_grf=float(mean_fz), vertical_momentum_residual=float(residual),
        step_length=d, step_width=float(p_toe[1]), twist_deg=yaw,
        toe_angle_deg=float(np.degrees(np.max(q[:, 0]))), momentum_tolerance=float(momentum_tolerance),
        cost_terms=cost_terms, notes=notes)
    report.passed = bool(max_violation <= tolerance) and report.momentum_ok()
    return report


# ------------------------------------------------------------------------------- user terms ----------
def _casadi_path(problem, term, q, v, a, s, sigma) -> np.ndarray:
    """A user path (or cost) term's own CasADi function evaluated at k points -> (k, n)."""
    k = len(q)
    sq, sv, sa = ca.SX.sym("q", NQ), ca.SX.sym("v", NQ), ca.SX.sym("a", NQ)
    ss, ssig = ca.SX.sym("s"), ca.SX.sym("sigma")
    out = term.fn(NodeContext(problem.dyn, sq, sv, sa, ss, ssig, backoff=False))
    out = ca.vec(out if isinstance(out, ca.SX) else ca.SX(ca.DM(np.atleast_1d(np.asarray(out, dtype=float)))))
    f = ca.Function(f"verify_{term.name}", [sq, sv, sa, ss, ssig], [out])
    if k == 0:
        return np.zeros((0, out.numel()))
    res = f.map(k)(q.T, v.T, a.T, np.asarray(s)[None, :], np.asarray(sigma)[None, :])
    return np.array(res, dtype=float).reshape(out.numel(), k).T


def _casadi_event(problem, term, q_end, v_end, V_plus, impulse, q_start, v_start, T) -> np.ndarray:
    """A user event term's own CasADi function evaluated at the (recomputed) impact -> (n,)."""
    syms = [ca.MX.sym(n, m) for n, m in (("q_end", NQ), ("v_end", NQ), ("V_plus", NV_FLOAT), ("impulse", 6),
                                         ("q_start", NQ), ("v_start", NQ), ("T", 1))]
    out = term.fn(EventContext(problem.dyn, *syms, speed=problem.speed))
    out = ca.vec(out if isinstance(out, ca.MX) else ca.MX(ca.DM(np.atleast_1d(np.asarray(out, dtype=float)))))
    f = ca.Function(f"verify_{term.name}", syms, [out])
    return np.array(f(q_end, v_end, V_plus, impulse, q_start, v_start, T), dtype=float).ravel()


__all__ = ["verify", "VerificationReport", "Violation", "fine_grid"]
