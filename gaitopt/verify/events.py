"""The impact recomputed by Pinocchio and the event constraints checked against it.

:func:`recompute_impact` solves the impact (12) from the trajectory's end state with
``pin.impulseDynamics`` on the floating-base model (base at the stance toe, rotated by the toe angle
q0: the rear foot may be flat, gait A, or on its toe, gait B), and relabels the post-impact state
(15)-(17). :data:`EVENT_CHECKS` maps each library event term's ``check`` key to a numpy function
returning (g, row names, where); user terms are evaluated with their own CasADi function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

from gaitopt.problem.library import STANCE_CORNERS, SWING_CORNERS
from gaitopt.problem.terms import EventContext


@dataclass
class Impact:
    """The step's end and the impact, recomputed. q_end, v_end (nq,): pre-impact chain state;
    V_plus (nq + 5,): post-impact floating-base velocity; impulse (6,) on the landing foot (about its toe,
    world axes); q_next, v_next (nq,): the relabeled post-impact state; q_start, v_start: the step's
    initial state; T: the step's duration (s)."""

    q_end: np.ndarray
    v_end: np.ndarray
    V_plus: np.ndarray
    impulse: np.ndarray
    q_next: np.ndarray
    v_next: np.ndarray
    q_start: np.ndarray
    v_start: np.ndarray
    T: float


def recompute_impact(biped, q_end, v_end, q_start, v_start, T) -> Impact:
    fm = biped.floating
    fd = fm.createData()
    fq, fv = biped.floating_q(q_end), biped.floating_v(v_end)
    pin.computeJointJacobians(fm, fd, fq)
    pin.updateFramePlacements(fm, fd)
    J = pin.getFrameJacobian(fm, fd, biped.frame_id("sw_toe", fm), pin.LOCAL_WORLD_ALIGNED)
    Vp = np.array(pin.impulseDynamics(fm, fd, fq, fv, J, 0.0, 0.0), dtype=float).copy()
    imp = np.array(fd.impulse_c, dtype=float).copy()
    q_next, v_next = biped.relabel(q_end, np.concatenate([[0.0], Vp[6:]]))
    return Impact(q_end.copy(), v_end.copy(), Vp, imp, q_next, v_next, q_start.copy(), v_start.copy(), float(T))


def post_impact_velocity_z(biped, imp: Impact, frames) -> np.ndarray:
    """Vertical post-impact velocity (m/s) of frames of the floating model."""
    fm = biped.floating
    fd = fm.createData()
    pin.forwardKinematics(fm, fd, biped.floating_q(imp.q_end), imp.V_plus)
    pin.updateFramePlacements(fm, fd)
    return np.array([pin.getFrameVelocity(fm, fd, biped.frame_id(f, fm), pin.LOCAL_WORLD_ALIGNED).linear[2]
                     for f in frames])


LANDING = "landing"


def _landing_flat(ctx, imp, term):
    p, R = ctx.kin.placement("sw_sole", imp.q_end)
    return np.array([p[2], R[0, 2], R[1, 2]]), ["sw_sole z", "sw_sole R[0,2]", "sw_sole R[1,2]"], LANDING


def _landing_approach(ctx, imp, term):
    vz = [ctx.kin.twist(f, imp.q_end, imp.v_end)[2] for f in SWING_CORNERS]
    return np.array(vz), list(SWING_CORNERS), LANDING


def _landing_at_rest(ctx, imp, term):
    tw = ctx.kin.twist("sw_sole", imp.q_end, imp.v_end)
    return tw, ["v_x", "v_y", "v_z", "w_x", "w_y", "w_z"], LANDING


def progression(ctx, imp: Impact) -> float:
    """Distance walked per step (m): half the two-step displacement, the second step mirrored in the
    landing foot's frame (see :func:`gaitopt.problem.library.step_progression`), here by composing the
    Pinocchio placements: step 2 lands at M1 S M1 (S the mirror y -> -y), its toe at D."""
    p, _ = ctx.kin.placement("sw_toe", imp.q_end)
    _, R = ctx.kin.placement("sw_sole", imp.q_end)
    S = np.diag([1.0, -1.0, 1.0])
    D = p + R @ S @ p
    return float(np.hypot(D[0], D[1]) / 2)


def _speed(ctx, imp, term):
    return np.array([progression(ctx, imp) - ctx.problem.speed * imp.T]), ["d - v T"], LANDING


def _impulse(ctx, imp, term):
    I, mu = imp.impulse, ctx.biped.friction
    return np.array([I[2], mu * I[2] - np.hypot(I[0], I[1])]), ["I_z >= 0", "friction cone"], "impact"


def _rear_takeoff(ctx, imp, term):
    frames = tuple(term.params.get("frames", STANCE_CORNERS))
    return post_impact_velocity_z(ctx.biped, imp, frames), list(frames), "impact"


def _periodicity(ctx, imp, term):
    joints = list(ctx.biped.actuated_names)
    g = np.concatenate([imp.q_next[1:] - imp.q_start[1:], imp.v_next[1:] - imp.v_start[1:]])
    return g, [f"q {j}" for j in joints] + [f"v {j}" for j in joints], "impact -> t=0"


def _final_toe_angle(ctx, imp, term):
    return np.array([imp.q_end[0]]), ["q_0 at impact"], LANDING


def _trunk_roll_zero(ctx, imp, term):
    return np.array([ctx.kin.placement("trunk_center", imp.q_end)[1][2, 1]]), ["trunk_center R[2,1]"], LANDING


def _step_width(ctx, imp, term):
    return np.array([ctx.kin.placement("sw_toe", imp.q_end)[0][1]]), ["sw_toe y"], LANDING


def _impulse_share(ctx, imp, term):
    mg = ctx.biped.mass * ctx.biped.gravity
    return np.array([imp.impulse[2] - term.params["share"] * mg * imp.T]), ["I_z - share m g T"], "impact"


EVENT_CHECKS = {
    "landing_flat": _landing_flat,
    "landing_approach": _landing_approach,
    "landing_at_rest": _landing_at_rest,
    "speed": _speed,
    "impulse": _impulse,
    "rear_takeoff": _rear_takeoff,
    "periodicity": _periodicity,
    "final_toe_angle": _final_toe_angle,
    "trunk_roll_zero": _trunk_roll_zero,
    "step_width": _step_width,
    "impulse_share": _impulse_share,
}

NOTES = {
    "landing_flat": "per 0.01 (sole height m, sole z-axis tilt)",
    "landing_approach": "per 0.01 m/s (pre-impact vertical speed of the swing sole corners, <= 0)",
    "landing_at_rest": "per 0.01 m/s, rad/s (pre-impact twist of the swing sole)",
    "speed": "per 0.01 m",
    "impact": "solver vs Pinocchio: V+ per 0.01 m/s (rad/s), impulse per 1 N.s (N.m.s)",
    "impulse": "per 1 N.s (recomputed impulse, exact friction cone)",
    "rear_takeoff": "per 0.01 m/s (post-impact vertical speed of the rear sole)",
    "periodicity": "per 0.01 rad, rad/s",
    "final_toe_angle": "per 0.01 rad",
    "trunk_roll_zero": "per 0.01 (trunk R[2,1])",
    "step_width": "per 0.01 m",
    "impulse_share": "per 1 N.s (recomputed impulse)",
}


def impact_comparison(imp: Impact, V_plus_solver, impulse_solver):
    """Scaled differences between the optimiser's V+ and impulse and Pinocchio's, with row names, or
    None if the optimiser's values are not given."""
    if V_plus_solver is None or impulse_solver is None:
        return None
    dV, dI = np.abs(V_plus_solver - imp.V_plus), np.abs(impulse_solver - imp.impulse)
    e = np.concatenate([dV / 0.01, dI / 1.0])
    return e, [f"V+[{i}]" for i in range(len(imp.V_plus))] + [f"impulse[{i}]" for i in range(6)]


def evaluate(ctx, imp: Impact, term):
    """(g (n,), row names or None, where) of an event term at the recomputed impact."""
    if term.check is not None:
        if term.check not in EVENT_CHECKS:
            raise KeyError(f"event term {term.name!r}: no verification check {term.check!r}")
        return EVENT_CHECKS[term.check](ctx, imp, term)
    return casadi_event(ctx.problem, term, imp), None, "impact"


def casadi_event(problem, term, imp: Impact) -> np.ndarray:
    """A user event term's own CasADi function evaluated at the (recomputed) impact -> (n,)."""
    d = problem.biped.dims
    syms = [ca.MX.sym(n, m) for n, m in (("q_end", d.nq), ("v_end", d.nq), ("V_plus", d.nv_float), ("impulse", 6),
                                         ("q_start", d.nq), ("v_start", d.nq), ("T", 1))]
    out = term.fn(EventContext(problem.dyn, *syms, speed=problem.speed))
    out = ca.vec(out if isinstance(out, ca.MX) else ca.MX(ca.DM(np.atleast_1d(np.asarray(out, dtype=float)))))
    f = ca.Function(f"verify_{term.name}", syms, [out])
    return np.array(f(imp.q_end, imp.v_end, imp.V_plus, imp.impulse, imp.q_start, imp.v_start, imp.T),
                    dtype=float).ravel()


def twist_deg(ctx, imp: Impact) -> float:
    """Yaw of the landing sole at the impact (deg)."""
    _, R = ctx.kin.placement("sw_sole", imp.q_end)
    return math.degrees(math.atan2(R[1, 0], R[0, 0]))
