"""The passive toe, checked by simulation: does the planned toe motion obey Gamma_0 = 0?

In a toe-rotation phase the toe joint q0 is unactuated, so its motion is not chosen but follows from
the actuated joints' motion (the zero dynamics, paper eq. (6)):

    M_00(q) qdd_0 + M_0a(q) qdd_a + h_0(q, qd) = 0,

with M = ``pin.crba`` and h = ``pin.rnea(q, qd, 0)`` (gravity and velocity terms). A transcription can
impose Gamma_0 = 0 only at its points; between them the planned q0(t) is a polynomial and the residual
Gamma_0 is a discretisation error. :func:`toe_drift` measures what that error means physically: it
integrates the zero dynamics (RK4) from the planned state at heel-off, with the actuated joints
following the plan exactly (as a perfect joint tracker would make them), and reports how far the toe
angle the robot would really have drifts from the planned one (rad), and its rate (rad/s).

A drift delta of the root joint turns the whole robot rigidly about the toe line, so a point at distance
r from that line moves by r |delta|. The drift is therefore also reported as the largest displacement of
any frame of the robot it causes (m): max over the phase of |delta(t)| r_max(t), with r_max(t) the
largest distance of a frame origin (joints, bodies, trunk centre, sole corners) from the toe line at the
planned posture, from the root's column of the joint Jacobian (``pin.computeJointJacobians``): a frame
at p moves at v_0 + omega x p per unit of qd0. That displacement is the pass criterion
(:data:`gaitopt.verify.check.DRIFT_TOLERANCE_M`, with its reasoning).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass
class ToeDrift:
    """max_angle (rad), max_rate (rad/s): largest |q0_sim - q0_plan| and |qd0_sim - qd0_plan| over the
    toe phase; final_angle (rad): the difference at the impact; steps: RK4 steps used;
    max_displacement (m): the largest displacement of a frame of the robot the drift causes,
    max_t |q0_sim - q0_plan| r_max(t); reach (m): the largest r_max(t), a frame's distance from the toe
    line."""

    max_angle: float
    max_rate: float
    final_angle: float
    steps: int
    max_displacement: float
    reach: float


def toe_line_reach(model, data, q) -> float:
    """The largest distance (m) of a frame origin of ``model`` from the root joint's axis at ``q``: the
    displacement of that frame per radian of the root joint, |v_0 + omega x p| with (v_0, omega) the
    root's column of the joint Jacobian in the world frame (``pin.computeJointJacobians``)."""
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    col = data.J[:, 0]
    p = np.array([f.translation for f in data.oMf])
    return float(np.max(np.linalg.norm(col[:3] + np.cross(col[3:], p), axis=1)))


def toe_drift(biped, trajectory, phase: str = "toe", steps: int = 400) -> ToeDrift | None:
    """Integrate the toe's zero dynamics over ``phase`` of ``trajectory`` (None if it has no such phase)."""
    names = list(trajectory.durations)
    if phase not in names:
        return None
    t0 = float(sum(trajectory.durations[n] for n in names[:names.index(phase)]))
    T = float(trajectory.durations[phase])
    model, data = biped.chain, biped.chain.createData()
    h = T / steps
    eps = 1e-9 * max(T, 1.0)  # stay inside the phase (the accelerations may jump at heel-off)

    def plan(t):
        q, v, a = trajectory.sample(np.array([min(max(t, t0 + eps), t0 + T - eps)]))
        return q[0], v[0], a[0]

    def f(t, x):
        q, v, a = plan(t)
        q, v = q.copy(), v.copy()
        q[0], v[0] = x
        M = pin.crba(model, data, q)
        nle = pin.rnea(model, data, q, v, np.zeros_like(v))
        acc = -(M[0, 1:] @ a[1:] + nle[0]) / M[0, 0]
        return np.array([x[1], acc])

    q, v, _ = plan(t0)
    x = np.array([q[0], v[0]])
    worst_q = worst_v = worst_d = reach = 0.0
    for k in range(steps):
        t = t0 + k * h
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        qp, vp, _ = plan(t + h)
        r = toe_line_reach(model, data, qp)
        worst_q, worst_v = max(worst_q, abs(x[0] - qp[0])), max(worst_v, abs(x[1] - vp[0]))
        worst_d, reach = max(worst_d, abs(x[0] - qp[0]) * r), max(reach, r)
    return ToeDrift(float(worst_q), float(worst_v), float(x[0] - qp[0]), steps, float(worst_d), float(reach))
