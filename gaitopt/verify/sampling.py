"""The verification's fine grid: samples of a trajectory and their inverse dynamics by Pinocchio.

``fine_grid`` splits every mesh interval of each phase into ``factor`` parts; :func:`sample` evaluates the
trajectory's own interpolant there and runs ``pin.rnea`` at every sample, so that every check of
:mod:`gaitopt.verify.path` and :mod:`gaitopt.verify.events` reads the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

#: how far (in units of the step duration T) a phase's first and last samples are moved inside the
#: phase, so that a trajectory's sampler (which cannot be told the phase) returns the accelerations of
#: the right phase at a junction, where they may jump. Positions and velocities are continuous there.
JUNCTION_NUDGE = 1e-9


def fine_grid(trajectory, factor: int = 4) -> list[tuple[str, float, float, np.ndarray]]:
    """Per phase ``(name, t0, duration, t)``: every mesh interval of the phase (between consecutive
    distinct ``trajectory.knot_times``; the whole phase if it has none inside) split into ``factor``
    equal parts, both ends included: ``factor * n + 1`` times for n intervals, so that every interval,
    however short (a graded or locally refined mesh), has ``factor - 1`` checks inside."""
    if int(factor) != factor or factor < 1:
        raise ValueError(f"factor must be an integer >= 1, got {factor!r}")
    factor = int(factor)
    names = list(trajectory.durations)
    durs = np.array([float(trajectory.durations[n]) for n in names])
    edges = np.concatenate([[0.0], np.cumsum(durs)])
    T = float(edges[-1])
    eps = 1e-9 * max(T, 1.0)
    knots = np.sort(np.asarray(trajectory.knot_times, dtype=float).ravel())
    out = []
    for i, name in enumerate(names):
        t0, t1 = float(edges[i]), float(edges[i + 1])
        inside = knots[(knots > t0 + eps) & (knots < t1 - eps)]
        k = np.concatenate([[t0], inside, [t1]])
        k = k[np.concatenate([[True], np.diff(k) > eps])]
        k[-1] = t1
        parts = [np.linspace(a, b, factor + 1)[:-1] for a, b in zip(k[:-1], k[1:])]
        out.append((name, t0, t1 - t0, np.concatenate(parts + [[t1]])))
    return out


def integrate(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """int y dt over increasing t: composite Simpson on each run of equally spaced samples (3/8 rule on
    the last 3 intervals of a run with an odd number of intervals; trapezoid for a run of one interval).
    A uniform grid is one run; the fine grid of a graded or refined mesh is one run per group of equal
    mesh intervals. y: (n,) or (n, m)."""
    y, t = np.asarray(y, dtype=float), np.asarray(t, dtype=float)
    n = len(t) - 1
    if n < 1:
        return np.zeros(y.shape[1:])
    h = np.diff(t)
    total = np.zeros(y.shape[1:])
    a = 0
    while a < n:  # [a, b): a run of intervals of equal length
        b = a + 1
        while b < n and abs(h[b] - h[a]) <= 1e-9 * max(abs(h[a]), 1e-300):
            b += 1
        total = total + _simpson_run(y[a:b + 1], float(t[b] - t[a]) / (b - a))
        a = b
    return total


def _simpson_run(y: np.ndarray, h: float) -> np.ndarray:
    n = len(y) - 1
    if n == 1:
        return h * (y[0] + y[1]) / 2
    total = np.zeros(y.shape[1:])
    m = n if n % 2 == 0 else n - 3
    if m > 0:
        total = total + h / 3 * (y[0] + 4 * y[1:m:2].sum(axis=0) + 2 * y[2:m - 1:2].sum(axis=0) + y[m])
    if m != n:
        total = total + 3 * h / 8 * (y[m] + 3 * y[m + 1] + 3 * y[m + 2] + y[m + 3])
    return total


@dataclass
class Samples:
    """The fine grid's samples (N of them; a phase junction appears twice).

    t (N,) s; phase (N,) names; s_phase (N,) phase time in [0, 1]; sigma (N,) the step fraction
    (:meth:`~gaitopt.problem.gait.GaitProblem.step_fraction`); q, v, a (N, nq); tau (N, nq) N.m and
    wrench (N, 6) by ``pin.rnea`` (ground on the stance foot, world axes, about O_s); zmp (N, 2) m
    (NaN where |f_z| < 1e-9 m g); segments: per phase (name, slice of the samples, its times).
    """

    t: np.ndarray
    phase: list[str]
    s_phase: np.ndarray
    sigma: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    wrench: np.ndarray
    zmp: np.ndarray
    segments: list
    T: float

    @property
    def fz(self) -> np.ndarray:
        return self.wrench[:, 2]

    def integral(self, y: np.ndarray, phases=None) -> float:
        """int y dt over the step (or the phases named), phase by phase."""
        return float(sum(integrate(y[sl], tt) for name, sl, tt in self.segments
                         if phases is None or name in phases))


def sample(problem, trajectory, factor: int = 4) -> Samples:
    """Sample ``trajectory`` on its fine grid and compute torques and ground wrench with Pinocchio."""
    biped = problem.biped
    grid = fine_grid(trajectory, factor)
    T = float(sum(d for _, _, d, _ in grid))
    nudge = JUNCTION_NUDGE * T
    index = {name: i for i, name in enumerate(problem.phase_names())}
    ts, phase, s_ph, sig, qs, vs, as_, segments = [], [], [], [], [], [], [], []
    for i, (name, t0, d, t) in enumerate(grid):
        tt = t.copy()
        if i > 0:
            tt[0] += nudge
        if i < len(grid) - 1:
            tt[-1] -= nudge
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in trajectory.sample(tt))
        start = sum(len(x) for x in ts)
        segments.append((name, slice(start, start + len(t)), t))
        s = (t - t0) / d if d > 0 else np.zeros_like(t)
        ts.append(t), qs.append(q), vs.append(v), as_.append(a), s_ph.append(s)
        sig.append(problem.step_fraction(index[name], s))
        phase += [name] * len(t)
    q, v, a = np.vstack(qs), np.vstack(vs), np.vstack(as_)
    N = len(q)
    data = biped.chain.createData()
    tau, wrench = np.zeros((N, biped.dims.nq)), np.zeros((N, 6))
    for k in range(N):
        tau[k] = pin.rnea(biped.chain, data, q[k], v[k], a[k])
        wrench[k] = data.liMi[1].act(data.f[1]).vector  # joint 1 hangs from the world at O_s
    fz = wrench[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = np.abs(fz) > 1e-9 * biped.mass * biped.gravity
        zmp = np.where(ok[:, None], np.column_stack([-wrench[:, 4], wrench[:, 3]]) / fz[:, None], np.nan)
    return Samples(np.concatenate(ts), phase, np.concatenate(s_ph), np.concatenate(sig), q, v, a, tau, wrench,
                   zmp, segments, T)


class Kinematics:
    """Pinocchio frame placements and velocities of the chain at given states."""

    def __init__(self, biped):
        self.biped = biped
        self.data = biped.chain.createData()

    def placement(self, frame: str, q) -> tuple[np.ndarray, np.ndarray]:
        pin.framesForwardKinematics(self.biped.chain, self.data, q)
        M = self.data.oMf[self.biped.frame_id(frame)]
        return M.translation.copy(), M.rotation.copy()

    def placements(self, frames, q) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(position (3,), rotation (3, 3)) of each of ``frames`` at q, from one forward kinematics."""
        pin.framesForwardKinematics(self.biped.chain, self.data, q)
        out = {}
        for f in frames:
            M = self.data.oMf[self.biped.frame_id(f)]
            out[f] = (M.translation.copy(), M.rotation.copy())
        return out

    def heights(self, frames, Q) -> np.ndarray:
        """World z of ``frames`` at each configuration of Q (n, nq) -> (n, len(frames))."""
        ids = [self.biped.frame_id(f) for f in frames]
        out = np.zeros((len(Q), len(ids)))
        for k, qk in enumerate(Q):
            pin.framesForwardKinematics(self.biped.chain, self.data, qk)
            out[k] = [self.data.oMf[i].translation[2] for i in ids]
        return out

    def twist(self, frame: str, q, v) -> np.ndarray:
        """(linear, angular) velocity (6,) of a frame, world axes (LOCAL_WORLD_ALIGNED)."""
        pin.forwardKinematics(self.biped.chain, self.data, q, v)
        pin.updateFramePlacements(self.biped.chain, self.data)
        return pin.getFrameVelocity(self.biped.chain, self.data, self.biped.frame_id(frame),
                                    pin.LOCAL_WORLD_ALIGNED).vector.copy()
