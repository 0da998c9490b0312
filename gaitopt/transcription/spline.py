"""The paper's parameterisation (Section III, ``--method spline``): two cubic pieces per joint.

Gait A (Section III-A): each joint follows a C2 cubic spline with knots at 0, T/2, T, defined by the
initial state (q_i, qd_i), the intermediate configuration q_int at T/2 and the final state (q_f, qd_f).
With h = T/2, C2 continuity at the middle knot fixes the velocity there (clamped spline):

    qd_int = (3 (q_f - q_i) / h - qd_i - qd_f) / 4.

Gait B (Section III-B): the flat subphase is one cubic polynomial in time per joint from (q_i, qd_i) to
the configuration and velocity (q_int, qd_int) at which the heel rises, after T_f (the paper's 29
parameters T_f, q_f, qd_f of that subphase; q0 = 0 with zero rate throughout). The toe subphase is, by
default (``toe="time-law"``), the paper's: a geometric path q_r(s), cubic in a path variable s in
[0, 1] from (q_int, qd_int / sdot(0)) to (q_f, dq_r/ds(1)), travelled with the time law s(t) of the
zero dynamics about the toe, so that the passive toe's torque is zero ((18)-(33); parameters q_f,
dq_r/ds(1) and sdot(0), the duration T_r following from s reaching 1). Its transcription (lifted
path-variable states collocated in time, Gamma_0 = 0 at the points fixing sddot) is in
:mod:`gaitopt.transcription.toe_path`. ``toe="time-cubic"`` keeps the earlier variant: a second cubic
in *time* from (q_int, qd_int) to (q_f, qd_f) over T_r, with Gamma_0 = 0 imposed at the grid points
(the ``passive_toe`` path constraint) as the direct transcription does; no polynomial in time obeys
the zero dynamics between the points, which the time law does up to its collocation error.

The optimisation parameters are q_f (the double-support configuration), q_int, qd_f and T_f, as in the
paper (37 parameters there). Two differences, both written as equality constraints rather than
eliminated: (i) the paper's inverse kinematics of the double support (8 variables x_f, y_f, psi_f,
x_t, y_t, z_t, theta_t, phi_t) is left implicit: q_f is free and the event ``landing_flat`` puts the swing
foot flat on the ground (the paper's IK also resolves the redundancy of the two 7-joint legs, which the
text does not describe; here the optimiser chooses it); (ii) the initial state (q_i, qd_i) are variables
tied to the impact and relabeling (15)-(17) by the ``periodicity`` event instead of being substituted.
Gait B's toe subphase adds the paper's q_f, dq_r/ds(1) and sdot(0) (``spline.q_f``, ``spline.dq_f``,
``spline.sdot0``; the pre-impact velocity is dq_r/ds(1) sdot(1), (25)) and, as decision variables tied by
equalities, its duration T_r and the path variable's states at the points.
Gait A's spline trajectories, and gait B's with ``toe="time-cubic"``, are a subset of the direct
transcription's (dt), so dt's optimum costs no more; the time-law toe subphase is not a cubic in time,
but dt's piecewise cubics approximate it to the mesh error, so dt's optimum costs no more than the
spline's up to that error.

Constraints and the cost are evaluated on a uniform grid of 2M + 1 points (Simpson's rule). The
states at those points are "lifted": they are decision variables z_i = (q, v, a)(t_i) tied to the spline
by equality constraints, which changes nothing in the solution set but lets the NLP use the same
block-diagonal per-point derivatives as the direct transcription (an automatic Hessian through the dense
spline map costs ~0.2 s per evaluation). Gaits with one flat phase (A) or a flat then a toe phase (B).
In the time-law toe subphase the grid is uniform in time too (t_k = T_r s_k), the path variable's
states at the points being further decision variables (``toe.path``).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from gaitopt.errors import InputError
from gaitopt.transcription.base import Boundary, PhaseSamples, Trajectory, simpson
from gaitopt.transcription.blocks import A_SCALE, DURATION_SCALE, Q_SCALE, V_SCALE
from gaitopt.transcription.methods import MethodSpec
from gaitopt.transcription.toe_path import ToePath


def _basis(tau):
    """Hermite basis values and derivatives at normalised times tau (n,): arrays (4, n) each, for
    (p0, h m0, p1, h m1)."""
    t, t2, t3 = tau, tau**2, tau**3
    H = np.array([2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2])
    dH = np.array([6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, -6 * t2 + 6 * t, 3 * t2 - 2 * t])
    ddH = np.array([12 * t - 6, 6 * t - 4, -12 * t + 6, 6 * t - 2])
    return H, dH, ddH


def piece_eval(p0, m0, p1, m1, h, tau):
    """q, qd, qdd (nq, n) of the cubic Hermite piece from (p0, m0) to (p1, m1) over a duration h at
    normalised times tau (n,) in [0, 1], for CasADi or numpy arguments."""
    H, dH, ddH = _basis(np.clip(np.asarray(tau, dtype=float), 0.0, 1.0))
    cols = [p0, h * m0, p1, h * m1]
    sym = any(isinstance(c, (ca.MX, ca.SX)) for c in cols)
    comb = (lambda B: sum(c @ ca.DM(B[k]).T for k, c in enumerate(cols))) if sym else \
        (lambda B: sum(np.outer(c, B[k]) for k, c in enumerate(cols)))
    return comb(H), comb(dH) / h, comb(ddH) / h**2


def spline_eval(qi, vi, qm, qf, vf, T, s):
    """q, qd, qdd of gait A's 3-knot spline at normalised times s (n,): a list of (indices, q, v, a)
    per piece, matrices (nq, n_piece)."""
    h = T / 2
    vm = (3 * (qf - qi) / h - vi - vf) / 4
    s = np.asarray(s, dtype=float)
    first = s < 0.5
    out = []
    for piece, (p0, m0, p1, m1) in ((True, (qi, vi, qm, vm)), (False, (qm, vm, qf, vf))):
        idx = np.where(first == piece)[0]
        tau = 2 * s[idx] - (0.0 if piece else 1.0)
        out.append((idx, *piece_eval(p0, m0, p1, m1, h, tau)))
    return out


PARAMS = ("q_i", "v_i", "q_int", "v_int", "q_f", "v_f")
#: the toe subphase of gait B: the paper's path and time law, or a cubic in time
TOE_MODES = ("time-law", "time-cubic")


class PaperSpline:
    """The paper's cubic splines, constraints on a grid of ``2 * nodes + 1`` points per phase; ``toe``:
    the toe subphase of gait B, "time-law" (the paper's, default) or "time-cubic" (see the module
    docstring)."""

    name = "spline"

    def __init__(self, nodes: int = 30, toe: str = "time-law"):
        if toe not in TOE_MODES:
            raise InputError(f"unknown toe subphase {toe!r} (expected one of {', '.join(TOE_MODES)})")
        self.M = int(nodes)
        self.toe = toe
        self._spec = MethodSpec("spline", self.M, toe=toe)

    @property
    def spec(self) -> MethodSpec:
        return self._spec

    def exact_spec(self, problem) -> MethodSpec:
        """The spec (the grid is uniform: nothing depends on the problem)."""
        return self._spec

    # --- structure ----------------------------------------------------------------------------------
    @staticmethod
    def _two_phase(problem) -> bool:
        toe = [ph.toe_free for ph in problem.phases]
        if toe == [False]:
            return False
        if toe == [False, True]:
            return True
        raise InputError("--method spline supports gait A (flat) and gait B (flat, then toe) only")

    def _toe_path(self, problem) -> ToePath | None:
        """The toe subphase's path and time law (gait B with ``toe="time-law"``), else None."""
        if self.toe == "time-law" and self._two_phase(problem):
            return ToePath(self.M, problem.phases[1].name, problem.biped.dims.nq)
        return None

    def _knots(self, problem, var):
        """Knot states [(q, v)] x 3 and the two pieces [(knot a, knot b, duration, phase index)]. With the
        time law the last knot's velocity is dq_r/ds(1) sdot(1) and the toe piece is the path's."""
        g = {k: var[f"spline.{k}"] for k in PARAMS if f"spline.{k}" in var}
        if self._two_phase(problem):
            Tf, Tr = (var[f"{ph.name}.T"] for ph in problem.phases)
            tp = self._toe_path(problem)
            v_f = tp.end_velocity(var) if tp else g["v_f"]
            knots = [(g["q_i"], g["v_i"]), (g["q_int"], g["v_int"]), (g["q_f"], v_f)]
            return knots, [(0, 1, Tf, 0), (1, 2, Tr, 1)]
        T = var[f"{problem.phases[0].name}.T"]
        h = T / 2
        vm = (3 * (g["q_f"] - g["q_i"]) / h - g["v_i"] - g["v_f"]) / 4
        knots = [(g["q_i"], g["v_i"]), (g["q_int"], vm), (g["q_f"], g["v_f"])]
        return knots, [(0, 1, h, 0), (1, 2, h, 0)]

    def phase_points(self, problem, var, ip):
        """q, v, a (nq, 2M+1) of phase ``ip`` at its grid points, from the spline."""
        knots, pieces = self._knots(problem, var)
        tp = self._toe_path(problem)
        if tp is not None and ip == 1:
            return tp.points(var, *knots[1])
        s, _ = simpson(self.M)
        mine = [p for p in pieces if p[3] == ip]
        if len(mine) == 1:
            a, b, h, _ = mine[0]
            return piece_eval(*knots[a], *knots[b], h, s)
        parts = [piece_eval(*knots[a], *knots[b], h, 2 * s[idx] - k)
                 for k, ((a, b, h, _), idx) in enumerate(zip(mine, (np.where(s < 0.5)[0], np.where(s >= 0.5)[0])))]
        return [ca.horzcat(parts[0][j], parts[1][j]) for j in range(3)]

    # --- declaration --------------------------------------------------------------------------------
    def declare(self, problem, layout) -> None:
        two, nq = self._two_phase(problem), problem.biped.dims.nq
        lim = problem.biped.limits
        lo, hi = lim.lower.copy(), lim.upper.copy()
        vmax = lim.velocity.copy()
        flat_lo, flat_hi, flat_v = lo.copy(), hi.copy(), vmax.copy()
        flat_lo[0] = flat_hi[0] = flat_v[0] = 0.0
        for k in ("q_i", "q_int"):
            layout.add(f"spline.{k}", (nq, 1), flat_lo, flat_hi, 0.0, 1.0)
        layout.add("spline.v_i", (nq, 1), -flat_v, flat_v, 0.0, 1.0)
        tp = self._toe_path(problem)
        if two:
            layout.add("spline.v_int", (nq, 1), -flat_v, flat_v, 0.0, 1.0)
            layout.add("spline.q_f", (nq, 1), lo, hi, 0.0, 1.0)
            if tp is not None:
                tp.declare(layout, lim, problem.phases[1].duration_bounds[1])
            else:
                layout.add("spline.v_f", (nq, 1), -vmax, vmax, 0.0, 1.0)
        else:
            layout.add("spline.q_f", (nq, 1), flat_lo, flat_hi, 0.0, 1.0)
            layout.add("spline.v_f", (nq, 1), -flat_v, flat_v, 0.0, 1.0)
        scale = np.concatenate([np.full(nq, Q_SCALE), np.full(nq, V_SCALE), np.full(nq, A_SCALE)])
        for ph in problem.phases:
            layout.add(f"{ph.name}.T", (1, 1), ph.duration_bounds[0], ph.duration_bounds[1], 0.4, DURATION_SCALE)
            amax = np.full(nq, 2000.0)
            plo, phi, pv = (lo, hi, vmax) if ph.toe_free else (flat_lo, flat_hi, flat_v)
            if not ph.toe_free:
                amax[0] = 0.0
            zlo, zhi = np.concatenate([plo, -pv, -amax]), np.concatenate([phi, pv, amax])
            zlo = np.tile(zlo[:, None], 2 * self.M + 1)
            if ph.toe_free:
                zlo[0, 0] = -np.inf  # heel-off: q0 = 0 by the spline (HermiteSimpson.inequalities)
            layout.add(f"{ph.name}.z", (3 * nq, 2 * self.M + 1), zlo, zhi, 0.0, scale)

    # --- symbolic views -----------------------------------------------------------------------------
    def samples(self, problem, var) -> list[PhaseSamples]:
        s, w, nq = *simpson(self.M), problem.biped.dims.nq
        out = []
        for ph in problem.phases:
            z = var[f"{ph.name}.z"]
            out.append(PhaseSamples(ph.name, z[:nq, :], z[nq:2 * nq, :], z[2 * nq:, :], s, w, var[f"{ph.name}.T"],
                                    z_block=f"{ph.name}.z"))
        return out

    def boundary(self, problem, var) -> Boundary:
        knots, _ = self._knots(problem, var)
        return Boundary(*knots[0], *knots[2])

    def equalities(self, problem, var):
        eqs, nq = [], problem.biped.dims.nq
        for ip, ph in enumerate(problem.phases):
            z = var[f"{ph.name}.z"]
            Q, V, A = self.phase_points(problem, var, ip)
            r0 = 0 if ph.toe_free else 1  # in a flat phase the toe rows are fixed to zero
            rows = slice(r0, nq)
            eqs += [(f"{ph.name}.lift_q", ca.vec(z[r0:nq, :] - Q[rows, :]), 0.01),
                    (f"{ph.name}.lift_v", ca.vec(z[nq + r0:2 * nq, :] - V[rows, :]), 0.01),
                    (f"{ph.name}.lift_a", ca.vec(z[2 * nq + r0:, :] - A[rows, :]), 0.1)]
        tp = self._toe_path(problem)
        if tp is not None:
            eqs += tp.equalities(var)
        return eqs

    def inequalities(self, problem, var):
        """Angle and speed limits for all t through the Bezier hulls of each cubic piece (see
        :meth:`gaitopt.transcription.hermite_simpson.HermiteSimpson.inequalities`). The time-law toe
        subphase: the angle limits through the hull of its path in s, the speed limits through a hull
        of the path's tangent times a bound of sdot on each interval, both for all t
        (:meth:`gaitopt.transcription.toe_path.ToePath.inequalities`)."""
        knots, pieces = self._knots(problem, var)
        lim, nq = problem.biped.limits, problem.biped.dims.nq
        tp = self._toe_path(problem)
        out = []
        for k, (a, b, h, ip) in enumerate(pieces):
            if tp is not None and ip == 1:
                out += tp.inequalities(var, *knots[1], lim)
                continue
            (p0, m0), (p1, m1) = knots[a], knots[b]
            r = slice(0 if problem.phases[ip].toe_free else 1, nq)
            a0 = (-6 * p0 + 6 * p1 - 4 * h * m0 - 2 * h * m1) / h**2  # qddot at the piece's start
            for tag, e in (("q_in", p0 + h / 3 * m0), ("q_out", p1 - h / 3 * m1)):
                lo = lim.lower[r].copy()
                if tag == "q_in" and problem.phases[ip].toe_free:
                    lo[0] = -np.inf  # q0 + h/3 v0 = 0 at heel-off, identically
                out.append((f"spline.piece{k}.hull_{tag}", e[r], lo, lim.upper[r], 1.0))
            # v is quadratic on the piece: control points m0, m0 + h a0 / 2, m1
            out.append((f"spline.piece{k}.hull_v", (m0 + h / 2 * a0)[r], -lim.velocity[r], lim.velocity[r],
                        lim.velocity[r]))
        return out

    # --- numeric ------------------------------------------------------------------------------------
    def trajectory(self, problem, values) -> Trajectory:
        tp = self._toe_path(problem)
        vals = {k: np.asarray(v, dtype=float).reshape(-1, 1) if v.size > 1 else float(np.ravel(v)[0])
                for k, v in values.items() if k.startswith("spline.") or k.endswith(".T")}
        if tp is not None:
            vals[tp.block] = np.asarray(values[tp.block], dtype=float).reshape(3, -1)
        knots, pieces = self._knots(problem, vals)
        knots = [(np.ravel(q), np.ravel(v)) for q, v in knots]
        toe_sample = tp.sampler(vals, *knots[1], problem.dyn) if tp is not None else None
        hs = [float(h) for _, _, h, _ in pieces]
        edges = np.cumsum([0.0] + hs)
        durations = {ph.name: float(vals[f"{ph.name}.T"]) for ph in problem.phases}

        nq = problem.biped.dims.nq

        def sampler(t):
            t = np.asarray(t, dtype=float)
            q, v, a = np.zeros((3, len(t), nq))
            which = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(pieces) - 1)
            for k, (ka, kb, _, _) in enumerate(pieces):
                idx = np.where(which == k)[0]
                if idx.size and toe_sample is not None and k == 1:
                    q[idx], v[idx], a[idx] = toe_sample(t[idx] - edges[k])
                elif idx.size:
                    qq, vv, aa = piece_eval(*knots[ka], *knots[kb], hs[k], (t[idx] - edges[k]) / hs[k])
                    q[idx], v[idx], a[idx] = qq.T, vv.T, aa.T
            return q, v, a

        t0, nodes = 0.0, []
        for ph in problem.phases:
            nodes.append(t0 + np.linspace(0.0, durations[ph.name], self.M + 1))
            t0 += durations[ph.name]
        return Trajectory(durations, sampler, np.concatenate(nodes))

    def guess_from(self, problem, layout, trajectory: Trajectory, values: dict) -> None:
        """The spline through ``trajectory``'s states at its ends and at the middle knot (gait A: T/2;
        gait B: the end of the flat subphase), and the grid samples of that spline (not of
        ``trajectory``), so that the lifting equalities hold at the initial guess. The time-law toe
        subphase starts as the cubic in time would (s = t / T_r: :meth:`ToePath.guess`)."""
        names = problem.phase_names()
        durs = [trajectory.durations.get(n, trajectory.T / len(names)) for n in names]
        T = float(sum(durs))
        t_mid = durs[0] if self._two_phase(problem) else T / 2
        q, v, _ = trajectory.sample(np.array([0.0, t_mid, T]))
        params = {"spline.q_i": q[0], "spline.v_i": v[0], "spline.q_int": q[1], "spline.q_f": q[2]}
        if "spline.v_f" in layout:
            params["spline.v_f"] = v[2]
        if "spline.v_int" in layout:
            params["spline.v_int"] = v[1]
        for n, d in zip(names, durs):
            params[f"{n}.T"] = np.array([d])
        tp = self._toe_path(problem)
        if tp is not None:
            params.update(tp.guess(float(layout.clipped(f"{names[1]}.T", durs[1])[0, 0]), v[2]))
        for k, val in params.items():  # within the bounds, as Ipopt will start
            params[k] = layout.clipped(k, val)
            layout.set_initial(k, params[k])
        own = self.trajectory(problem, params)
        s = simpson(self.M)[0]
        t0 = 0.0
        for n in names:
            d = own.durations[n]
            qq, vv, aa = own.sample(t0 + d * s)
            layout.set_initial(f"{n}.z", np.hstack([qq, vv, aa]).T)
            t0 += d
