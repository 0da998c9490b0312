"""Path constraints re-evaluated on the fine grid, independently of the optimiser.

Each library path term names its check (``term.check``); :data:`PATH_CHECKS` maps that key to a numpy
function of the Pinocchio samples (:class:`~gaitopt.verify.sampling.Samples`), returning g (k, rows) at
the k sample indices ``idx`` and the rows' names. A term without a check (a user's) is evaluated with
its own CasADi function (:func:`casadi_path`). Dispatching by the term's declared check, not by its
name, means a user term that happens to be called ``"torque"`` is checked by its own formula.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from gaitopt.problem.library import LEG_GAP_FRAMES, SWING_CORNERS
from gaitopt.problem.terms import NodeContext


def _torque(S, ctx, idx, term):
    return S.tau[idx, 1:], list(ctx.biped.actuated_names)


def _joint_angle(S, ctx, idx, term):
    return S.q[idx, 1:], list(ctx.biped.actuated_names)


def _joint_velocity(S, ctx, idx, term):
    return S.v[idx, 1:], list(ctx.biped.actuated_names)


def _flat_contact(S, ctx, idx, term):
    b, w = ctx.biped, S.wrench[idx]
    fz, mu, L, lw = w[:, 2], b.friction, b.foot_length, b.foot_width
    g = np.column_stack([fz, mu * fz - np.hypot(w[:, 0], w[:, 1]), w[:, 4], L * fz - w[:, 4],
                         lw / 2 * fz - w[:, 3], lw / 2 * fz + w[:, 3]])
    return g, ["f_z >= 0", "friction cone", "x_zmp <= 0", "x_zmp >= -L_p", "y_zmp <= l_p/2", "y_zmp >= -l_p/2"]


def _toe_contact(S, ctx, idx, term):
    b, w = ctx.biped, S.wrench[idx]
    fz, mu, lw = w[:, 2], b.friction, b.foot_width
    g = np.column_stack([fz, mu * fz - np.hypot(w[:, 0], w[:, 1]), lw / 2 * fz - w[:, 3], lw / 2 * fz + w[:, 3]])
    return g, ["f_z >= 0", "friction cone", "y_zmp <= l_p/2", "y_zmp >= -l_p/2"]


def _passive_toe(S, ctx, idx, term):
    return S.tau[idx, :1], ["tau_0"]


def _toe_angle(S, ctx, idx, term):
    return S.q[idx, :1], ["q_0"]


def _swing_clearance(S, ctx, idx, term):
    h = float(term.params["height"])
    floor = h * (4 * S.sigma[idx] * (1 - S.sigma[idx])) ** 2
    return ctx.kin.heights(SWING_CORNERS, S.q[idx]) - floor[:, None], list(SWING_CORNERS)


#: the frames :func:`leg_gaps` reads: the trunk's and both legs' :data:`LEG_GAP_FRAMES`
LEG_GAP_POINTS = ("trunk_center", *(f"{leg}_{f}" for f in LEG_GAP_FRAMES for leg in ("st", "sw")))


def leg_gaps(placements) -> np.ndarray:
    """e_y(R_trunk)' (p_sw - p_st) (m) of each of :data:`LEG_GAP_FRAMES` (the numpy twin of
    :func:`gaitopt.problem.library.leg_gap`), from the placements of :data:`LEG_GAP_POINTS`
    (:meth:`~gaitopt.verify.sampling.Kinematics.placements`)."""
    ey = placements["trunk_center"][1][:, 1]
    return np.array([ey @ (placements[f"sw_{f}"][0] - placements[f"st_{f}"][0]) for f in LEG_GAP_FRAMES])


def _leg_gap(S, ctx, idx, term):
    rows = [leg_gaps(ctx.kin.placements(LEG_GAP_POINTS, S.q[k])) for k in idx]
    return np.array(rows), [f"{f} gap" for f in LEG_GAP_FRAMES]


def _trunk_tilt(S, ctx, idx, term):
    return np.array([[ctx.kin.placement("trunk_center", S.q[k])[1][2, 2]] for k in idx]), ["cos(trunk tilt)"]


PATH_CHECKS = {
    "torque": _torque,
    "joint_angle": _joint_angle,
    "joint_velocity": _joint_velocity,
    "flat_contact": _flat_contact,
    "toe_contact": _toe_contact,
    "passive_toe": _passive_toe,
    "toe_angle": _toe_angle,
    "swing_clearance": _swing_clearance,
    "trunk_tilt": _trunk_tilt,
    "leg_gap": _leg_gap,
}

NOTES = {
    "torque": "fraction of the torque limit",
    "joint_angle": "rad",
    "joint_velocity": "fraction of the velocity limit",
    "flat_contact": "per m g (f_z, exact friction cone), per m g L_p (ZMP rows times f_z)",
    "toe_contact": "per m g (f_z, exact friction cone), per m g L_p (ZMP rows times f_z)",
    "passive_toe": "per m g L_p (toe torque, N.m)",
    "toe_angle": "rad",
    "swing_clearance": "per 0.01 m",
    "trunk_tilt": "per 0.01 of cos(tilt)",
    "leg_gap": "per 0.01 m",
}


def evaluate(S, ctx, term, idx):
    """(g (k, rows), row names or None) of a path term at the samples ``idx``."""
    if term.check is not None:
        if term.check not in PATH_CHECKS:
            raise KeyError(f"path term {term.name!r}: no verification check {term.check!r}")
        if idx.size == 0:
            return np.zeros((0, 1)), None
        return PATH_CHECKS[term.check](S, ctx, idx, term)
    return casadi_path(ctx.problem, term, S.q[idx], S.v[idx], S.a[idx], S.s_phase[idx], S.sigma[idx]), None


def casadi_path(problem, term, q, v, a, s, sigma) -> np.ndarray:
    """A user path (or cost) term's own CasADi function evaluated at k points -> (k, n)."""
    k, nq = len(q), problem.biped.dims.nq
    sq, sv, sa = ca.SX.sym("q", nq), ca.SX.sym("v", nq), ca.SX.sym("a", nq)
    ss, ssig = ca.SX.sym("s"), ca.SX.sym("sigma")
    out = term.fn(NodeContext(problem.dyn, sq, sv, sa, ss, ssig, backoff=False))
    out = ca.vec(out if isinstance(out, ca.SX) else ca.SX(ca.DM(np.atleast_1d(np.asarray(out, dtype=float)))))
    f = ca.Function(f"verify_{term.name}", [sq, sv, sa, ss, ssig], [out])
    if k == 0:
        return np.zeros((0, out.numel()))
    res = f.map(k)(q.T, v.T, a.T, np.asarray(s)[None, :], np.asarray(sigma)[None, :])
    return np.array(res, dtype=float).reshape(out.numel(), k).T
