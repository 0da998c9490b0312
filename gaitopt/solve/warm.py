"""Warm starts: an earlier optimum as the starting point of another solve, possibly at another speed,
mesh or gait.

A :class:`WarmStart` is what a pipeline step reads from its predecessor, an
:class:`~gaitopt.solve.outcome.Outcome` being the other kind:

* ``trajectory``: a :class:`~gaitopt.transcription.base.Trajectory` that can be sampled at any time;
* ``values``: the NLP blocks every transcription shares (:func:`~gaitopt.transcription.nlp.carry_over`):
  the impact's V+ (nq + 5, 1: m/s, rad/s) and impulse (6, 1: N.s, N.m.s), the cost integrals;
* ``stages``: the history that produced it (empty for a result file).

From a result file (:meth:`gaitopt.result.file.ResultFile.warm_start`) the sampler interpolates the
stored fine-grid samples t_i, q_i, v_i, a_i (s, rad, rad/s, rad/s^2) -- on [t_i, t_i+1] with
h = t_i+1 - t_i and tau = (t - t_i) / h, q is the cubic Hermite interpolant of (q_i, v_i, q_i+1, v_i+1),
v that of (v_i, a_i, v_i+1, a_i+1), a linear; so q, v, a are continuous, and exact for the cubic pieces
of a dt optimum sampled at its own knots -- and V+ and the impulse are recomputed by the impact map (12)
from the stored pre-impact state (q(T), v-).

``duals`` (:class:`Duals`, optional): the multipliers of the NLP that produced the optimum, with that
NLP's identity (the problem's structure and the method's exact spec, mesh included). A stage whose NLP
is the same one (another speed: only the parameter p changes) starts from them too
(:func:`gaitopt.solve.stage.solve_stage`, ``ipopt.warm_start_init_point``); any other stage ignores them.

:func:`retimed` relabels the phases of a guess (the same motion in time, other phase durations), so
that a gait with a toe phase can start from a flat-foot optimum and back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gaitopt.errors import InputError
from gaitopt.transcription.base import Trajectory
from gaitopt.transcription.blocks import IMPULSE, V_PLUS, carry_over


@dataclass(frozen=True, eq=False)
class Duals:
    """The multipliers of an optimum (CasADi's: ``lam_g`` (ng,), ``lam_x`` (nx,), of the scaled NLP) and the
    NLP they belong to: ``structure`` (:meth:`~gaitopt.problem.gait.GaitProblem.structure`), ``spec``
    (the method's exact :class:`~gaitopt.transcription.methods.MethodSpec`), ``elastic`` (whether the NLP
    had the elastic terms' slacks)."""

    structure: tuple
    spec: object
    elastic: bool
    lam_g: np.ndarray
    lam_x: np.ndarray

    def fits(self, problem, spec, elastic: bool) -> bool:
        """Whether these are multipliers of the NLP of ``problem`` by ``spec`` (``elastic`` mode)."""
        return self.structure == problem.structure() and self.spec == spec and self.elastic == bool(elastic)


@dataclass
class WarmStart:
    """An earlier optimum to start from (see the module docstring). ``label``, ``speed`` (m/s),
    ``cost`` (N^2.m.s) and ``source`` (a file path, or "outcome") say where it came from."""

    trajectory: Trajectory
    values: dict
    stages: list = field(default_factory=list)
    label: str = ""
    speed: float = math.nan
    cost: float = math.nan
    source: str = ""
    duals: Duals | None = field(default=None, repr=False)

    @property
    def phases(self) -> tuple[str, ...]:
        return tuple(self.trajectory.durations)


@dataclass(frozen=True, eq=False)
class HermiteSampler:
    """Sampler (times (n,) -> q, v, a, each (n, nq)) interpolating samples at increasing times ``t`` (m,)
    with q, v, a (m, nq); see :func:`hermite_sampler`. Plain arrays, so that a warm start read from a
    file travels to a worker process (:mod:`gaitopt.solve.parallel`)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def __call__(self, ts):
        t, q, v, a = self.t, self.q, self.v, self.a
        ts = np.clip(np.asarray(ts, dtype=float).ravel(), t[0], t[-1])
        k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, len(t) - 2)
        h = (t[k + 1] - t[k])[:, None]
        s = ((ts - t[k]) / h[:, 0])[:, None]
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        qs = h00 * q[k] + h10 * h * v[k] + h01 * q[k + 1] + h11 * h * v[k + 1]
        vs = h00 * v[k] + h10 * h * a[k] + h01 * v[k + 1] + h11 * h * a[k + 1]
        as_ = (1 - s) * a[k] + s * a[k + 1]
        return qs, vs, as_


def hermite_sampler(t, q, v, a) -> HermiteSampler:
    """Sampler (times (n,) -> q, v, a, each (n, nq)) interpolating samples at increasing times ``t``
    (m,), duplicates allowed (a phase junction stored twice: the later sample is used from that time
    on); outside [t_0, t_m-1] the end samples' interpolants are extrapolated no further than the ends."""
    t = np.asarray(t, dtype=float).ravel()
    q, v, a = (np.asarray(x, dtype=float).reshape(len(t), -1) for x in (q, v, a))
    keep = np.concatenate([np.diff(t) > 1e-12, [True]])  # of equal times keep the last
    t, q, v, a = t[keep], q[keep], v[keep], a[keep]
    if len(t) < 2:
        raise InputError("a warm start needs at least two trajectory samples")
    return HermiteSampler(t, q, v, a)


def travels(guess) -> bool:
    """A warm start that can be sent to a worker process as it is: one read from a file (its sampler a
    :class:`HermiteSampler`, possibly retimed); an Outcome's own interpolant is a closure and does not."""
    return isinstance(guess, WarmStart) and isinstance(guess.trajectory.sampler, HermiteSampler)


def impact_values(dyn, q_end, v_minus) -> dict:
    """V+ (nq + 5, 1) and the impulse (6, 1) of the impact map at (q(T), v-), as NLP blocks."""
    Vp, imp = dyn.impact(np.asarray(q_end, dtype=float), np.asarray(v_minus, dtype=float))
    return {V_PLUS: np.array(Vp, dtype=float).reshape(-1, 1), IMPULSE: np.array(imp, dtype=float).reshape(-1, 1)}


def from_outcome(outcome) -> WarmStart:
    """A :class:`WarmStart` from an :class:`~gaitopt.solve.outcome.Outcome` (its own interpolant, values
    and history)."""
    prob, st = outcome.problem, outcome.final
    r = st.result
    duals = None
    if r.lam_x is not None:
        duals = Duals(prob.structure(), st.method, bool(st.elastic), np.asarray(r.lam_g, dtype=float).copy(),
                      np.asarray(r.lam_x, dtype=float).copy())
    return WarmStart(outcome.trajectory, carry_over(outcome.values), list(outcome.stages), prob.label, prob.speed,
                     float(outcome.report.cost), "outcome", duals)


def retimed(guess, phases: dict[str, float]) -> WarmStart:
    """The same motion in time with other phases: ``phases`` maps each new phase name to its share of
    the step (shares summing to 1), e.g. ``{"flat": 0.7, "toe": 0.3}`` to start a gait with a toe phase
    from a flat-foot optimum (the toe joint then starts at 0 and the optimiser opens it), or
    ``{"flat": 1.0}`` for the converse (the toe angle is clipped to its flat-foot bound 0). ``guess``:
    a WarmStart or an Outcome."""
    shares = np.array(list(phases.values()), dtype=float)
    if not (np.all(shares > 0) and abs(shares.sum() - 1.0) < 1e-9):
        raise InputError(f"phase shares must be > 0 and sum to 1, got {phases}")
    g = guess if isinstance(guess, WarmStart) else from_outcome(guess)
    T = g.trajectory.T
    traj = Trajectory({k: float(s * T) for k, s in phases.items()}, g.trajectory.sampler, g.trajectory.knot_times)
    return WarmStart(traj, dict(g.values), list(g.stages), g.label, g.speed, g.cost, g.source)


__all__ = ["WarmStart", "Duals", "HermiteSampler", "from_outcome", "retimed", "hermite_sampler", "impact_values",
           "travels"]
