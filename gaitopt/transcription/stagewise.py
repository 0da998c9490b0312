"""Gait A's dt NLP in the stage-wise order of an optimal control problem, for Fatrop (issue 16, lever 3).

The dt transcription (:mod:`gaitopt.transcription.hermite_simpson`) makes each interval's trajectory a
cubic with a linear acceleration, so each knot's state follows from the previous knot's explicitly:
with x_k = (q_k, v_k, a_k) and the "control" u_k = a_k+1, h = T / N,

    q_k+1 = q_k + h v_k + h^2 (2 a_k + u_k) / 6,    v_k+1 = v_k + h (a_k + u_k) / 2,    a_k+1 = u_k,

which is the separated Hermite-Simpson rule with a_m = (a_k + a_k+1) / 2 (the two are the same NLP:
the midpoint q_m = (q_k + q_k+1)/2 + h/8 (v_k - v_k+1), v_m = (v_k + v_k+1)/2 + h/8 (a_k - u_k) is a
function of stage k alone). A structure-exploiting solver needs every constraint and cost term to live
in one stage, so what couples the stages is carried as states: the step duration T (copied stage to
stage) and the step's first state (q_0, v_0), which the periodicity and the impact rows at the last
knot compare with its end. The impact's V+ and impulse are the last stage's controls. The stages:

    stage k < N:  x_k = (q, v, a, T, q_0, v_0) without the toe rows (fixed in a flat phase: 71 values),
                  u_k = a_k+1 (14); rows: x_k+1 - f(x_k, u_k) = 0 (the gap), then the path terms at
                  knot k and at the midpoint, the hull rows of the interval (the limits between the
                  points, as dt's), and in stage 0 the copies q_0, v_0 equal to the state;
    stage N:      x_N, u_N = (V+, impulse); rows: the path terms at knot N and the event terms.

The cost is Simpson's rule, each stage carrying its knot's and midpoint's share. Every row and bound is
dt's (the per-point Function :func:`~gaitopt.transcription.nlp.node_function`, the same scales), so on
the same uniform mesh the optimum is dt's: :meth:`StagewiseNLP.dt_values` maps it to dt's layout,
where the fine-grid verification and the result files take over. Only a single flat phase (gait A)
is written here; gait B's toe phase would add its a_m of the toe as a control and a second phase's
stages.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from gaitopt.problem.terms import EventContext, bounds_vector
from gaitopt.transcription.blocks import (
    A_SCALE, DURATION_SCALE, IMPULSE, IMPULSE_SCALE, Q_SCALE, V_PLUS, V_PLUS_BOUND, V_PLUS_SCALE, V_SCALE,
)
from gaitopt.transcription.hermite_simpson import A_MAX
from gaitopt.transcription.nlp import J_REF, node_function

#: Fatrop's settings: the LU factorisation's pivot tolerance of its equality-constraint elimination
#: raised from its default; with the default, the impact's and the periodicity's rows together stalled
#: its first iterations (on N = 4, from the middle of the bounds)
FATROP_OPTIONS = {"fatrop.linsol_lu_fact_tol": 1e-3}


@dataclass
class StagewiseNLP:
    """The stage-wise NLP of a one-phase gait on N uniform intervals: ``nlp`` (x, p, f, g) with x in
    stage order, its bounds, and Fatrop's structure (``nx``, ``nu``, ``ng``, each of length N + 1)."""

    problem: object
    N: int
    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    nx: list
    nu: list
    ng: list
    scale: np.ndarray  #: physical = scaled * scale, per entry of x
    build_time: float
    #: the step's duration and first state held fixed (:func:`build`'s ``start``), or None
    start: dict | None = None

    @property
    def dims(self) -> tuple[int, int]:
        """(n, m): the reduced coordinates' count (the toe's removed) and the impact's unknowns."""
        nq = self.problem.biped.dims.nq
        return nq - 1, self.problem.biped.dims.nv_float + 6

    def _offsets(self):
        off, out = 0, []
        for k in range(self.N + 1):
            out.append(off)
            off += self.nx[k] + self.nu[k]
        return out

    def gaps(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per stage k < N: (the rows of g that are its gap x_k+1 - f(x_k, u_k), the entries of x that
        are x_k+1), in the same order (the gap's coefficient on x_k+1 is the identity)."""
        out, row, offs = [], 0, self._offsets()
        for k in range(self.N):
            out.append((row + np.arange(self.nx[k + 1]), offs[k + 1] + np.arange(self.nx[k + 1])))
            row += self.nx[k + 1] + self.ng[k]
        return out

    def pack(self, values: dict) -> np.ndarray:
        """dt's layout values (``"<phase>.z"`` (3 nq, 2 N + 1), ``"<phase>.T"``, V+, impulse) -> scaled x."""
        n, _ = self.dims
        ph = self.problem.phases[0].name
        z, T = np.asarray(values[f"{ph}.z"]), float(np.ravel(values[f"{ph}.T"])[0])
        nq = n + 1
        q, v, a = z[1:nq, ::2], z[nq + 1:2 * nq, ::2], z[2 * nq + 1:, ::2]
        x = []
        for k in range(self.N + 1):
            x += [q[:, k], v[:, k], a[:, k]] + ([] if self.start else [[T], q[:, 0], v[:, 0]])
            x += [a[:, k + 1]] if k < self.N else [np.ravel(values[V_PLUS]), np.ravel(values[IMPULSE])]
        return np.concatenate(x) / self.scale

    def dt_values(self, xs) -> dict:
        """Scaled x -> dt's layout values on the same mesh (midpoints by the interpolation rule)."""
        x = np.asarray(xs, dtype=float).ravel() * self.scale
        n, _ = self.dims
        nq, N, ph = n + 1, self.N, self.problem.phases[0].name
        offs = self._offsets()
        Q, V, A = (np.zeros((nq, N + 1)) for _ in range(3))
        for k, o in enumerate(offs):
            Q[1:, k], V[1:, k], A[1:, k] = x[o:o + n], x[o + n:o + 2 * n], x[o + 2 * n:o + 3 * n]
        T = float(self.start["T"]) if self.start else float(x[offs[0] + 3 * n])
        h = T / N
        z = np.zeros((3 * nq, 2 * N + 1))
        z[:nq, ::2], z[nq:2 * nq, ::2], z[2 * nq:, ::2] = Q, V, A
        z[:nq, 1::2] = (Q[:, :-1] + Q[:, 1:]) / 2 + h / 8 * (V[:, :-1] - V[:, 1:])
        z[nq:2 * nq, 1::2] = (V[:, :-1] + V[:, 1:]) / 2 + h / 8 * (A[:, :-1] - A[:, 1:])
        z[2 * nq:, 1::2] = (A[:, :-1] + A[:, 1:]) / 2
        o = offs[N] + self.nx[N]
        nvp = self.problem.biped.dims.nv_float
        return {f"{ph}.z": z, f"{ph}.T": np.array([[T]]), V_PLUS: x[o:o + nvp].reshape(-1, 1),
                IMPULSE: x[o + nvp:o + nvp + 6].reshape(-1, 1)}

    def solver(self, name: str = "ipopt", options: dict | None = None) -> ca.Function:
        """Ipopt (MUMPS) or Fatrop on this NLP (Fatrop given the structure by hand)."""
        opts = {"print_time": False, "record_time": True}
        if name == "fatrop":
            opts.update({"structure_detection": "manual", "N": self.N, "nx": self.nx, "nu": self.nu,
                         "ng": self.ng, "fatrop.print_level": 0, **FATROP_OPTIONS})
        else:
            opts.update({"ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.linear_solver": "mumps"})
        opts.update(options or {})
        return ca.nlpsol(f"stagewise_{name}", name, self.nlp, opts)


def _hull_rows(problem, q, v, a, q1, v1, h):
    """dt's limits between the points (:meth:`HermiteSimpson.inequalities`, flat phase): the inner Bezier
    control points of q (cubic) and v (quadratic) inside the joint angle and speed limits."""
    lim = problem.biped.limits
    lo, hi, vm = lim.lower[1:], lim.upper[1:], lim.velocity[1:]
    e = ca.vertcat(q + h / 3 * v, q1 - h / 3 * v1, (v + h / 2 * a) / ca.DM(vm))
    return e, np.concatenate([lo, lo, -np.ones_like(vm)]), np.concatenate([hi, hi, np.ones_like(vm)])


def _depends(rows: ca.MX, w: ca.MX, p: ca.MX) -> np.ndarray:
    """Which rows depend on a variable. The others are identities of the reduced coordinates (e.g. the
    toe's rows of the periodicity, 0 = 0 in a flat phase): a zero row of the constraint Jacobian, which
    Fatrop's Riccati recursion cannot regularise (it stalled in its first iterations)."""
    sp = ca.Function("rows", [w, p], [rows]).sparsity_jac(0, 0)
    return np.diff(np.asarray(sp.T.colind())) > 0


def build(problem, N: int, start: dict | None = None) -> StagewiseNLP:
    """The stage-wise NLP of ``problem`` (one flat phase, its event terms hard) on N uniform intervals.
    ``start``: {"T": s, "q": (nq,), "v": (nq,)} holds the duration and the step's first state fixed
    (numbers instead of the carried states: x_k = (q, v, a), 42 values; a diagnostic, not gait A's
    problem: the periodicity then compares the end with that given start)."""
    t0 = time.perf_counter()
    if len(problem.phases) != 1 or problem.phases[0].toe_free:
        raise ValueError("the stage-wise transcription covers one flat-foot phase (gait A) only")
    if len(problem.rates.names()):
        raise ValueError("the stage-wise transcription has no rate terms")
    ph, biped, nq = problem.phases[0], problem.biped, problem.biped.dims.nq
    n, nvp = nq - 1, biped.dims.nv_float
    lim = biped.limits
    F, _, blocks, lbp, ubp, _ = node_function(problem, ph.name)
    pvec = ca.MX.sym("p", 2)  # (speed m/s, unused): the parameter vector of dt's NLP
    speed = pvec[0]
    s_knot, w_knot = np.arange(N + 1) / N, np.r_[1, np.full(N - 1, 2), 1] / (6 * N)
    s_mid, w_mid = (np.arange(N) + 0.5) / N, np.full(N, 4 / (6 * N))
    sig = lambda s: float(problem.step_fraction(0, s))  # noqa: E731
    weights = ca.DM([t.weight for t in problem.costs])

    xsc = np.r_[np.full(n, Q_SCALE), np.full(n, V_SCALE), np.full(n, A_SCALE)]
    if start is None:
        xsc = np.r_[xsc, DURATION_SCALE, np.full(n, Q_SCALE), np.full(n, V_SCALE)]
    usc, usc_last = np.full(n, A_SCALE), np.r_[np.full(nvp, V_PLUS_SCALE), np.full(6, IMPULSE_SCALE)]
    xlo = np.r_[lim.lower[1:], -lim.velocity[1:], np.full(n, -A_MAX), ph.duration_bounds[0], lim.lower[1:],
                -lim.velocity[1:]]
    xhi = np.r_[lim.upper[1:], lim.velocity[1:], np.full(n, A_MAX), ph.duration_bounds[1], lim.upper[1:],
                lim.velocity[1:]]
    if start is not None:
        xlo, xhi = xlo[:3 * n], xhi[:3 * n]
    mg = biped.mass * biped.gravity
    ulo_last = np.r_[np.full(nvp, -V_PLUS_BOUND), np.full(6, -mg)]  # as dt's (nlp._declare_common)

    def full(part):
        return ca.vertcat(0, part)

    def point_masks(k_is_first: bool, k_is_last: bool) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = lbp.copy(), ubp.copy()
        for _, off, size, interior, at_start in blocks:
            if (interior and (k_is_first or k_is_last)) or (not at_start and k_is_first):
                lo[off:off + size], hi[off:off + size] = -np.inf, np.inf
        return lo, hi

    X = [ca.MX.sym(f"x{k}", len(xsc)) for k in range(N + 1)]
    U = [ca.MX.sym(f"u{k}", n) for k in range(N)] + [ca.MX.sym("u_last", nvp + 6)]
    w = ca.vertcat(*[ca.vertcat(X[k], U[k]) for k in range(N + 1)])
    g, lbg, ubg, ng, J = [], [], [], [], 0
    for k in range(N + 1):
        xk = X[k] * ca.DM(xsc)
        q, v, a = xk[:n], xk[n:2 * n], xk[2 * n:3 * n]
        if start is None:
            T, qs, vs = xk[3 * n], xk[3 * n + 1:4 * n + 1], xk[4 * n + 1:]
        else:
            T, qs, vs = float(start["T"]), ca.DM(np.ravel(start["q"])[1:]), ca.DM(np.ravel(start["v"])[1:])
        Gk, Lk, _ = F(ca.vertcat(full(q), full(v), full(a)), s_knot[k], sig(s_knot[k]))
        J += ca.dot(weights, Lk) * w_knot[k] / speed
        rows, lo, hi = [], [], []
        if k < N:
            u = U[k] * ca.DM(usc)
            h = T / N
            q1 = q + h * v + h ** 2 * (2 * a + u) / 6
            v1 = v + h * (a + u) / 2
            f = ca.vertcat(q1, v1, u, *([] if start else [T, qs, vs])) / ca.DM(xsc)
            g.append(X[k + 1] - f)
            lbg.append(np.zeros(len(xsc)))
            ubg.append(np.zeros(len(xsc)))
            qm = (q + q1) / 2 + h / 8 * (v - v1)
            vm = (v + v1) / 2 + h / 8 * (a - u)
            Gm, Lm, _ = F(ca.vertcat(full(qm), full(vm), full((a + u) / 2)), s_mid[k], sig(s_mid[k]))
            J += ca.dot(weights, Lm) * w_mid[k] / speed
            ml, mh = point_masks(k == 0, False)
            hull, hl, hh = _hull_rows(problem, q, v, a, q1, v1, h)
            rows += [Gk, Gm, hull]
            lo += [ml, lbp, hl]
            hi += [mh, ubp, hh]
            if k == 0:
                rows.append(ca.vertcat(qs - q, vs - v))
                lo.append(np.zeros(2 * n))
                hi.append(np.zeros(2 * n))
        else:
            ml, mh = point_masks(False, True)
            rows.append(Gk)
            lo.append(ml)
            hi.append(mh)
            ul = U[N] * ca.DM(usc_last)
            ectx = EventContext(problem.dyn, full(q), full(v), ul[:nvp], ul[nvp:], full(qs), full(vs), T, speed)
            for term in problem.events:
                e = ca.vec(term.fn(ectx))
                elo, ehi, sc = bounds_vector(term, e.numel())
                rows.append(e / ca.DM(sc))
                lo.append(np.asarray(elo) / sc)
                hi.append(np.asarray(ehi) / sc)
        lo = np.concatenate([np.broadcast_to(x, (np.size(x),)) for x in lo])
        hi = np.concatenate([np.broadcast_to(x, (np.size(x),)) for x in hi])
        r = ca.vertcat(*rows)
        keep = np.flatnonzero(~(np.isinf(lo) & np.isinf(hi)) & _depends(r, w, pvec))
        r = r[keep.tolist()]
        g.append(r)
        lbg.append(lo[keep])
        ubg.append(hi[keep])
        ng.append(r.numel())
    scale = np.concatenate([np.r_[xsc, usc] for _ in range(N)] + [np.r_[xsc, usc_last]])
    lbx = np.concatenate([np.r_[xlo, np.full(n, -A_MAX)] for _ in range(N)] + [np.r_[xlo, ulo_last]]) / scale
    ubx = np.concatenate([np.r_[xhi, np.full(n, A_MAX)] for _ in range(N)] + [np.r_[xhi, -ulo_last]]) / scale
    nlp = {"x": w, "p": pvec, "f": J / J_REF, "g": ca.vertcat(*g)}
    return StagewiseNLP(problem, N, nlp, lbx, ubx, np.concatenate(lbg), np.concatenate(ubg), [len(xsc)] * (N + 1),
                        [n] * N + [nvp + 6], ng, scale, time.perf_counter() - t0, start)


__all__ = ["StagewiseNLP", "build"]
