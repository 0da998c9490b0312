"""The paper's parameterisation (Section III-A, ``--method spline``): cubic splines with 3 knots.

Each joint follows a C2 cubic spline with knots at 0, T/2, T, defined by the initial state (q_i, qd_i),
the intermediate configuration q_int at T/2 and the final state (q_f, qd_f). With h = T/2, C2
continuity at the middle knot fixes the velocity there (clamped spline):

    qd_int = (3 (q_f - q_i) / h - qd_i - qd_f) / 4.

The optimisation parameters are q_f (the double-support configuration), q_int, qd_f and T_f, as in the
paper (37 parameters there). Two differences, both written as equality constraints rather than
eliminated: (i) the paper's inverse kinematics of the double support (8 variables x_f, y_f, psi_f,
x_t, y_t, z_t, theta_t, phi_t) is left implicit: q_f is free and the event ``landing_flat`` puts the swing
foot flat on the ground (the paper's IK also resolves the redundancy of the two 7-joint legs, which the
text does not describe; here the optimiser chooses it); (ii) the initial state (q_i, qd_i) are variables
tied to the impact and relabeling (15)-(17) by the ``periodicity`` event instead of being substituted.
The spline trajectories are a subset of the direct transcription's (dt), so dt's optimum costs no more.

Constraints and the cost are evaluated on a uniform grid of 2M + 1 points (Simpson's rule). The
states at those points are "lifted": they are decision variables z_i = (q, v, a)(t_i) tied to the spline
by equality constraints, which changes nothing in the solution set but lets the NLP use the same
block-diagonal per-point derivatives as the direct transcription (an automatic Hessian through the dense
spline map costs ~0.2 s per evaluation). Only single-phase (flat-foot) gaits are supported.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from gaitopt.errors import InputError
from gaitopt.robot.model import NQ
from gaitopt.transcription.base import Boundary, PhaseSamples, Trajectory, simpson


def _basis(tau):
    """Hermite basis values and derivatives at normalised times tau (n,): arrays (4, n) each, for
    (p0, h m0, p1, h m1)."""
    t, t2, t3 = tau, tau**2, tau**3
    H = np.array([2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2])
    dH = np.array([6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, -6 * t2 + 6 * t, 3 * t2 - 2 * t])
    ddH = np.array([12 * t - 6, 6 * t - 4, -12 * t + 6, 6 * t - 2])
    return H, dH, ddH


def spline_eval(qi, vi, qm, qf, vf, T, s):
    """q, qd, qdd of the 3-knot spline at normalised times s (n,), for CasADi or numpy arguments.
    Returns matrices (15, n)."""
    h = T / 2
    vm = (3 * (qf - qi) / h - vi - vf) / 4
    s = np.asarray(s, dtype=float)
    first = s < 0.5
    out = []
    for piece, (p0, m0, p1, m1) in ((True, (qi, vi, qm, vm)), (False, (qm, vm, qf, vf))):
        idx = np.where(first == piece)[0]
        tau = np.clip(2 * s[idx] - (0.0 if piece else 1.0), 0.0, 1.0)
        H, dH, ddH = _basis(tau)
        cols = [p0, h * m0, p1, h * m1]
        q = sum(c @ ca.DM(H[k]).T if isinstance(c, (ca.MX, ca.SX)) else np.outer(c, H[k]) for k, c in enumerate(cols))
        v = sum(c @ ca.DM(dH[k]).T if isinstance(c, (ca.MX, ca.SX)) else np.outer(c, dH[k])
                for k, c in enumerate(cols)) / h
        a = sum(c @ ca.DM(ddH[k]).T if isinstance(c, (ca.MX, ca.SX)) else np.outer(c, ddH[k])
                for k, c in enumerate(cols)) / h**2
        out.append((idx, q, v, a))
    return out


class PaperSpline:
    """The paper's 3-knot cubic splines, constraints on a grid of ``2 * nodes + 1`` points."""

    name = "spline"

    def __init__(self, nodes: int = 30):
        self.M = int(nodes)

    def _check(self, problem):
        if len(problem.phases) != 1 or problem.phases[0].toe_free:
            raise InputError("--method spline supports only the flat-foot single-phase gait (A)")

    def declare(self, problem, layout) -> None:
        self._check(problem)
        lim = problem.biped.limits
        lo, hi = lim.lower.copy(), lim.upper.copy()
        vmax = lim.velocity.copy()
        lo[0] = hi[0] = vmax[0] = 0.0
        for k in ("q_i", "q_int", "q_f"):
            layout.add(f"spline.{k}", (NQ, 1), lo, hi, 0.0, 1.0)
        for k in ("v_i", "v_f"):
            layout.add(f"spline.{k}", (NQ, 1), -vmax, vmax, 0.0, 1.0)
        ph = problem.phases[0]
        layout.add(f"{ph.name}.T", (1, 1), ph.duration_bounds[0], ph.duration_bounds[1], 0.4, 0.1)
        amax = np.full(NQ, 2000.0)
        amax[0] = 0.0
        zlo, zhi = np.concatenate([lo, -vmax, -amax]), np.concatenate([hi, vmax, amax])
        scale = np.concatenate([np.ones(NQ), np.ones(NQ), np.full(NQ, 10.0)])
        layout.add(f"{ph.name}.z", (3 * NQ, 2 * self.M + 1), zlo, zhi, 0.0, scale)

    def _params(self, problem, var):
        return [var[f"spline.{k}"] for k in ("q_i", "v_i", "q_int", "q_f", "v_f")] + [var[f"{problem.phases[0].name}.T"]]

    def _spline_points(self, problem, var):
        qi, vi, qm, qf, vf, T = self._params(problem, var)
        s, _ = simpson(self.M)
        parts = spline_eval(qi, vi, qm, qf, vf, T, s)
        return [ca.horzcat(*[p[k] for p in parts]) for k in (1, 2, 3)]

    def samples(self, problem, var) -> list[PhaseSamples]:
        name = problem.phases[0].name
        z = var[f"{name}.z"]
        s, w = simpson(self.M)
        return [PhaseSamples(name, z[:NQ, :], z[NQ:2 * NQ, :], z[2 * NQ:, :], s, w, var[f"{name}.T"],
                             z_block=f"{name}.z")]

    def boundary(self, problem, var) -> Boundary:
        qi, vi, _, qf, vf, _ = self._params(problem, var)
        return Boundary(qi, vi, qf, vf)

    def equalities(self, problem, var):
        z = var[f"{problem.phases[0].name}.z"]
        Q, V, A = self._spline_points(problem, var)
        rows = slice(1, NQ)  # the toe rows are fixed to zero
        return [("spline.lift_q", ca.vec(z[rows, :] - Q[rows, :]), 0.01),
                ("spline.lift_v", ca.vec(z[NQ + 1:2 * NQ, :] - V[rows, :]), 0.01),
                ("spline.lift_a", ca.vec(z[2 * NQ + 1:, :] - A[rows, :]), 0.1)]

    def inequalities(self, problem, var):
        """Angle and speed limits for all t through the Bezier hulls of each cubic piece (see
        :meth:`gaitopt.transcription.hermite_simpson.HermiteSimpson.inequalities`)."""
        qi, vi, qm, qf, vf, T = self._params(problem, var)
        h = T / 2
        vmid = (3 * (qf - qi) / h - vi - vf) / 4
        lim = problem.biped.limits
        r = slice(1, NQ)
        out = []
        for name, (p0, m0, p1, m1) in (("first", (qi, vi, qm, vmid)), ("second", (qm, vmid, qf, vf))):
            a0 = (-6 * p0 + 6 * p1 - 4 * h * m0 - 2 * h * m1) / h**2  # qddot at the piece's start
            for tag, e in (("q_in", p0 + h / 3 * m0), ("q_out", p1 - h / 3 * m1)):
                out.append((f"spline.{name}.hull_{tag}", e[r], lim.lower[1:], lim.upper[1:], 1.0))
            # v is quadratic on the piece: control points m0, m0 + h a0 / 2, m1
            out.append((f"spline.{name}.hull_v", (m0 + h / 2 * a0)[r], -lim.velocity[1:], lim.velocity[1:],
                        lim.velocity[1:]))
        return out

    def trajectory(self, problem, values) -> Trajectory:
        qi, vi, qm, qf, vf = (values[f"spline.{k}"].ravel() for k in ("q_i", "v_i", "q_int", "q_f", "v_f"))
        name = problem.phases[0].name
        T = float(values[f"{name}.T"].ravel()[0])

        def sampler(t):
            s = np.clip(np.asarray(t) / T, 0, 1)
            q, v, a = np.zeros((3, len(s), NQ))
            for idx, qq, vv, aa in spline_eval(qi, vi, qm, qf, vf, T, s):
                q[idx], v[idx], a[idx] = qq.T, vv.T, aa.T
            return q, v, a

        return Trajectory({name: T}, sampler, np.linspace(0.0, T, self.M + 1))

    def guess_from(self, problem, layout, trajectory: Trajectory, values: dict) -> None:
        """The spline through ``trajectory``'s ends and midpoint, and the grid samples of that spline
        (not of ``trajectory``), so that the lifting equalities hold at the initial guess."""
        T = trajectory.T
        q, v, _ = trajectory.sample(np.array([0.0, T / 2, T]))
        name = problem.phases[0].name
        params = {"spline.q_i": q[0], "spline.v_i": v[0], "spline.q_int": q[1], "spline.q_f": q[2],
                  "spline.v_f": v[2], f"{name}.T": np.array([T])}
        for k, val in params.items():  # within the bounds, as Ipopt will start
            params[k] = layout.clipped(k, val)
            layout.set_initial(k, params[k])
        q, v, a = self.trajectory(problem, params).sample(T * simpson(self.M)[0])
        layout.set_initial(f"{name}.z", np.hstack([q, v, a]).T)
