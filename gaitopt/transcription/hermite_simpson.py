"""Direct transcription by Hermite-Simpson collocation, in inverse-dynamics form (``--method dt``).

The points of a phase are its N + 1 knots and N midpoints, in time order; at each point the decision
variables are z = (q, v, a) (45,): states and the acceleration "control". Torques and the ground wrench
follow from the RNEA at every point (no forward dynamics). With h = T / N, the separated Hermite-Simpson
rule for qdot = v, vdot = a imposes on each interval (knots k, k+1, midpoint m):

    q_m = (q_k + q_k+1)/2 + h/8 (v_k - v_k+1),        v_m = (v_k + v_k+1)/2 + h/8 (a_k - a_k+1),
    q_k+1 - q_k = h/6 (v_k + 4 v_m + v_k+1),           v_k+1 - v_k = h/6 (a_k + 4 a_m + a_k+1).

The acceleration is moreover piecewise linear and continuous: a_m = (a_k + a_k+1)/2. With it the rule
is exact and the trajectory is a C2 cubic spline on the mesh (q cubic on each interval, v = qdot,
a = qddot exactly); the paper's 3-knot spline is the special case of 2 intervals, so for an even N
every spline trajectory is a feasible point of this transcription. Without it (the textbook separated
Hermite-Simpson, with a_m free) the optimiser exploits the freedom: with three free accelerations per
interval it cancels stance torques exactly at the collocation points while the torques between them
grow (seen here: tau'tau 20 at the points, 3000 between them near the landing; the verification on the
finer grid caught it).

One coordinate keeps its a_m free: the passive toe q0 in a toe phase. There it is no control: Gamma_0 = 0
at each point fixes it (the zero dynamics, paper eq. (6)), so the optimiser gains no torque freedom, and
the separated rule is then Hermite-Simpson's fourth-order collocation of the toe's equation of motion,
as the spline method's toe time law is (:mod:`gaitopt.transcription.toe_path`); v0 is the cubic Hermite
of (v0, a0) and a0 the quadratic through a_k, a_m, a_k+1 (the sampler's interpolants). Measured on gait
B's long toe rotation at 1 m/s (calibrated robot, from gait A's optimum, local refinements): the toe's
simulated drift met the bound of then (1e-5 rad) after 3 refinements in 56 s, against 5 refinements in 325 s with a0
piecewise linear. Path constraints are imposed at every point, the cost integrated by Simpson's
rule (exact for the cubic pieces' polynomial parts). Because each point's
variables are its own, the path constraints' derivatives are block diagonal: the NLP assembles the
Lagrangian Hessian from one per-point Hessian mapped over the mesh. In a flat-foot phase the toe
coordinate (rows 0, nq, 2 nq of z) is fixed to zero by bounds.

The mesh is data (:class:`~gaitopt.transcription.mesh.Mesh`): each phase has its own intervals, of any
lengths h_k = f_k T (uniform, graded at the phase ends, or refined where the verification failed);
every formula below holds with its interval's own h_k.
"""

from __future__ import annotations

from typing import Mapping

import casadi as ca
import numpy as np

from gaitopt.errors import InputError
from gaitopt.transcription.base import Boundary, PhaseSamples, Trajectory, simpson
from gaitopt.transcription.blocks import A_SCALE, DURATION_SCALE, Q_SCALE, V_SCALE
from gaitopt.transcription.mesh import MAX_GRADE, Mesh  # noqa: F401 (MAX_GRADE re-exported)
from gaitopt.transcription.methods import MethodSpec

A_MAX = 2000.0  # rad/s^2, a box on the accelerations for conditioning only (not meant to be active)


class HermiteSimpson:
    """Hermite-Simpson direct transcription. ``nodes``: intervals per phase (an int, or a mapping phase
    -> intervals); ``grade`` > 0 shortens the end intervals of each phase (lengths proportional to
    2^-grade, ..., 1/2, 1, 1, ...: :func:`~gaitopt.transcription.mesh.graded_fractions`), where the
    motion changes fastest after the impact or heel-off; ``mesh``: an explicit
    :class:`~gaitopt.transcription.mesh.Mesh` (then ``nodes`` and ``grade`` are ignored)."""

    name = "dt"

    def __init__(self, nodes: int | Mapping[str, int] = 30, grade: int = 0, mesh: Mesh | None = None):
        self._spec = MethodSpec("dt", dict(nodes) if isinstance(nodes, Mapping) else int(nodes), int(grade), mesh)
        self.nodes, self.grade, self.mesh = self._spec.intervals(), int(grade), mesh

    @property
    def spec(self) -> MethodSpec:
        return self._spec

    @property
    def N(self) -> int:
        """The fewest intervals of any phase (the single N of a uniform schedule)."""
        return self._spec.coarsest()

    def mesh_for(self, problem) -> Mesh:
        """The mesh of ``problem``'s phases (InputError if an explicit mesh names other phases)."""
        names = problem.phase_names()
        if self.mesh is not None:
            if self.mesh.names != names:
                raise InputError(f"mesh phases {self.mesh.names} are not the problem's {names}")
            return self.mesh
        if isinstance(self.nodes, dict) and set(self.nodes) != set(names):
            raise InputError(f"intervals given for phases {sorted(self.nodes)}, the problem has {list(names)}")
        return Mesh.uniform(names, self.nodes, self.grade)

    def exact_spec(self, problem) -> MethodSpec:
        """The spec with this problem's explicit mesh (what a re-solve needs to reproduce the points)."""
        return MethodSpec("dt", self._spec.nodes, self.grade, self.mesh_for(problem))

    def _h(self, T, fractions: np.ndarray, rows: int):
        """Interval lengths h_k (s) as a (rows, N) expression (a scalar T / N on a uniform mesh)."""
        N = len(fractions)
        if np.all(np.abs(fractions - 1.0 / N) <= 1e-15):
            return T / N
        return ca.repmat(T * ca.DM(fractions).T, rows, 1)

    # --- declaration --------------------------------------------------------------------------------
    def declare(self, problem, layout) -> None:
        lim, nq = problem.biped.limits, problem.biped.dims.nq
        mesh = self.mesh_for(problem)
        for ph in problem.phases:
            N = mesh.intervals(ph.name)
            qlo, qhi = lim.lower.copy(), lim.upper.copy()
            vmax, amax = lim.velocity.copy(), np.full(nq, A_MAX)
            if not ph.toe_free:
                qlo[0] = qhi[0] = vmax[0] = amax[0] = 0.0
            lo, hi = np.concatenate([qlo, -vmax, -amax]), np.concatenate([qhi, vmax, amax])
            lo = np.tile(lo[:, None], 2 * N + 1)
            if ph.toe_free and ph is not problem.phases[0]:
                lo[0, 0] = -np.inf  # heel-off: q0 = 0 by the junction (see heel_off_rows)
            scale = np.concatenate([np.full(nq, Q_SCALE), np.full(nq, V_SCALE), np.full(nq, A_SCALE)])
            layout.add(f"{ph.name}.z", (3 * nq, 2 * N + 1), lo, hi, 0.0, scale)
            layout.add(f"{ph.name}.T", (1, 1), ph.duration_bounds[0], ph.duration_bounds[1], 0.4, DURATION_SCALE)

    # --- symbolic views -----------------------------------------------------------------------------
    @staticmethod
    def _split(z, nq):
        return z[:nq, :], z[nq:2 * nq, :], z[2 * nq:, :]

    def samples(self, problem, var) -> list[PhaseSamples]:
        out, nq, mesh = [], problem.biped.dims.nq, self.mesh_for(problem)
        for ph in problem.phases:
            z = var[f"{ph.name}.z"]
            q, v, a = self._split(z, nq)
            s, w = simpson(mesh.intervals(ph.name), mesh.fractions(ph.name))
            out.append(PhaseSamples(ph.name, q, v, a, s, w, var[f"{ph.name}.T"], z_block=f"{ph.name}.z"))
        return out

    def between(self, problem, var, phase: str):
        """The interpolant at each interval's quarter points tau = 1/4, 3/4 (the sampler's: q the cubic
        Hermite of (q, v), v that of (v, a), a the quadratic through a_k, a_m, a_k+1): z (3 nq, 2 N), in
        time order, and their phase times s (2 N,). On the verification's 4x grid these are the samples
        that are not points."""
        nq, mesh = problem.biped.dims.nq, self.mesh_for(problem)
        f = mesh.fractions(phase)
        N = len(f)
        q, v, a = self._split(var[f"{phase}.z"], nq)
        h = self._h(var[f"{phase}.T"], f, nq)
        k, m, k1 = slice(0, 2 * N - 1, 2), slice(1, 2 * N, 2), slice(2, 2 * N + 1, 2)
        cols, s0 = [], mesh.knots(phase)
        for tau in (0.25, 0.75):
            l0, l1, l2 = 2 * (tau - 0.5) * (tau - 1), -4 * tau * (tau - 1), 2 * tau * (tau - 0.5)
            cols.append(ca.vertcat(_hermite(q[:, k], v[:, k], q[:, k1], v[:, k1], h, tau),
                                   _hermite(v[:, k], a[:, k], v[:, k1], a[:, k1], h, tau),
                                   l0 * a[:, k] + l1 * a[:, m] + l2 * a[:, k1]))
        order = np.arange(2 * N).reshape(2, N).T.ravel()  # interval-major: (k, 1/4), (k, 3/4), ...
        s = np.column_stack([s0[:-1] + 0.25 * np.diff(s0), s0[:-1] + 0.75 * np.diff(s0)]).ravel()
        return ca.horzcat(*cols)[:, order.tolist()], s

    def boundary(self, problem, var) -> Boundary:
        nq = problem.biped.dims.nq
        first, last = var[f"{problem.phases[0].name}.z"], var[f"{problem.phases[-1].name}.z"]
        return Boundary(first[:nq, 0], first[nq:2 * nq, 0], last[:nq, -1], last[nq:2 * nq, -1])

    def equalities(self, problem, var):
        eqs, nq, mesh = [], problem.biped.dims.nq, self.mesh_for(problem)
        for ph in problem.phases:
            f = mesh.fractions(ph.name)
            N = len(f)
            q, v, a = self._split(var[f"{ph.name}.z"], nq)
            if not ph.toe_free:  # the toe rows are fixed to zero: their defects would be 0 = 0
                q, v, a = q[1:, :], v[1:, :], a[1:, :]
            nr = q.shape[0]
            h = self._h(var[f"{ph.name}.T"], f, nr)
            k, m, k1 = slice(0, 2 * N - 1, 2), slice(1, 2 * N, 2), slice(2, 2 * N + 1, 2)
            iq = q[:, m] - (q[:, k] + q[:, k1]) / 2 - h / 8 * (v[:, k] - v[:, k1])
            iv = v[:, m] - (v[:, k] + v[:, k1]) / 2 - h / 8 * (a[:, k] - a[:, k1])
            # defects divided by h: rad/s and rad/s^2
            dq = (q[:, k1] - q[:, k]) / h - (v[:, k] + 4 * v[:, m] + v[:, k1]) / 6
            dv = (v[:, k1] - v[:, k]) / h - (a[:, k] + 4 * a[:, m] + a[:, k1]) / 6
            # piecewise-linear acceleration: a_m is the mean of its knots (see the module docstring),
            # except the passive toe's where it moves: its a_m is fixed by Gamma_0 = 0 (zero dynamics)
            la = 1 if ph.toe_free else 0
            ia = a[la:, m] - (a[la:, k] + a[la:, k1]) / 2
            eqs.append((f"{ph.name}.linear_acceleration", ca.vec(ia), np.full((nr - la) * N, 1.0)))
            eqs.append((f"{ph.name}.interpolation_q", ca.vec(iq), np.full(nr * N, 0.01)))
            eqs.append((f"{ph.name}.interpolation_v", ca.vec(iv), np.full(nr * N, 0.01)))
            eqs.append((f"{ph.name}.collocation_q", ca.vec(dq), np.full(nr * N, 1.0)))
            eqs.append((f"{ph.name}.collocation_v", ca.vec(dv), np.full(nr * N, 10.0)))
        for p0, p1 in zip(problem.phases[:-1], problem.phases[1:]):
            z0, z1 = var[f"{p0.name}.z"], var[f"{p1.name}.z"]
            eqs.append((f"junction_{p0.name}_{p1.name}", z1[:2 * nq, 0] - z0[:2 * nq, -1], np.full(2 * nq, 0.01)))
        return eqs

    def inequalities(self, problem, var):
        """Kinematic limits between the points, exactly: on each interval q is a cubic and v a quadratic,
        which stay inside the convex hull of their Bezier control points. Bounding the inner control
        points (q_k + h v_k/3, q_k+1 - h v_k+1/3 for q; v_k + h a_k/2 for v) as well as the knots
        guarantees the angle and speed limits for all t, not only at the points (in a toe phase the toe
        angle's range too: the stance heel stays above the ground between the points). In a toe phase the
        toe's v is the cubic Hermite of (v, a) at the knots (its a_m is free, see :meth:`equalities`):
        its inner control points are v_k + h a_k/3 and v_k+1 - h a_k+1/3.

        Heel-off: a toe phase after a flat one starts at q0 = 0 with rate 0 (the junction's equalities).
        The bound q0 >= 0 there, and the hull row q0 + h/3 v0 >= 0 of its first interval, are then
        identities an equality holds at exactly, which leaves Ipopt's barrier no interior (its duals
        grew to 1e12 in a first try); both are relaxed to -inf. The later hull rows and bounds hold the
        heel above the ground from there on."""
        lim, nq, mesh = problem.biped.limits, problem.biped.dims.nq, self.mesh_for(problem)
        out = []
        for ph in problem.phases:
            f = mesh.fractions(ph.name)
            N = len(f)
            q, v, a = self._split(var[f"{ph.name}.z"], nq)
            k, k1 = slice(0, 2 * N - 1, 2), slice(2, 2 * N + 1, 2)
            r = slice(0 if ph.toe_free else 1, nq)  # the toe angle too where it moves
            h = self._h(var[f"{ph.name}.T"], f, nq - r.start)
            lo, hi = np.tile(lim.lower[r, None], N), np.tile(lim.upper[r, None], N)
            lo_in = lo.copy()
            if ph.toe_free and ph is not problem.phases[0]:
                lo_in[0, 0] = -np.inf  # q0 + h/3 v0 = 0 at heel-off, identically (see heel_off_rows)
            out.append((f"{ph.name}.hull_q_in", ca.vec(q[r, k] + h / 3 * v[r, k]), lo_in.ravel("F"), hi.ravel("F"), 1.0))
            out.append((f"{ph.name}.hull_q_out", ca.vec(q[r, k1] - h / 3 * v[r, k1]), lo.ravel("F"), hi.ravel("F"), 1.0))
            if ph.toe_free:  # the toe's v is a cubic (its a_m free): its inner control points are bounded
                va = slice(1, nq)
                hv = self._h(var[f"{ph.name}.T"], f, 1)
                v0 = ca.vertcat(v[0, k] + hv / 3 * a[0, k], v[0, k1] - hv / 3 * a[0, k1])
                vm0 = np.full(2 * N, lim.velocity[0])
                out.append((f"{ph.name}.hull_v_toe", ca.vec(v0), -vm0, vm0, vm0))
            else:
                va = r
            hh = h if va == r else self._h(var[f"{ph.name}.T"], f, nq - va.start)
            vmv = np.tile(lim.velocity[va, None], N)
            out.append((f"{ph.name}.hull_v", ca.vec(v[va, k] + hh / 2 * a[va, k]), -vmv.ravel("F"), vmv.ravel("F"),
                        vmv.ravel("F")))
        return out

    # --- numeric ------------------------------------------------------------------------------------
    def trajectory(self, problem, values) -> Trajectory:
        pieces, durations, knots_t, t0 = [], {}, [], 0.0
        nq, mesh = problem.biped.dims.nq, self.mesh_for(problem)
        for ph in problem.phases:
            N = mesh.intervals(ph.name)
            T = float(values[f"{ph.name}.T"].ravel()[0])
            z = values[f"{ph.name}.z"]
            q, v, a = z[:nq, ::2], z[nq:2 * nq, ::2], z[2 * nq:, ::2]
            am = z[2 * nq:, 1::2]
            knots = mesh.knots(ph.name)
            pieces.append((t0, T, N, q, v, a, am, T * knots))
            durations[ph.name] = T
            knots_t.append(t0 + T * knots)
            t0 += T

        edges = np.cumsum([p[1] for p in pieces])

        def sampler(t):
            out = np.zeros((3, len(t), nq))
            for i, ti in enumerate(t):
                j = min(int(np.searchsorted(edges, ti - 1e-12)), len(pieces) - 1)
                t0_, T_, N_, q, v, a, am, tk = pieces[j]
                k = int(np.clip(np.searchsorted(tk, ti - t0_, side="right") - 1, 0, N_ - 1))
                h = tk[k + 1] - tk[k]
                tau = np.clip((ti - t0_ - tk[k]) / h, 0.0, 1.0)
                out[0, i] = _hermite(q[:, k], v[:, k], q[:, k + 1], v[:, k + 1], h, tau)
                out[1, i] = _hermite(v[:, k], a[:, k], v[:, k + 1], a[:, k + 1], h, tau)
                l0, l1, l2 = 2 * (tau - 0.5) * (tau - 1), -4 * tau * (tau - 1), 2 * tau * (tau - 0.5)
                out[2, i] = l0 * a[:, k] + l1 * am[:, k] + l2 * a[:, k + 1]
            return out[0], out[1], out[2]

        return Trajectory(durations, sampler, np.concatenate(knots_t))

    def guess_from(self, problem, layout, trajectory: Trajectory, values: dict) -> None:
        t0, mesh = 0.0, self.mesh_for(problem)
        for ph in problem.phases:
            T = trajectory.durations[ph.name]
            s = simpson(mesh.intervals(ph.name), mesh.fractions(ph.name))[0]
            q, v, a = trajectory.sample(t0 + T * s)
            layout.set_initial(f"{ph.name}.z", np.hstack([q, v, a]).T)
            layout.set_initial(f"{ph.name}.T", T)
            t0 += T


def _hermite(p0, m0, p1, m1, h, tau):
    """Cubic Hermite interpolation on an interval of length h at normalised time tau."""
    t2, t3 = tau * tau, tau * tau * tau
    return ((2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + tau) * h * m0 + (-2 * t3 + 3 * t2) * p1
            + (t3 - t2) * h * m1)
