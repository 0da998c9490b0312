"""Initial guesses: a double-support configuration by inverse kinematics and a swing trajectory.

The first guess of a gait needs no earlier solution: the double-support configuration q_f (both feet
flat, swing toe at (d, w, 0), trunk upright, no twist) comes from a small IK problem solved with Ipopt;
the step then goes from q_i = E q_f to q_f with the swing knee and hip bent to lift the foot. Any
method can start from the resulting :class:`~gaitopt.transcription.base.Trajectory`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from gaitopt.errors import SolveError
from gaitopt.transcription.base import Trajectory


def nominal_step(speed: float) -> tuple[float, float]:
    """A plausible step length (m) and duration (s) at ``speed``: the paper's 0.39 m in 0.39 s at 1 m/s,
    with the length growing like sqrt(speed)."""
    d = 0.39 * np.sqrt(speed)
    return d, d / speed


#: halvings of the failed stride before :func:`longest_double_support` settles for the last step reached
BISECTIONS = 3


def double_support(problem, step_length: float, step_width: float | None = None, crouch: float = 0.02,
                   toe_angle: float = 0.0) -> np.ndarray:
    """q (nq,) with the swing foot flat, the swing toe at (step_length, step_width, 0), the rear (stance)
    foot rotated by ``toe_angle`` rad about its toe (0: flat), the trunk upright,
    midway between the feet, its hips near ``crouch`` m below the height of straight legs and midway
    along x (least squares, with the joint angles' squares).

    A small Ipopt problem with the step length as a parameter, solved by continuation: from feet
    together (bent knees, an easy start) to ``step_length`` in steps of at most 5 cm, each solve
    warm-started from the previous one (a direct solve from the bent-knee start fails for some step
    lengths, e.g. 0.33 and 0.35 m).

    Raises SolveError if a step length on the way is out of reach (:func:`longest_double_support`
    settles for the longest one reached instead)."""
    return _ik_continuation(problem, step_length, step_width, crouch, toe_angle, longest=False)[1]


def longest_double_support(problem, step_length: float, step_width: float | None = None, crouch: float = 0.02,
                           toe_angle: float = 0.0) -> tuple[float, np.ndarray]:
    """(d, q): :func:`double_support` at the longest step length d <= ``step_length`` (m) that its
    continuation reaches, the failed stride halved :data:`BISECTIONS` times (to 6 mm). A step in reach
    gives ``(step_length, double_support(...))``. On the calibrated Hydroid the feet flat reach
    0.47-0.48 m, the nominal step at 1.45-1.5 m/s."""
    return _ik_continuation(problem, step_length, step_width, crouch, toe_angle, longest=True)


def _ik_continuation(problem, step_length, step_width, crouch, toe_angle, longest: bool):
    """(d reached, q) of :func:`double_support`'s continuation; ``longest`` False: raise at a failure."""
    b, dyn = problem.biped, problem.dyn
    w = b.hip_spacing if step_width is None else step_width
    nq = b.dims.nq
    q, d = ca.MX.sym("q", nq), ca.MX.sym("d")
    p_sw, R_sw = dyn.placement("sw_toe")(q)
    p_tr, R_tr = dyn.placement("trunk_center")(q)
    leg = b.leg_length
    z_hip = b.ankle_height + ca.sqrt(leg**2 - (d / 2) ** 2) - crouch
    x_mid = float(dyn.placement("trunk_center")(np.zeros(nq))[0][0])  # above the ankles at q = 0
    upright = lambda R: ca.vertcat(R[0, 1], R[0, 2], R[1, 2])  # noqa: E731  (R = I near the identity)
    g = ca.vertcat(p_sw - ca.vertcat(d, w, 0.0), upright(R_sw), upright(R_tr), p_tr[1] - w / 2, q[0] - toe_angle)
    # the hips' height and fore-aft place are wishes, not constraints: with the ankle pitch at its
    # limit a long step needs lower hips
    f = ca.sumsqr(q) + 1e4 * (p_tr[2] - z_hip) ** 2 + 1e2 * (p_tr[0] - (x_mid + d / 2)) ** 2
    lo, hi = b.limits.lower.copy(), b.limits.upper.copy()
    solver = ca.nlpsol("ik", "ipopt", {"x": q, "p": d, "f": f, "g": g},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    x = np.zeros(nq)
    x[0] = toe_angle
    for leg_, sign in (("st", -1.0), ("sw", 1.0)):  # knees bent (the swing knee's sign mirrored by E)
        x[b.joint_index(leg_, "knee")] = sign * 0.3

    def solve(dk, x0):
        sol = solver(x0=x0, p=dk, lbx=lo, ubx=hi, lbg=0, ubg=0)
        return np.array(sol["x"]).ravel() if solver.stats()["success"] else None

    reached, n = 0.0, max(1, int(np.ceil(abs(step_length) / 0.05)))
    for dk in np.linspace(0.0, step_length, n + 1)[1:]:
        xk = solve(dk, x)
        if xk is None:
            if not longest:
                raise SolveError(f"inverse kinematics of the double support failed at step length {dk:.3f} m "
                                 f"({solver.stats()['return_status']})")
            out = dk
            for _ in range(BISECTIONS):  # halve the failed stride
                mid = (reached + out) / 2
                xm = solve(mid, x)
                if xm is None:
                    out = mid
                else:
                    x, reached = xm, mid
            return reached, x
        x, reached = xk, dk
    return reached, x


#: first guess of a gait with a toe phase: the flat subphase's share of the step, and the final toe
#: angle (rad); the paper's gait B at 1 m/s: 0.18 s of 0.42 s, 36.9 deg
FLAT_SHARE, TOE_ANGLE = 0.45, 0.35
#: gait B from a flat-foot optimum: the flat subphase's share, and the final toe angle (rad, 6 deg)
FLAT_SHARE_FROM_FLAT, TOE_ANGLE_FROM_FLAT = 0.6, 0.105


def swing_trajectory(problem, step_length: float | None = None, duration: float | None = None,
                     lift: float = 0.5) -> Trajectory:
    """A smooth step from E q_f to q_f, swing knee flexed by ``lift`` rad at mid-step. Without
    ``step_length``: :func:`nominal_step`'s, or the longest step the double support reaches if that is
    shorter (then a shorter step at the same speed: ``duration`` defaults to d / speed).

    With a toe phase (gait B) the flat subphase takes FLAT_SHARE of the step and the double support
    has the rear foot on its toe at TOE_ANGLE; the toe angle q0 stays 0 in the flat subphase and rises
    to it in the toe subphase (minimum-jerk), the other joints blend over the whole step."""
    b = problem.biped
    toe = [ph.toe_free for ph in problem.phases]
    if any(toe[:-1]) or len(toe) > 2:
        raise ValueError("first guess: a toe phase may only be the last of at most two phases")
    theta = TOE_ANGLE if toe[-1] else 0.0
    if step_length is None:  # the nominal step, or the longest the double support reaches
        d, qf = longest_double_support(problem, nominal_step(problem.speed)[0], toe_angle=theta)
        if d <= 0.0:
            raise SolveError("inverse kinematics of the double support failed at the first stride")
    else:
        d, qf = step_length, double_support(problem, step_length, toe_angle=theta)
    T = duration or d / problem.speed
    qi = b.relabel(qf)
    shares = [1.0] if len(toe) == 1 else ([FLAT_SHARE, 1 - FLAT_SHARE] if toe[-1] else [0.5, 0.5])
    Tf = T * shares[0] if toe[-1] else T
    bump = np.zeros(b.dims.nq)
    bump[b.joint_index("sw", "knee")] = lift
    bump[b.joint_index("sw", "hip_pitch")] = -lift / 2
    bump[b.joint_index("sw", "ankle_pitch")] = -lift / 2

    def sampler(t):
        s = np.clip(np.asarray(t) / T, 0, 1)[:, None]
        # minimum-jerk blend and a sin^2 bump: zero velocity at both ends
        blend = 10 * s**3 - 15 * s**4 + 6 * s**5
        dblend = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
        ddblend = (60 * s - 180 * s**2 + 120 * s**3) / T**2
        bm, dbm, ddbm = np.sin(np.pi * s) ** 2, np.pi * np.sin(2 * np.pi * s) / T, 2 * np.pi**2 * np.cos(2 * np.pi * s) / T**2
        q = qi + blend * (qf - qi) + bm * bump
        v = dblend * (qf - qi) + dbm * bump
        a = ddblend * (qf - qi) + ddbm * bump
        if theta:  # the toe: 0 until the heel rises at Tf, then a minimum-jerk rise to theta
            Tr = T - Tf
            r = np.clip((np.asarray(t) - Tf) / Tr, 0, 1)
            q[:, 0] = theta * (10 * r**3 - 15 * r**4 + 6 * r**5)
            v[:, 0] = theta * (30 * r**2 - 60 * r**3 + 30 * r**4) / Tr
            a[:, 0] = theta * (60 * r - 180 * r**2 + 120 * r**3) / Tr**2
        return q, v, a

    return Trajectory({ph.name: T * sh for ph, sh in zip(problem.phases, shares)}, sampler, np.linspace(0, T, 11))


def impact_guess(problem, trajectory: Trajectory) -> dict:
    """V+ and the impulse from the impact map at the trajectory's end."""
    q, v, _ = trajectory.sample(np.array([trajectory.T]))
    Vp, imp = problem.dyn.impact(q[0], v[0])
    return {"impact.V_plus": np.array(Vp), "impact.impulse": np.array(imp)}


def with_toe_rise(problem, trajectory: Trajectory, angle: float = TOE_ANGLE_FROM_FLAT) -> Trajectory:
    """``trajectory`` (whose phases are the problem's) with the stance heel rising in its toe phase: q0
    goes from 0 at heel-off to ``angle`` rad at the impact (minimum-jerk) and the stance ankle pitch
    turns back by as much, so that the shank keeps its orientation. The start of gait B from a flat-foot
    optimum (gait A's, retimed over the two subphases): the body's motion is kept, and the final toe
    angle starts inside its range."""
    names = list(problem.phase_names())
    if names[-1] != "toe" or list(trajectory.durations) != names:
        raise ValueError("with_toe_rise: the trajectory's last phase must be the problem's toe phase")
    Tr = trajectory.durations["toe"]
    Tf = trajectory.T - Tr
    k = problem.biped.joint_index("st", "ankle_pitch")

    def sampler(t):
        q, v, a = (np.array(x, dtype=float) for x in trajectory.sample(t))
        r = np.clip((np.asarray(t, dtype=float) - Tf) / Tr, 0.0, 1.0)
        rise = np.array([angle * (10 * r**3 - 15 * r**4 + 6 * r**5),
                         angle * (30 * r**2 - 60 * r**3 + 30 * r**4) / Tr,
                         angle * (60 * r - 180 * r**2 + 120 * r**3) / Tr**2])
        for x, d in zip((q, v, a), rise):
            x[:, 0] += d
            x[:, k] -= d
        return q, v, a

    return Trajectory(dict(trajectory.durations), sampler, trajectory.knot_times)
