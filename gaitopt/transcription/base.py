"""The contract between a gait problem and a transcription method.

A method declares its decision variables in a :class:`~gaitopt.transcription.layout.Layout` and, given
their symbols, returns :class:`PhaseSamples` (the states at which path constraints and the cost are
evaluated), the boundary states of the step, and its own equality constraints (collocation defects,
phase junctions). Shapes, with n the number of evaluation points of a phase:

* ``Q, V, A``: (nq, n) chain coordinates, velocities, accelerations (rad, rad/s, rad/s^2);
* ``s``: (n,) normalised phase time in [0, 1]; ``weights``: (n,) quadrature weights summing to 1, so that
  int_phase L dt = T_phase * sum_i weights_i L_i;
* ``T``: phase duration (s), a scalar symbol.

After the solve the method turns the numeric blocks back into a :class:`Trajectory` that can be
sampled at any time (its own interpolant), which the verification and the result file use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import casadi as ca
import numpy as np


@dataclass
class PhaseSamples:
    name: str
    Q: ca.MX
    V: ca.MX
    A: ca.MX
    s: np.ndarray
    weights: np.ndarray
    T: ca.MX
    #: name of a layout block of shape (45, n) whose columns *are* the points' (q; v; a): the NLP then
    #: assembles the Lagrangian Hessian from per-point Hessians (block diagonal); None if the points
    #: are functions of other variables.
    z_block: str | None = None


@dataclass
class Boundary:
    """Step start and end (pre-impact) chain states, (nq,) each."""

    q_start: ca.MX
    v_start: ca.MX
    q_end: ca.MX
    v_end: ca.MX


@dataclass
class Trajectory:
    """A numeric step trajectory with its method's interpolant.

    ``durations``: phase name -> duration (s), in order. ``sample(t)`` -> (q, v, a), arrays (len(t), nq),
    and ``phase_of(t)`` -> phase names. ``knot_times``: times (s) of the method's mesh knots, the
    boundaries of its polynomial pieces (the verification splits each interval between them).
    """

    durations: dict[str, float]
    sampler: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
    knot_times: np.ndarray

    @property
    def T(self) -> float:
        return float(sum(self.durations.values()))

    def sample(self, t):
        return self.sampler(np.asarray(t, dtype=float))

    def phase_of(self, t) -> list[str]:
        t = np.asarray(t, dtype=float)
        edges = np.cumsum(list(self.durations.values()))
        names = list(self.durations)
        idx = np.minimum(np.searchsorted(edges, t, side="left"), len(names) - 1)
        return [names[i] for i in idx]


class Method(Protocol):
    """A transcription strategy (direct transcription, the paper's splines, ...). ``spec``: the
    :class:`~gaitopt.transcription.methods.MethodSpec` it was built from; ``exact_spec(problem)``: the
    spec that rebuilds exactly its discretisation of ``problem`` (an explicit mesh)."""

    name: str

    @property
    def spec(self): ...

    def exact_spec(self, problem): ...

    def declare(self, problem, layout) -> None: ...

    def samples(self, problem, var: dict) -> list[PhaseSamples]: ...

    def boundary(self, problem, var: dict) -> Boundary: ...

    def equalities(self, problem, var: dict) -> list[tuple[str, ca.MX, np.ndarray]]:
        """(name, expression, scale) of the method's own equality constraints."""
        ...

    def inequalities(self, problem, var: dict) -> list[tuple[str, ca.MX, np.ndarray, np.ndarray, np.ndarray]]:
        """(name, expression, lb, ub, scale) of the method's own inequalities (e.g. limits between points)."""
        ...

    def trajectory(self, problem, values: dict) -> Trajectory: ...

    def guess_from(self, problem, layout, trajectory: Trajectory, values: dict) -> None:
        """Set the layout's initial guess from another solution (warm start)."""
        ...


def simpson(n_intervals: int, fractions=None) -> tuple[np.ndarray, np.ndarray]:
    """Points s (2n+1,) on [0, 1] in time order (knots at even, midpoints at odd indices) and the
    composite-Simpson weights (summing to 1). ``fractions`` (n,), summing to 1: the intervals' lengths
    (default equal, 1/n each); interval i adds f_i/6, 4 f_i/6, f_i/6 to the weights of its knot,
    midpoint and next knot."""
    N = n_intervals
    if fractions is not None and np.all(np.abs(np.asarray(fractions, dtype=float) - 1.0 / N) <= 1e-15):
        fractions = None
    if fractions is None:  # uniform (the exact formula, so that uniform meshes are unchanged)
        s = np.arange(2 * N + 1) / (2 * N)
        w = np.where(np.arange(2 * N + 1) % 2 == 1, 4.0, 2.0)
        w[[0, -1]] = 1.0
        return s, w / (6 * N)
    f = np.asarray(fractions, dtype=float)
    if f.shape != (N,) or np.any(f <= 0) or abs(f.sum() - 1.0) > 1e-12:
        raise ValueError(f"fractions must be {N} positive numbers summing to 1")
    knots = np.concatenate([[0.0], np.cumsum(f)])
    knots[-1] = 1.0
    s = np.empty(2 * N + 1)
    s[::2], s[1::2] = knots, (knots[:-1] + knots[1:]) / 2
    w = np.zeros(2 * N + 1)
    w[0:-1:2] += f / 6
    w[1::2] += 4 * f / 6
    w[2::2] += f / 6
    return s, w
